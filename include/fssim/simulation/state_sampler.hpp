#pragma once
/// @file state_sampler.hpp
/// @brief One row of the state CSV from MuJoCo's own quantities (no analytic model), and the
/// in-memory table of such rows.
///
/// Columns (the state CSV contract, read by name by the render part and later tools):
/// - `t` [s];
/// - `base_x`, `base_y`, `base_z` [m], `base_qw`, `base_qx`, `base_qy`, `base_qz`: the base body
///   pose in I (body origin = base CoM; for the ideal model base_z is the CoM height and the
///   quaternion is the yaw rotation);
/// - `base_yaw` [rad]: rotation of the base x axis about I z, unwrapped over the run;
/// - `base_wx`, `base_wy`, `base_wz` [rad/s], `base_vx`, `base_vy`, `base_vz` [m/s]: base twist
///   [omega; rdot] at the base CoM, in I;
/// - `q_<link>` for every link, then `qdot_<link>`, then `tau_<link>` (motor output torque the
///   devices apply from t to the next step) [rad, rad/s, N m];
/// - `P_x`, `P_y`, `P_z` [kg m/s]: total linear momentum sum m_b v_b (v_b at each body's CoM);
/// - `L_x`, `L_y`, `L_z` [kg m^2/s]: total angular momentum about the system CoM c,
///   sum R_b I_b R_b^T omega_b + m_b (x_b - c) x v_b, all in I (the rotors' own spin, MuJoCo's
///   armature, is not counted: docs/NOTATION.md);
/// - `com_x`, `com_y`, `com_z` [m]: the system CoM c in I.
///
/// With ideal bearings the table carries the moments about horizontal axes, so only P_x, P_y
/// (P_z is identically 0) and L_z are conserved; in the free model all six are.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/scenario/state_samples.hpp"

namespace fssim {

/// Total linear momentum P = sum m_b v_b, angular momentum about the system CoM
/// L = sum R_b I_b R_b^T omega_b + m_b (x_b - c) x v_b and the CoM c, all in I, over every body
/// of `m` (forward pass current in `d`). No allocation.
void systemMomentum(const mjModel* m, const mjData* d, Eigen::Vector3d& P, Eigen::Vector3d& L,
                    Eigen::Vector3d& c);

class StateSampler {
 public:
  /// The columns of `cm`'s testbed; ids from its index.
  explicit StateSampler(const CompiledModel& cm);

  const std::vector<std::string>& columns() const { return columns_; }
  int cols() const { return static_cast<int>(columns_.size()); }

  /// Writes one row for the state in `d` into `row` (cols() values). `d` must have its
  /// position- and velocity-dependent quantities current (mj_forward). `tau` holds one motor
  /// torque per link. Keeps the yaw unwrapping state; no allocation.
  void sample(const mjModel* m, const mjData* d, double t, const double* tau, double* row);
  /// Forgets the yaw unwrapping (a new run from the start).
  void reset() {
    have_prev_ = false;
    prev_yaw_ = 0.0;
  }

  /// Column indices of the fixed part.
  enum Col : int {
    kT = 0,
    kBaseX,
    kBaseY,
    kBaseZ,
    kBaseQw,
    kBaseQx,
    kBaseQy,
    kBaseQz,
    kBaseYaw,
    kBaseWx,
    kBaseWy,
    kBaseWz,
    kBaseVx,
    kBaseVy,
    kBaseVz,
    kLinks
  };
  /// Index of q_<link i>, qdot_<link i>, tau_<link i>, and of the momentum and CoM columns.
  int colQ(int i) const { return kLinks + i; }
  int colQdot(int i) const { return kLinks + n_ + i; }
  int colTau(int i) const { return kLinks + 2 * n_ + i; }
  int colP() const { return kLinks + 3 * n_; }      ///< P_x; P_y, P_z follow
  int colL() const { return kLinks + 3 * n_ + 3; }  ///< L_x; L_y, L_z follow
  int colCom() const { return kLinks + 3 * n_ + 6; }

 private:
  int n_ = 0;
  int base_body_ = -1;
  std::vector<int> qadr_, dadr_;
  std::vector<std::string> columns_;
  double prev_yaw_ = 0.0;
  bool have_prev_ = false;
};

}  // namespace fssim
