#pragma once
// The clocks of a lab log mapped onto the replay's time (internal to sim/replay; replay.hpp,
// point 1, says how).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <vector>

#include "fssim/replay/clock_fit.hpp"
#include "fssim/replay/log_streams.hpp"

namespace fssim::replay {

struct Alignment {
  double h0_ns = 0.0;          ///< host time of the replay's t = 0
  double ns_per_s = 1e9;       ///< host ns per replay second (s x 1e9)
  double period_ns = 0.0;      ///< the links' mean host period P
  double dt = 0.0;             ///< the replay's physics step [s]
  std::vector<ClockFit> link;  ///< per link
  /// Per link and telemetry sample, the replay tick m it is compared at; -1: not compared (a
  /// second datagram of its tick, or before t = 0).
  std::vector<std::vector<int64_t>> tel_tick;
  long same_tick = 0;  ///< telemetry dropped as a second datagram of its tick
  /// Per link and replay tick m, the host arrival of its telemetry [ns] (fitted where lost).
  std::vector<std::vector<double>> arrival;
  ClockFit vicon;
  std::vector<double> frame_at;  ///< per frame, its fitted replay time / dt (not rounded)
  std::vector<long> frame_step;  ///< per frame, the replay step it is compared at; -1 before 0
  double end_s = 0.0;            ///< the replay's end: the links' last tick plus kSpanMarginS [s]
  nlohmann::ordered_json json;   ///< summary.json's `clocks`
  /// The replay time at which a command sent to link k at host time h reaches its firmware
  /// [s]: between the ticks whose telemetry arrived just before and just after h (linear in h
  /// between those arrivals), so it is taken by the first tick whose telemetry came after it
  /// (one stamped at an arrival's very instant, a reply to that telemetry, by the next tick).
  /// Before tick 0's arrival: min(timeOf(h), 0).
  double commandTime(std::size_t k, int64_t h_ns) const;
  /// The replay time of host time h on the links' mean clock [s].
  double timeOf(int64_t h_ns) const { return (static_cast<double>(h_ns) - h0_ns) / ns_per_s; }
};

/// The alignment of `s` for firmware period `fw_period_s` and physics step `dt` [s]; InputError
/// for a stream too short to fit (fewer than two datagrams) or a host clock jump.
Alignment align(const LogStreams& s, double fw_period_s, double dt);

}  // namespace fssim::replay
