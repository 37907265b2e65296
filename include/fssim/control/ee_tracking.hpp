#pragma once
/// @file ee_tracking.hpp
/// @brief End-effector tracking with the base free: resolved-rate control through the planar
/// generalized Jacobian of the analytic model (fssim/dynamics/mass_matrix.hpp), sent as the
/// ground station's joint velocity commands (docs/CONTROL.md).
///
/// Reference: a straight line from the end effector's start position x_0 (analytic model at
/// the scenario's initial state) to x_0 + delta, with a cosine time law over [start, start +
/// duration]: x_d(t) = x_0 + s(tau) delta, s = (1 - cos(pi tau)) / 2, then held for `settle`.
/// At every ground-station tick t_k (period h), with the arm's configuration from telemetry
/// (joints) and the motion capture (base pose), and the measured end effector x_m at its time
/// t_m (its mocap marker, or the model's kinematics of the same readings with sensor:
/// telemetry):
///
///     v = (x_d(t_k + h) - x_d(t_k)) / h + gain (x_d(t_m) - x_m)
///     [with base_yaw: v_yaw = base_yaw_gain wrap(yaw_hold - yaw_m), yaw_m the base's capture]
///
/// and the joint rates from the law of resolved_rate.hpp (damped resolved rate on the planar
/// generalized Jacobian, null-space task, speed scaling). The base moves as momentum
/// conservation makes it; J* already accounts for that motion (zero momentum). The sampled
/// loop with a one-tick-old measurement is stable for gain h < 1 (checked on load); the line
/// was planned through the same law before the run (ee_plan.hpp).
/// Figures, over the line and its settling: the error from the true state at every physics step
/// and from the motion capture at every frame (max and RMS), and the base's motion.

#include <Eigen/Core>
#include <memory>

#include "fssim/control/control_spec.hpp"
#include "fssim/control/controller.hpp"
#include "fssim/control/ee_plan.hpp"
#include "fssim/control/resolved_rate.hpp"
#include "fssim/dynamics/model.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::control {

class EeTracking final : public Controller {
 public:
  EeTracking(const EeTrackingSpec& spec, const Scenario& s, const CompiledModel& cm);
  ~EeTracking() override;
  const char* name() const override { return "end_effector"; }
  double period() const override { return h_; }
  void sense(const Sensors& s) override;
  void tick(const Sensors& s, Commands& out) override;
  void observeTruth(double t, const mjModel* m, const mjData* d) override;
  std::string divergence() const override { return why_; }
  ControllerReport report() const override;
  std::vector<std::string> columns() const override;
  void sample(double* out) const override;

  /// Reference position at time t [m], in I.
  Eigen::Vector2d reference(double t) const { return line_.reference(t); }
  const Eigen::Vector2d& start() const { return line_.x0; }

 private:
  bool inWindow(double t) const;
  // Base pose from the newest mocap frame (marker moved to the CoM).
  dyn::BasePose basePose(const devices::MocapSample& f) const;

  EeTrackingSpec spec_;
  double h_ = 0.1;
  int leaf_ = 0;  // index of the end effector among the leaves (mocap frame order)
  int ee_site_ = -1, base_body_ = 1;
  EeLine line_;
  double yaw_hold_ = 0.0;
  Eigen::Vector3d marker_ = Eigen::Vector3d::Zero();
  double z_ = 0.0;
  std::unique_ptr<dyn::Model> model_;
  std::unique_ptr<dyn::Workspace> ws_;
  std::unique_ptr<ResolvedRate> law_;
  Eigen::VectorXd q_;
  double t_frame_ = -1.0;
  // Figures.
  Eigen::Vector2d ref_ = Eigen::Vector2d::Zero();
  double err_mocap_ = 0.0, err_true_ = 0.0;
  ErrorStat mocap_, truth_;
  Eigen::Vector3d base0_ = Eigen::Vector3d::Zero();
  bool have_base0_ = false;
  double base_shift_max_ = 0.0, base_yaw_max_ = 0.0;
  long speed_limited_ticks_ = 0, null_scaled_ticks_ = 0, damped_ticks_ = 0;
  double sigma_min_ = INFINITY;
  std::string why_;
};

}  // namespace fssim::control
