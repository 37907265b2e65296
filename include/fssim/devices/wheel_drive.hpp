#pragma once
/// @file wheel_drive.hpp
/// @brief The reaction wheel's motor drive as a device (parameters: fssim/model/base_actuators.hpp,
/// figures: docs/DEVICES.md "Base actuators"): a commanded torque reaches the rotor through a
/// first-order lag, within the torque limit, and the drive refuses to speed the rotor up
/// beyond its speed limit.
///
/// Per physics step of length dt, with tau_c the demand clipped to +-torque_limit and T the
/// time constant, the motor torque held over the step is
///
///     tau_k = tau_c + (tau_{k-1} - tau_c) exp(-dt / T)     (tau_k = tau_c for T = 0),
///
/// applied as 0 while the rotor speed Omega (relative to the base) is at +-speed_limit and
/// tau_k would speed it up further. The torque acts on the rotor about base z and its reaction
/// on the base. The drive's tachometer reads Omega (what a controller sees).

#include "fssim/model/base_actuators.hpp"

namespace fssim::devices {

/// What the wheel did over a run.
struct WheelStats {
  double peak_speed = 0.0;           ///< max |Omega| [rad/s]
  double peak_torque = 0.0;          ///< max |applied torque| [N m]
  double torque_limited_time = 0.0;  ///< demand at or beyond the torque limit [s]
  double speed_limited_time = 0.0;   ///< torque withheld at the speed limit [s]
};

class WheelDrive {
 public:
  WheelDrive() = default;
  WheelDrive(const ReactionWheel& w, double dt);

  /// Commanded motor torque [N m], held until the next demand.
  void demand(double tau) { demand_ = tau; }
  /// The torque over the next step for rotor speed `Omega` [rad/s] (relative to the base).
  double step(double Omega);

  double torque() const { return applied_; }   ///< [N m], the last step's
  double demanded() const { return demand_; }  ///< [N m]
  const ReactionWheel& params() const { return w_; }
  const WheelStats& stats() const { return stats_; }

 private:
  ReactionWheel w_;
  double dt_ = 0.0;
  double decay_ = 0.0;  // exp(-dt / T)
  double demand_ = 0.0, lag_ = 0.0, applied_ = 0.0;
  WheelStats stats_;
};

}  // namespace fssim::devices
