#pragma once
/// @file control_stage.hpp
/// @brief The closed loops of a scenario's `control:` section (control_spec.hpp) in the
/// simulation loop: the streamed motion capture, the ground station's telemetry as the loops
/// see it, each loop at its rate, their commands forwarded to the devices, their watch on the
/// true state.
///
/// Per physics step k at time t, called by Simulation::updateDevices after the ground
/// station's plan commands and before the devices run (so a command reaches the firmware tick
/// of the same step, as the plan's do):
/// 1. the mocap stream captures and delivers its frames (devices/mocap_stream.hpp);
/// 2. every loop senses (estimators take new frames), then each loop due at k ticks: thrust and
///    wheel-torque demands go to the base actuators at once. The arm's loops tick before station
///    keeping, whose feedforward takes the arm's reaction from the planned joint velocities just
///    set (Commands::qdot_motion: joint tracking's corrections fed forward sustained a 0.59 Hz,
///    0.29 deg oscillation of the joints);
/// 3. each loop that ticked completes its commands (Controller::complete: joint tracking's lead
///    takes the base wrench station keeping has just commanded, Commands::base_wrench), and the
///    joint velocities go out as the ground station's UDP commands
///    (DeviceSet::setVelocityCommand), in the order the loops set them;
/// 4. every loop observes the true state at t (figures, divergence).
/// Links a loop commands get no plan command (ownsLink). Telemetry accepted by the ground
/// station is passed in by receive(). Built once; update() does not allocate.

#include <mujoco/mujoco.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fssim/control/control_spec.hpp"
#include "fssim/control/controller.hpp"
#include "fssim/devices/base_actuator_set.hpp"
#include "fssim/devices/device_set.hpp"
#include "fssim/devices/mocap_stream.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::control {

class ControlStage {
 public:
  /// The loops of `spec` for scenario `s` on `cm`. Throws InputError for what the loops refuse
  /// (unstable gains, thrusters that cannot give every wrench).
  ControlStage(const ControlSpec& spec, const Scenario& s, const CompiledModel& cm);

  /// True when a loop commands link i (the ground station sends it nothing else).
  bool ownsLink(int i) const { return owned_[static_cast<std::size_t>(i)] != 0; }
  /// Step k at time t (d's forward pass current): sensors, due ticks, commands, truth.
  void update(long k, const mjModel* m, const mjData* d, devices::DeviceSet& dev,
              devices::BaseActuatorSet* act);
  /// A telemetry datagram of `link` sent at t_sent accepted by the ground station.
  void receive(int link, double t_sent, double position, double velocity);
  /// The ground station sent `link` the velocity `rad_per_s` (a plan command).
  void noteSent(int link, double rad_per_s) { sent_[static_cast<std::size_t>(link)] = rad_per_s; }

  /// "" while every loop holds, else the first loop's reason.
  std::string divergence() const;
  const std::vector<std::unique_ptr<Controller>>& controllers() const { return loops_; }
  const devices::MocapStream* mocap() const { return mocap_.get(); }

  /// State-row columns of every loop, and their values now.
  const std::vector<std::string>& columns() const { return columns_; }
  void sample(double* out) const;

 private:
  std::vector<std::unique_ptr<Controller>> loops_;  // in column order
  std::vector<std::size_t> tick_order_;              // the arm's loops, then station keeping
  std::vector<long> period_steps_;
  std::vector<char> due_;         // per loop: ticks at this step
  std::vector<int> send_order_;   // this step's commanded links, in the order the loops set them
  std::unique_ptr<devices::MocapStream> mocap_;
  std::vector<HeardLink> heard_;
  std::vector<double> sent_;
  std::vector<char> owned_;
  Commands cmd_;
  double dt_ = 0.0;
  std::vector<std::string> columns_;
  std::vector<int> column_offset_;
};

}  // namespace fssim::control
