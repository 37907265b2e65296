#include "fssim/devices/wheel_drive.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fssim::devices {

WheelDrive::WheelDrive(const ReactionWheel& w, double dt)
    : w_(w), dt_(dt), decay_(w.time_constant > 0.0 ? std::exp(-dt / w.time_constant) : 0.0) {
  if (!(dt > 0.0)) throw std::invalid_argument("WheelDrive: the timestep must be positive");
}

double WheelDrive::step(double Omega) {
  const double lim = w_.torque_limit;
  if (std::abs(demand_) >= lim) stats_.torque_limited_time += dt_;  // at or beyond
  const double tau_c = std::clamp(demand_, -lim, lim);
  lag_ = tau_c + (lag_ - tau_c) * decay_;
  applied_ = lag_;
  // The drive does not speed the rotor beyond its limit.
  if ((Omega >= w_.speed_limit && applied_ > 0.0) || (Omega <= -w_.speed_limit && applied_ < 0.0)) {
    applied_ = 0.0;
    stats_.speed_limited_time += dt_;
  }
  stats_.peak_speed = std::max(stats_.peak_speed, std::abs(Omega));
  stats_.peak_torque = std::max(stats_.peak_torque, std::abs(applied_));
  return applied_;
}

}  // namespace fssim::devices
