#pragma once
/// @file servo_drive.hpp
/// @brief One joint's servo chain: Copley driver in programmed-velocity mode driving a Harmonic
/// Drive FHA-8C-30. A pure discrete-time model (no MuJoCo): it samples the joint angle, and
/// returns the output torque to hold until its next update.
///
/// Per update (period T = 1/loop_rate_hz, or the time since the last update):
/// 1. encoder: counts = round(q * counts_per_rad); velocity = (counts - counts_prev) / T;
/// 2. setpoint: the programmed velocity, rate-limited by the acceleration limit when the speed
///    grows and by the deceleration limit when it shrinks, clamped to the velocity limit;
/// 3. PI velocity loop on the encoder velocity -> current command [A] (anti-windup: the
///    integral stops while the current is clamped);
/// 4. current clamp: peak current, folded back to the continuous current once the I^2 t budget
///    (peak^2 - continuous^2) * peak_time is spent, restored as it recovers;
/// 5. output torque = Kt_out * current (Kt_out at the output, through the gear).
/// The rotor inertia reflected through the gear (N^2 J_rotor) belongs to the plant: the MJCF
/// joint's `armature` carries it (reflectedInertia() gives the value implied by the settings).

#include <cstdint>

#include "fssim/model/servo_params.hpp"

namespace fssim::devices {

/// ServoParams read in SI (docs/DEVICES.md): everything at the output shaft.
struct ServoSI {
  double T = 0.0;                ///< servo period [s]
  double counts_per_rad = 0.0;   ///< encoder counts per output radian
  double Kp = 0.0;               ///< proportional gain [A/(rad/s)]
  double Ki = 0.0;               ///< integral gain [A/rad]
  double accel = 0.0;            ///< setpoint acceleration limit [rad/s^2] (firmware's r0x36)
  double decel = 0.0;            ///< setpoint deceleration limit [rad/s^2] (firmware's r0x37)
  double vel_limit = 0.0;        ///< setpoint velocity limit [rad/s]
  double I_peak = 0.0;           ///< [A]
  double I_cont = 0.0;           ///< [A]
  double i2t_budget = 0.0;       ///< (I_peak^2 - I_cont^2) * peak time [A^2 s]
  double Kt = 0.0;               ///< output torque constant [N m/A]
  double tau_peak = 0.0;         ///< peak output torque [N m] (motor rating, also a clamp)
  double J_reflected = 0.0;      ///< N^2 J_rotor [kg m^2]
};

/// Reads `p` in SI. `firmware_accel` (what the firmware writes at start-up) sets the
/// acceleration limits when `use_firmware_accel`, else the driver file's r0x36/r0x37.
ServoSI servoSI(const ServoParams& p, bool use_firmware_accel = true);

/// Step 2 of the update: `setpoint` [rad/s] moved toward `cmd` clamped to +-si.vel_limit, by at
/// most si.accel dt while |setpoint| grows (or changes sign) and si.decel dt while it shrinks
/// toward the target. The driver's velocity profile; the ideal servo follows it exactly.
double rampSetpoint(double setpoint, double cmd, const ServoSI& si, double dt);

/// Output-side reflected rotor inertia N^2 J_rotor implied by `p` [kg m^2].
double reflectedInertia(const ServoParams& p);

class ServoDrive {
 public:
  ServoDrive() = default;
  explicit ServoDrive(const ServoSI& si);

  /// Resets the state with the joint at `q` and at rest.
  void reset(double q);
  /// The programmed velocity (r0x2f) [rad/s]; the driver holds it until the next command.
  void setCommand(double qdot_cmd) { cmd_ = qdot_cmd; }
  /// One servo update after `dt` seconds (normally si.T) with the joint at `q`. Returns the
  /// output torque [N m].
  double update(double q, double dt);
  /// Step 2 alone (the ideal servo, which has no PI loop): ramps the setpoint over `dt` seconds
  /// toward the command and returns it [rad/s].
  double advanceSetpoint(double dt) { return setpoint_ = rampSetpoint(setpoint_, cmd_, si_, dt); }

  double command() const { return cmd_; }
  double setpoint() const { return setpoint_; }      ///< ramped velocity setpoint [rad/s]
  int64_t encoderCounts() const { return counts_; }  ///< absolute encoder reading
  double encoderVelocity() const { return vel_; }    ///< encoder-derived velocity [rad/s]
  double current() const { return current_; }        ///< current after the limits [A]
  double currentLimit() const { return I_limit_; }   ///< present limit (peak or folded back) [A]
  double torque() const { return torque_; }          ///< output torque [N m]
  const ServoSI& si() const { return si_; }

 private:
  ServoSI si_;
  double cmd_ = 0.0;
  double setpoint_ = 0.0;
  int64_t counts_ = 0;
  double vel_ = 0.0;
  double integral_ = 0.0;  ///< integral of the velocity error [rad]
  double i2t_ = 0.0;       ///< spent I^2 t budget [A^2 s]
  double I_limit_ = 0.0;
  double current_ = 0.0;
  double torque_ = 0.0;
};

}  // namespace fssim::devices
