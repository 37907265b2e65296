#pragma once
/// @file drift.hpp
/// @brief Base-drift propagator: the base pose that the momentum balance gives for a
/// prescribed joint trajectory (thesis Eq. 29, with the attitude propagated and any initial
/// momentum), optionally under external wrenches and with an internal angular momentum, and
/// the thesis-style "frozen attitude" variant for comparison. The one integrator of prescribed-
/// joint drift: the comparison, the calibration and the reactionless planner all use it.
///
/// One general 6-DOF propagator; the planar (ideal bearings) case is its restriction by the
/// planar selection S (base x, y, yaw; planarSelection()). Base twist t0 = [omega_0; rdot_0] at
/// the base CoM, in I. Momentum h_O = [angular momentum about the I origin; linear momentum]
/// (planar: only S^T h_O = [L_z, P_x, P_y] is used). At each instant
///
///     h_0 = [L_O - r_0 x P - h_int; P],   t0 = H0^-1 (h_0 - H0m qmdot)
///
/// (planar: (S^T H0 S)^-1 S^T (...)); h_int is the internal angular momentum (DriftTerms,
/// zero without one). Without external wrenches h_O is conserved (a constant of the run);
/// with them it is part of the state and integrated from the balance of
/// fssim/dynamics/drift_terms.hpp (gravity included; its planar rows vanish). State: base
/// position and attitude (unit quaternion wxyz driven by omega_0, or the continuous planar
/// yaw), plus h_O (planar: its S^T rows) when integrated; Dormand-Prince 5(4), never stepping
/// across a breakpoint of the joint trajectory. No joint accelerations are needed.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "fssim/dynamics/dopri5.hpp"
#include "fssim/dynamics/drift_terms.hpp"
#include "fssim/dynamics/drift_trajectory.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// Which base degrees of freedom move.
enum class BaseDof {
  Full,    ///< 6-DOF base (free and contact bearing models)
  Planar,  ///< x, y, yaw (ideal bearings): t0 = S [xdot, ydot, yawdot]
};

/// How H0, H0m are evaluated along the way.
enum class AttitudeMode {
  Propagated,  ///< at the current base attitude (correct)
  Frozen,      ///< at the initial base attitude, as the thesis listings do (for comparison)
};

struct DriftOptions {
  BaseDof dof = BaseDof::Full;
  AttitudeMode attitude = AttitudeMode::Propagated;
  Dopri5Options ode;
};

/// Terms beyond momentum conservation; the pointed-to objects must outlive the propagator.
struct DriftTerms {
  /// Sources of external wrenches, summed. Empty: momentum conserved. Not with
  /// AttitudeMode::Frozen (the wrenches need the true state).
  std::vector<ExternalWrenches*> wrenches;
  /// Internal angular momentum h_int (e.g. BaseWheel); nullptr: none.
  const InternalMomentum* internal = nullptr;
};

/// Base state at one output time.
struct DriftSample {
  double t = 0.0;
  BasePose pose;
  double yaw = 0.0;         ///< planar: integrated (continuous) yaw; full: atan2 of R_IB about z
  Vec6 t0 = Vec6::Zero();   ///< base twist at that time
  Vec6 h_O = Vec6::Zero();  ///< momentum at that time (planar: only [L_z, P_x, P_y] are used)
};

class DriftPropagator {
 public:
  /// `model`, `traj` and the terms' objects must outlive the propagator. Throws
  /// std::invalid_argument when `traj` has another joint count than `model`, or for external
  /// wrenches with AttitudeMode::Frozen.
  DriftPropagator(const Model& model, const JointTrajectory& traj, const DriftOptions& opt,
                  DriftTerms terms = {});

  /// Momentum h_O of the state (pose, base twist t0, joints at time t), h_int included.
  Vec6 momentum(double t, const BasePose& pose, const Vec6& t0);

  /// Starts at time `t` from `pose0` (planar: `yaw0` is its yaw, kept continuous) with
  /// momentum `h_O`. No allocation.
  void start(double t, const BasePose& pose0, double yaw0, const Vec6& h_O);
  /// Integrates from the current time to `t_out` (>= it) and returns the state there.
  /// No allocation.
  DriftSample advance(double t_out);
  /// Current time [s].
  double time() const { return t_; }

  /// start(), then advance() to each of `times` (ascending, >= t_begin).
  std::vector<DriftSample> run(double t_begin, const BasePose& pose0, double yaw0, const Vec6& h_O,
                               const std::vector<double>& times);

  /// True when the momentum is integrated (external wrenches given).
  bool integratesMomentum() const { return !terms_.wrenches.empty(); }
  /// Counters since the last start().
  const Dopri5Stats& stats() const { return stats_; }

 private:
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 13, 1>;
  void rhs(double t, const State& y, State& ydot);
  BasePose poseOf(const State& y) const;
  Vec6 momentumOf(const State& y) const;
  // Base twist for state y at time t; leaves the kinematics, H and (with wrenches) the body
  // twists of that state in ws_.
  Vec6 twistAt(double t, const State& y);
  // d/dt h_O: external wrenches and gravity about the I origin. Needs twistAt.
  Vec6 momentumRate(double t);
  DriftSample sample(double t);

  const Model& m_;
  const JointTrajectory& traj_;
  DriftOptions opt_;
  DriftTerms terms_;
  Workspace ws_;
  Eigen::VectorXd q_, qd_;
  std::vector<Vec6> w_;  // one source's wrenches, n + 1
  State y_;
  double t_ = 0.0;
  Vec6 h_O_ = Vec6::Zero();  // conserved momentum (no external wrenches)
  Eigen::Matrix3d R_frozen_ = Eigen::Matrix3d::Identity();
  double z_ = 0.0;  // planar: base CoM height
  Dopri5Stats stats_;
};

}  // namespace fssim::dyn
