#pragma once
/// @file disturbances.hpp
/// @brief Air-bearing and table imperfections as external wrenches on the bodies, a pure
/// function of the bodies' poses and velocities, so that MuJoCo (through DeviceSet's passive-force
/// hook, in every evaluation of the dynamics) and the analytic model get the same forces.
///
/// Bodies are indexed 0 = base, 1 + i = link i (docs/NOTATION.md link order). Per body:
/// - table tilt: f = m g sin(angle) (cos dir, sin dir, 0) at the CoM (the horizontal component
///   of gravity on a tilted table; it needs no gravity in the model, so works for every bearing
///   model);
/// - each pad at p (body frame): drag f = -c (v_pad)_xy with v_pad = v_com + omega x (p_I - p_com),
///   plus the misalignment force R_IB [fx, fy, 0], both applied at the pad point;
/// - table height field z(x, y) (table_map.hpp): at each pad point p_k, f = -m_k g grad z(p_k)
///   (horizontal, at the pad's xy at CoM height), m_k the pad's static load: closest to m / n
///   each, with sum m_k = m and sum m_k (p_k)_xy = m (p_com)_xy in the body frame (one pad: all).
///   Where that holds (one pad under the CoM, or 3+ pads around it, body z vertical: every
///   shipped testbed) a plane (degree 1) gives m g (-grad z) at the CoM, no moment: the tilt is
///   tiltPlane(angle, direction) to round-off; elsewhere (pad off the CoM, 2 or collinear pads:
///   a least-squares balance) a plane adds the moment of the loads' offset, the tilt does not;
/// - tubing: a viscous torque -c (omega_link - omega_parent) . a along the joint axis a (in I)
///   on the link, and its reaction on the parent;
/// - air tube (base only): f = -k (p_att - anchor)_xy - c (v_att)_xy at the attach point
///   p_att = p_com + R_IB (ax, ay, 0) (DeviceConfig::tube).
/// Wrenches are [n; f] (moment first, about the body CoM, in I).

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "fssim/devices/device_config.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::devices {

using Wrench = Eigen::Matrix<double, 6, 1>;

/// The state of one body that the disturbances depend on.
struct BodyKinematics {
  Eigen::Matrix3d R_IB = Eigen::Matrix3d::Identity();  ///< body frame (B or L_i) in I
  Eigen::Vector3d p_I = Eigen::Vector3d::Zero();       ///< body frame origin in I [m]
  Eigen::Vector3d p_I_com = Eigen::Vector3d::Zero();   ///< CoM in I [m]
  Eigen::Vector3d v_I_com = Eigen::Vector3d::Zero();   ///< CoM velocity in I [m/s]
  Eigen::Vector3d omega_I = Eigen::Vector3d::Zero();   ///< angular velocity in I [rad/s]
};

class DisturbanceModel {
 public:
  struct Pad {
    Eigen::Vector3d p_B;         ///< pad point in the body frame [m]
    double drag = 0.0;           ///< [N s/m]
    Eigen::Vector2d f_B;         ///< misalignment force in the body frame [N]
    double load = 0.0;           ///< share of the body's weight it carries [kg]
  };
  struct Body {
    std::string name;
    double mass = 0.0;
    int parent = -1;             ///< body index of the parent (-1 for the base)
    Eigen::Vector3d axis_B = Eigen::Vector3d::UnitZ();  ///< joint axis in the body frame
    double tubing = 0.0;         ///< [N m s/rad] to the parent
    Eigen::Vector3d com_B = Eigen::Vector3d::Zero();  ///< CoM in the body frame [m]
    std::vector<Pad> pads;
  };

  DisturbanceModel() = default;
  /// Resolves the config's names against `tb`; an unknown body or pad name throws
  /// fssim::InputError (with a did-you-mean) at `ctx`'s file and the pad entry's line.
  DisturbanceModel(const Testbed& tb, const DeviceConfig& cfg, const YamlCtx& ctx = {});

  int numBodies() const { return static_cast<int>(bodies_.size()); }
  const Body& body(int b) const { return bodies_[b]; }
  /// Uniform tilt acceleration g sin(angle) along the downhill direction, in I [m/s^2].
  const Eigen::Vector3d& tiltAcceleration() const { return a_tilt_; }
  /// The table's height field (empty: flat) and the air tube.
  const TableField& table() const { return table_; }
  const TubeConfig& tube() const { return tube_; }
  /// True when anything is on; false means every wrench is zero.
  bool active() const { return active_; }
  /// True when the wrenches depend on the state (drag, misalignment, tubing, a curved field, the
  /// tube), not only on a uniform tilt.
  bool stateDependent() const { return state_dependent_; }

  /// External wrench on each body for the given state. `state` and `out` have numBodies()
  /// entries. No allocation.
  void wrenches(std::span<const BodyKinematics> state, std::span<Wrench> out) const;

 private:
  void addTube(const BodyKinematics& k, Wrench& w) const;

  std::vector<Body> bodies_;
  Eigen::Vector3d a_tilt_ = Eigen::Vector3d::Zero();
  TableField table_;
  TubeConfig tube_;
  double g_ = 0.0;  ///< [m/s^2]
  bool field_on_ = false;
  bool active_ = false;
  bool state_dependent_ = false;
};

}  // namespace fssim::devices
