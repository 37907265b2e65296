#pragma once
/// @file disturbed_drift.hpp
/// @brief Base drift under a prescribed joint trajectory when external wrenches act (table
/// tilt, pad drag and misalignment, tubing): the momentum is no longer conserved, so it becomes
/// part of the state and is integrated from the momentum balance.
///
/// State: the base pose and the total momentum h_O = [angular momentum about the I origin;
/// linear momentum] (planar: S^T h_O = [L_z, P_x, P_y] only, the components the table does not
/// carry). At each instant
///
///     t0      = H0^-1 (h_0 - H0m qmdot),  h_0 = [L_O - r_0 x P; P]   (as in dyn::DriftPropagator)
///     d/dt h_O = sum_b [n_b + r_b x f_b; f_b] + sum_b [r_b x m_b g; m_b g]
///
/// with w_b = [n_b; f_b] the external wrench on body b (moment about its CoM, in I) from
/// devices::DisturbanceModel for the current state, r_b its CoM and g the model's gravity
/// (planar: only the S^T rows are integrated; gravity and the table's reactions have none).
/// Internal wrench pairs (tubing torques) cancel in the sum. With no wrench it reduces to
/// dyn::DriftPropagator (conserved momentum); no joint accelerations are needed.
/// Integrated with Dormand-Prince 5(4), never stepping across a trajectory breakpoint.

#include <Eigen/Core>
#include <vector>

#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::compare {

class DisturbedDriftPropagator {
 public:
  /// `model`, `traj` and `dist` must outlive the propagator. `dist` has one body per model
  /// body (base and links, same order); nullptr means no external wrench. Only
  /// AttitudeMode::Propagated is meaningful here (opt.attitude is ignored).
  DisturbedDriftPropagator(const dyn::Model& model, const dyn::JointTrajectory& traj,
                           const devices::DisturbanceModel* dist, const dyn::DriftOptions& opt);

  /// Momentum h_O of the state (pose, base twist t0, joints at time t).
  dyn::Vec6 momentum(double t, const dyn::BasePose& pose, const dyn::Vec6& t0);

  /// Integrates from `t_begin` at `pose0` (planar: `yaw0` its continuous yaw) with initial
  /// momentum `h_O` to each of `times` (ascending, >= t_begin). DriftSample::t0 is the base
  /// twist at that time.
  std::vector<dyn::DriftSample> run(double t_begin, const dyn::BasePose& pose0, double yaw0,
                                    const dyn::Vec6& h_O, const std::vector<double>& times);

  /// Momentum h_O at the last output time of run().
  const dyn::Vec6& finalMomentum() const { return h_end_; }
  const dyn::Dopri5Stats& stats() const { return stats_; }

 private:
  using State = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 13, 1>;
  void rhs(double t, const State& y, State& ydot);
  dyn::BasePose poseOf(const State& y) const;
  dyn::Vec6 momentumOf(const State& y) const;
  // Base twist for state y at time t; leaves forwardKinematics/massMatrix/twists in ws_.
  dyn::Vec6 twistAt(double t, const State& y);
  // Total external (disturbance + gravity) wrench about the I origin. Needs twistAt.
  dyn::Vec6 externalWrenchAboutOrigin();

  const dyn::Model& m_;
  const dyn::JointTrajectory& traj_;
  const devices::DisturbanceModel* dist_;
  dyn::DriftOptions opt_;
  dyn::Workspace ws_;
  Eigen::VectorXd q_, qd_;
  std::vector<devices::BodyKinematics> kin_;
  std::vector<devices::Wrench> wrench_;
  double z_ = 0.0;  // planar: base CoM height
  dyn::Vec6 h_end_ = dyn::Vec6::Zero();
  dyn::Dopri5Stats stats_;
};

}  // namespace fssim::compare
