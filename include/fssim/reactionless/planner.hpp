#pragma once
/// @file planner.hpp
/// @brief Reactionless maneuver planner for the planar (ideal bearings) testbed: joint paths
/// that move an end effector while the floating base stays where it is, sampled as the
/// firmware's 10 Hz velocity commands. Method and reachable goals: docs/REACTIONLESS.md.
///
/// Planar base rate from rest (docs/NOTATION.md, thesis Eq. 29 restricted by S):
///
///     bdot = [xdot, ydot, yawdot] = G(b, q) qmdot,   G = -(S^T H0 S)^-1 S^T H0m,
///
/// so the base stays put exactly when qmdot lies in the reaction null space null(S^T H0m)
/// (3 constraints: P_x, P_y, L_z). With n joints that space has n - 3 dimensions; the planner
/// steers through it toward the goal (reaction-null-space scheme):
///
///     dq = N (J N)^+ e,   N = null(S^T H0m),   J = task rows of the fixed-base Jacobian,
///
/// with e the remaining end-effector error, in small end-effector steps. The path is then
/// timed with a cosine speed profile that respects the joint speed and acceleration limits,
/// cut into ticks (joint rates constant over each tick, as the firmware holds them), and every
/// tick's end point is corrected so that the base motion the model predicts over that straight
/// joint segment (dyn::DriftPropagator, zero momentum, attitude propagated) returns the base to
/// its start: no drift accumulates from the 10 Hz sampling.

#include <Eigen/Core>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::reactionless {

/// An end-effector goal, in I.
struct Goal {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< [m]
  std::optional<double> theta;  ///< end-effector x axis about I z [rad]; unset: position only
  /// Instead of a position: end-effector path length to travel along the reactionless curve
  /// [m]; the sign picks the sense (+: the end effector starts moving with a positive I y
  /// component). Only with a 1-D reaction null space (n = 4 joints).
  std::optional<double> travel;
  int ee_link = -1;  ///< leaf link whose distal point is the end effector; -1: last leaf
};

struct PlannerOptions {
  double tick = 0.1;                         ///< command period (the firmware's 10 Hz) [s]
  double joint_limit = 85.0 * M_PI / 180.0;  ///< firmware limit |q| [rad]
  double limit_margin = 1.0 * M_PI / 180.0;  ///< planned joints stay this far inside [rad]
  double max_speed = 0.2;                    ///< joint speed limit [rad/s]
  double max_accel = 0.4;                    ///< joint acceleration limit [rad/s^2]
  double duration = 0.0;       ///< > 0: move duration asked for [s]; 0: the shortest allowed
  double position_tol = 5e-4;  ///< goal reached within this [m]
  double angle_tol = 1e-3;     ///< ... and this (orientation goals) [rad]
  double path_step = 2e-3;     ///< end-effector step of the geometric path [m]
  int max_path_steps = 20000;  ///< steering gives up after this many steps
  /// Steering stalls when the achievable end-effector motion is below this fraction of the
  /// error (the reaction null space points across the goal direction).
  double stall_ratio = 1e-3;
};

/// Base pose in the plane: x, y [m], yaw [rad].
using Planar = Eigen::Vector3d;

/// Why a goal is refused.
enum class Refusal {
  None,
  OrientationNotAllowed,  ///< too few joints to fix the orientation without moving the base
  OffCurve,               ///< the goal is not on the reactionless curve through the start
  JointLimit,             ///< the steering would take a joint beyond the firmware limit
  Stalled,                ///< the reaction null space stops pointing toward the goal
  TooShort,               ///< the asked duration breaks the speed or acceleration limit
  BadInput,               ///< start outside the limits, unknown end effector, ...
};

const char* toString(Refusal r);

struct Plan {
  bool feasible = false;
  Refusal refusal = Refusal::None;
  std::string reason;  ///< one line saying why, with the numbers (refused plans)

  double tick = 0.1;  ///< [s]
  int ee_link = -1;
  Eigen::MatrixXd q;      ///< n x (K + 1): joint positions at t_k = k tick [rad]
  Eigen::MatrixXd qdot;   ///< n x K: rate held over [t_k, t_k+1) [rad/s]
  double duration = 0.0;  ///< K tick [s]

  Eigen::Vector3d ee_start = Eigen::Vector3d::Zero();  ///< x, y, theta at the start
  Eigen::Vector3d ee_end = Eigen::Vector3d::Zero();    ///< ... after the last tick (model)
  Eigen::Vector3d ee_goal = Eigen::Vector3d::Zero();   ///< theta: the end value when unset
  double ee_error = 0.0;                               ///< |position error| at the end [m]
  double ee_angle_error = 0.0;                         ///< orientation goals: |angle error| [rad]
  double ee_travel = 0.0;                              ///< end-effector path length [m]
  double ee_closest = 0.0;       ///< refused plans: closest approach to the goal [m]
  double max_joint_speed = 0.0;  ///< over the ticks [rad/s]
  /// Base motion the model predicts for the ticked path (max over the knots, relative to the
  /// start): position [m], yaw [rad].
  double predicted_base_shift = 0.0;
  double predicted_base_rotation = 0.0;
  int path_steps = 0;  ///< steps of the geometric path
};

/// The planar base-motion model of one testbed: G(b, q), the reaction null space, end-effector
/// pose and task Jacobian, and the base motion along a straight joint segment.
class PlanarMotion {
 public:
  explicit PlanarMotion(const dyn::Model& m);
  PlanarMotion(const PlanarMotion&) = delete;  // drift_ refers to segment_
  PlanarMotion& operator=(const PlanarMotion&) = delete;

  int n() const { return m_.n; }
  const dyn::Model& model() const { return m_; }

  /// Evaluates kinematics and mass matrix at base pose `b` and joints `q`.
  void at(const Planar& b, const Eigen::Ref<const Eigen::VectorXd>& q);
  /// After at(): the momentum map S^T H0m (3 x n) and the base-rate map G (3 x n).
  const Eigen::MatrixXd& momentumMap() const { return A_; }
  const Eigen::MatrixXd& baseRateMap() const { return G_; }
  /// After at(): end-effector pose [x, y, theta] of leaf `link` (its distal point), and the
  /// fixed-base task Jacobian [vx; vy; omega_z] (3 x n).
  Eigen::Vector3d eePose(int link) const;
  Eigen::MatrixXd eeJacobian(int link);

  /// Base pose after moving the joints along the straight segment q_a -> q_b from base pose
  /// b_a with zero momentum: dyn::DriftPropagator (planar, attitude propagated, Dormand-Prince
  /// 5(4) at its default tolerances) over dyn::SegmentTrajectory.
  Planar baseAfterSegment(const Planar& b_a, const Eigen::VectorXd& q_a,
                          const Eigen::VectorXd& q_b);

 private:
  /// First trial step of a segment's integration, in its parameter t in [0, 1].
  static constexpr double kSegmentFirstStep = 0.25;
  static dyn::DriftOptions segmentOptions();

  const dyn::Model& m_;
  dyn::Workspace ws_;
  Eigen::MatrixXd A_, G_, Jfull_;
  dyn::SegmentTrajectory segment_;
  dyn::DriftPropagator drift_;  // drives the base along segment_
};

/// Plans a reactionless move from base pose `b0` (at rest) and joints `q0` toward `goal`.
/// Never throws for an unreachable goal: the plan is then refused with its reason.
Plan planReactionless(const dyn::Model& m, const Planar& b0, const Eigen::VectorXd& q0,
                      const Goal& goal, const PlannerOptions& opt = {});

/// The naive move to the same end configuration: straight joint-space interpolation from q0 to
/// `q_end` with the same cosine time profile and tick count; same Plan fields (the
/// predicted base motion is what the model says the naive path does).
Plan planNaive(const dyn::Model& m, const Planar& b0, const Eigen::VectorXd& q0,
               const Eigen::VectorXd& q_end, int ee_link, int ticks, double tick);

/// Base motion the model predicts along the ticked path `q` (n x (K+1)) from `b0`: the base
/// pose at every knot (3 x (K+1)).
Eigen::MatrixXd predictBase(PlanarMotion& pm, const Planar& b0, const Eigen::MatrixXd& q);

/// The default end effector: the last leaf link.
int defaultEeLink(const dyn::Model& m);

}  // namespace fssim::reactionless
