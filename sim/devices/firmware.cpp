#include "fssim/devices/firmware.hpp"

#include <cmath>

namespace fssim::devices {

LimitDecision jointLimitRule(bool has_command, double command, double q, double qdot,
                             double limit) {
  LimitDecision d;
  // A received command runs inside the limits, or beyond them when it points back to zero.
  if (has_command) {
    d.forward = std::fabs(q) < limit || (q > limit && command < 0.0) ||
                (q < -limit && command > 0.0);
  }
  // Beyond a limit and still moving away from zero: stop.
  d.stop = (q > limit && qdot > 0.0) || (q < -limit && qdot < 0.0);
  return d;
}

LinkFirmware::LinkFirmware(double rate_hz, double counts_per_rad, double joint_limit,
                           double phase)
    : period_(1.0 / rate_hz), counts_per_rad_(counts_per_rad), limit_(joint_limit),
      t_next_(phase) {
  state_.last_packet = encodeTelemetry(0.0f, 0.0f, 0.0f);
}

const char* toString(CommandEvent::Kind k) {
  switch (k) {
    case CommandEvent::Kind::Queued:
      return "queued";
    case CommandEvent::Kind::Dropped:
      return "dropped";
    case CommandEvent::Kind::Taken:
      return "taken";
    case CommandEvent::Kind::Refused:
      return "refused";
    case CommandEvent::Kind::LimitStop:
      return "limit_stop";
  }
  return "?";
}

Arrival LinkFirmware::receive(float rad_per_s, double t, int64_t tag) {
  if (count_ == kPortCapacity) {
    // Full: the Wi-Fi shield stores the newcomer in place of its newest datagram (firmware.hpp).
    ++state_.commands_dropped;
    const int last = (head_ + count_ - 1) % kPortCapacity;
    const Arrival a{true, port_tag_[last], port_[last]};
    port_[last] = rad_per_s;
    port_t_[last] = t;
    port_tag_[last] = tag;
    return a;
  }
  const int i = (head_ + count_) % kPortCapacity;
  port_[i] = rad_per_s;
  port_t_[i] = t;
  port_tag_[i] = tag;
  ++count_;
  return {};
}

double LinkFirmware::tick(double t, const FirmwareInputs& in) {
  // Take at most one datagram that has arrived by now (Udp.parsePacket once per loop).
  bool has = false;
  double cmd = 0.0;
  int64_t tag = -1;
  tick_events_.n = 0;
  if (count_ > 0 && port_t_[head_] <= t + 1e-12) {
    has = true;
    cmd = port_[head_];
    tag = port_tag_[head_];
    head_ = (head_ + 1) % kPortCapacity;
    --count_;
    ++state_.commands_taken;
    state_.last_received = cmd;
  }

  // Joint-limit rule on the readings of the previous tick.
  const LimitDecision dec = jointLimitRule(has, cmd, state_.position, state_.velocity, limit_);
  // execute(v): the driver takes v in 0.1 counts/s, sent as a rounded integer.
  auto execute = [&](double v) {
    state_.driver_command = std::round(v * counts_per_rad_ * 10.0) / (counts_per_rad_ * 10.0);
  };
  // An episode beyond the limit: the ticks whose previous reading is beyond it.
  if (std::fabs(state_.position) < limit_) refused_in_episode_ = stopped_in_episode_ = false;
  const auto event = [&](CommandEvent::Kind k, double v, bool* in_episode) {
    tick_events_.ev[static_cast<std::size_t>(tick_events_.n++)] = {
        0, k, tag, t, static_cast<float>(v), in_episode != nullptr && *in_episode};
    if (in_episode != nullptr) *in_episode = true;
  };
  if (has) {
    if (dec.forward) {
      execute(cmd);
    } else {
      ++state_.commands_refused;
    }
    event(dec.forward ? CommandEvent::Kind::Taken : CommandEvent::Kind::Refused, cmd,
          dec.forward ? nullptr : &refused_in_episode_);
  }
  if (dec.stop) {
    execute(0.0);
    ++state_.limit_stops;
    event(CommandEvent::Kind::LimitStop, 0.0, &stopped_in_episode_);
  }

  // Readings: torque (already through the HX711 chain), position r0x32, velocity r0x18 in
  // 0.1 counts/s (an integer on the wire).
  state_.torque = static_cast<float>(in.torque_reading);
  state_.position = static_cast<float>(static_cast<double>(in.position_counts) / counts_per_rad_);
  const double vel_raw = std::round(in.velocity_counts_s * 10.0);
  state_.velocity = static_cast<float>(vel_raw / 10.0 / counts_per_rad_);
  state_.last_packet =
      encodeTelemetry(static_cast<float>(state_.position), static_cast<float>(state_.velocity),
                      static_cast<float>(state_.torque));
  state_.t_tick = t;
  ++state_.ticks;
  // Fixed-rate schedule (the firmware waits out LOOP_TIME from the start of each loop).
  t_next_ += period_;
  if (t_next_ <= t) t_next_ = t + period_;
  return state_.driver_command;
}

}  // namespace fssim::devices
