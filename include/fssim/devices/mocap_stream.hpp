#pragma once
/// @file mocap_stream.hpp
/// @brief Motion capture streamed to a controller: the VICON poses of mocap.hpp (base marker,
/// every end effector, with the scenario's noise) captured at a fixed rate and delivered a
/// fixed latency later, as a real-time VICON stream reaches the lab's computer.
///
/// Frame j is captured at t_j = j / rate from the state at that time (noise from its own
/// random stream, independent of the scenario's captures) and delivered at t_j + latency, on
/// the first physics step at or after it. latest() is the newest delivered frame (its `t` is
/// the capture time). Preallocated: update() does not allocate.

#include <mujoco/mujoco.h>

#include <vector>

#include "fssim/devices/mocap.hpp"

namespace fssim::devices {

class MocapStream {
 public:
  /// Stream of `cm`'s markers at `rate_hz` with `latency` [s], noise `noise`, seeded by `seed`.
  MocapStream(const CompiledModel& cm, const MocapConfig& noise, double rate_hz, double latency,
              uint64_t seed);

  /// Captures a frame when one is due at d->time (d's forward pass current) and delivers the
  /// frames whose latency has passed. Call every physics step with ascending times.
  void update(const mjModel* m, const mjData* d);
  /// The newest delivered frame, or nullptr before the first arrives.
  const MocapSample* latest() const { return latest_ < 0 ? nullptr : &ring_[latest_]; }
  double rate() const { return rate_; }
  double latency() const { return latency_; }
  /// Random stream of the streamed frames' noise.
  static constexpr uint64_t kStream = 0x73747265616dull;

 private:
  Mocap mocap_;
  double rate_ = 100.0, latency_ = 0.0;
  long next_frame_ = 0;            // index j of the next frame to capture
  std::vector<MocapSample> ring_;  // captured, not necessarily delivered
  int head_ = 0, count_ = 0;       // undelivered frames: ring_[head_ .. head_ + count_)
  int latest_ = -1;                // ring index of the newest delivered frame
};

}  // namespace fssim::devices
