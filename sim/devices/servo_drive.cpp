#include "fssim/devices/servo_drive.hpp"

#include <algorithm>
#include <cmath>

namespace fssim::devices {

ServoSI servoSI(const ServoParams& p, bool use_firmware_accel) {
  ServoSI s;
  s.T = 1.0 / p.loop_rate_hz;
  s.counts_per_rad = p.encoder_counts_per_rad;
  // Gains: raw / 2^shift, read with vel_gain_unit [A/(rad/s)] (docs/DEVICES.md).
  const double shift = std::ldexp(1.0, -static_cast<int>(std::lround(p.vel_gains_scalar)));
  s.Kp = p.vel_vp * shift * p.vel_gain_unit;
  s.Ki = p.vel_vi * shift * p.vel_gain_unit * p.vel_integral_rate;
  // Limits in encoder units -> output rad.
  const double acc_raw = use_firmware_accel ? p.firmware_accel : p.vel_accel_limit;
  const double dec_raw = use_firmware_accel ? p.firmware_accel : p.vel_decel_limit;
  s.accel = acc_raw * p.accel_unit / p.encoder_counts_per_rad;
  s.decel = dec_raw * p.accel_unit / p.encoder_counts_per_rad;
  s.vel_limit = p.vel_limit * p.velocity_unit / p.encoder_counts_per_rad;
  s.I_peak = p.peak_current;
  s.I_cont = p.continuous_current;
  s.i2t_budget = (p.peak_current * p.peak_current - p.continuous_current * p.continuous_current) *
                 p.peak_current_time;
  s.Kt = p.motor_torque_constant * p.torque_constant_unit;
  s.tau_peak = p.motor_peak_torque * p.torque_unit;
  s.J_reflected = reflectedInertia(p);
  return s;
}

// Acceleration limit while |setpoint| grows (or changes sign), deceleration limit while it
// shrinks toward the target.
double rampSetpoint(double setpoint, double cmd, const ServoSI& si, double dt) {
  const double target = std::clamp(cmd, -si.vel_limit, si.vel_limit);
  const double diff = target - setpoint;
  const bool slowing = (setpoint > 0.0 && diff < 0.0 && target >= 0.0) ||
                       (setpoint < 0.0 && diff > 0.0 && target <= 0.0);
  const double step = (slowing ? si.decel : si.accel) * dt;
  return setpoint + std::clamp(diff, -step, step);
}

double reflectedInertia(const ServoParams& p) {
  return p.gear_ratio * p.gear_ratio * p.motor_inertia * p.motor_inertia_unit;
}

ServoDrive::ServoDrive(const ServoSI& si) : si_(si) { reset(0.0); }

void ServoDrive::reset(double q) {
  cmd_ = 0.0;
  setpoint_ = 0.0;
  counts_ = std::llround(q * si_.counts_per_rad);
  vel_ = 0.0;
  integral_ = 0.0;
  i2t_ = 0.0;
  I_limit_ = si_.I_peak;
  current_ = 0.0;
  torque_ = 0.0;
}

double ServoDrive::update(double q, double dt) {
  // 1. Encoder: absolute count, velocity by differencing over the update interval.
  const int64_t counts = std::llround(q * si_.counts_per_rad);
  vel_ = dt > 0.0 ? static_cast<double>(counts - counts_) / si_.counts_per_rad / dt : 0.0;
  counts_ = counts;

  // 2. Setpoint ramp.
  advanceSetpoint(dt);

  // 3. PI on the encoder velocity. The integral is frozen while the output is clamped in the
  //    direction that would wind it up further.
  const double e = setpoint_ - vel_;
  const double integral_next = integral_ + e * dt;
  const double I_cmd = si_.Kp * e + si_.Ki * integral_next;

  // 4. Current limit with I^2 t foldback: the budget (Ip^2 - Ic^2) tp is spent while I^2 > Ic^2
  //    and refilled while below; while it is spent the limit is the continuous current.
  const double I_tau = si_.tau_peak / si_.Kt;  // motor peak torque as a current bound
  const double I_max = std::min(I_limit_, I_tau);
  const double I = std::clamp(I_cmd, -I_max, I_max);
  const bool clamped = I != I_cmd;
  if (!clamped || (I_cmd > 0.0) != (e > 0.0)) integral_ = integral_next;
  i2t_ = std::clamp(i2t_ + (I * I - si_.I_cont * si_.I_cont) * dt, 0.0, si_.i2t_budget);
  I_limit_ = i2t_ >= si_.i2t_budget ? si_.I_cont : si_.I_peak;
  current_ = I;

  // 5. Output torque through the output-side torque constant.
  torque_ = si_.Kt * current_;
  return torque_;
}

}  // namespace fssim::devices
