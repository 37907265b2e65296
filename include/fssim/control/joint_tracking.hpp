#pragma once
/// @file joint_tracking.hpp
/// @brief Joint trajectory tracking on top of the links' velocity loops: what the ground
/// station sends when it closes the scenario's planned joint trajectories on telemetry.
///
/// Desired trajectory of a tracked link: q_d(t) = q_initial + D(t), D the command plan's
/// planned displacement (command_plan.hpp). At every ground-station tick t_k (period h) the
/// link is sent
///
///     v_k = (q_d(t_k + h) + delta(t_k + h) - q_d(t_k) - delta(t_k)) / h + gain (q_d(t_m) - q_m),
///
/// clamped to +-max_speed: the plan's mean velocity over the coming tick (what the open-loop
/// ground station sends), the change of the drivers' lead delta over it (the setpoint must run
/// ahead of the link by what the driver's PI velocity loop needs to give the motion's joint
/// torques on the base: B delta' + K delta = tau_d, sim/control/driver_feedforward.hpp; the base
/// free, or given the planar wrench station keeping commands for the same tick,
/// Commands::base_wrench, which is why the command is completed in complete(), after station
/// keeping has ticked; none with `devices: {servo: ideal}`), plus a proportional correction on
/// the newest accepted telemetry position q_m, compared with the trajectory at its own time stamp
/// t_m. With the measurement one tick old the loop's error obeys e_{k+1} = e_k - gain h e_{k-1},
/// stable for gain h < 1 (checked on load). Figures: the error against the telemetry at each tick,
/// and the true error |q(t_k) - q_d(t_k)| at each tick, over the planned motion and after it.

#include <memory>

#include "fssim/control/control_spec.hpp"
#include "fssim/control/controller.hpp"
#include "fssim/scenario/command_plan.hpp"

namespace fssim::control {

class DriverFeedforward;

class JointTracking final : public Controller {
 public:
  /// Tracks `spec.links` of `s`'s plan at the ground-station period; throws InputError when
  /// the gain makes the sampled loop unstable or the plan moves a tracked link faster than
  /// spec.max_speed (the clamped command could not follow it).
  JointTracking(const JointTrackingSpec& spec, const Scenario& s, const std::vector<int>& qpos);
  ~JointTracking() override;
  const char* name() const override { return "joint_tracking"; }
  double period() const override { return h_; }
  void tick(const Sensors& s, Commands& out) override;
  /// The lead, with the base wrench station keeping commanded at this tick, and the command.
  void complete(const Sensors& s, Commands& out) override;
  void observeTruth(double t, const mjModel* m, const mjData* d) override;
  std::string divergence() const override { return why_; }
  ControllerReport report() const override;
  std::vector<std::string> columns() const override;
  void sample(double* out) const override;

  /// Desired position of link `i` at time t [rad].
  double desired(int i, double t) const;

 private:
  void requireReachableSpeed(const Scenario& s) const;

  JointTrackingSpec spec_;
  const CommandPlan& plan_;
  Eigen::VectorXd q0_;
  std::vector<std::string> names_;
  std::vector<int> qpos_;  // MuJoCo qpos address per link (truth)
  double h_ = 0.1;
  double t_tick_ = -1.0;          // last tick [s]
  std::vector<double> err_meas_;  // per tracked link, last tick's telemetry error
  std::vector<double> motion_;    // per tracked link, the plan's mean rate over the tick [rad/s]
  ErrorStat meas_, truth_;
  std::string why_;
  std::unique_ptr<DriverFeedforward> lead_;  // the drivers' lead (sim/control)
  std::vector<double> lead_before_;          // per link, the lead at the tick's start [rad]
};

}  // namespace fssim::control
