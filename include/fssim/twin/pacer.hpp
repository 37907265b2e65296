#pragma once
/// @file pacer.hpp
/// @brief Pacing the simulation to the wall clock, and the figures of how well it kept up.
///
/// Physics step k of simulated time t_k is due at the wall time W(t_k) = W_0 + (t_k - t_0) / K
/// (K = speed, t_0 and W_0 the start). The lag of a step is how late it started: now - W(t_k)
/// (>= 0; a late twin catches up by stepping without waiting).

#include <chrono>
#include <vector>

#include "fssim/twin/udp_socket.hpp"

namespace fssim::twin {

class Pacer {
 public:
  explicit Pacer(double speed = 1.0) : speed_(speed) {}
  void start(double t_sim, Clock::time_point now) {
    t0_ = t_sim;
    w0_ = now;
  }
  /// W(t).
  Clock::time_point due(double t_sim) const {
    return w0_ + std::chrono::duration_cast<Clock::duration>(
                     std::chrono::duration<double>((t_sim - t0_) / speed_));
  }
  /// The simulated time whose step is due at wall time w.
  double simTimeAt(Clock::time_point w) const {
    return t0_ + std::chrono::duration<double>(w - w0_).count() * speed_;
  }
  /// Wall seconds since the start.
  double wallSince(Clock::time_point w) const {
    return std::chrono::duration<double>(w - w0_).count();
  }
  double speed() const { return speed_; }
  Clock::time_point startWall() const { return w0_; }

 private:
  double speed_ = 1.0;
  double t0_ = 0.0;
  Clock::time_point w0_{};
};

/// n, mean, median, 99th percentile and largest of a set of samples (0 when empty).
struct TimingSummary {
  long n = 0;
  double mean = 0.0, p50 = 0.0, p99 = 0.0, max = 0.0;
};
/// The summary of `samples` (sorted in place).
TimingSummary summarize(std::vector<double>& samples);

/// Lag figures per window of wall time: the largest and the mean lag in each, to show whether the
/// lag grows over a long run.
struct LagWindow {
  double wall_start = 0.0;       ///< [s] since the start
  double max = 0.0, mean = 0.0;  ///< [s]
  long steps = 0;
};

class LagMonitor {
 public:
  explicit LagMonitor(double window_s = 10.0, std::size_t reserve_windows = 64);
  /// One step started `lag` seconds late, `wall` seconds after the start.
  void record(double wall, double lag);
  /// Closes the open window (at the end of a run).
  void finish();
  const std::vector<LagWindow>& windows() const { return windows_; }
  double last() const { return last_; }
  double max() const { return max_; }
  long steps() const { return steps_; }

 private:
  double window_;
  LagWindow cur_;
  double sum_ = 0.0;
  bool open_ = false;
  std::vector<LagWindow> windows_;
  double last_ = 0.0, max_ = 0.0;
  long steps_ = 0;
};

}  // namespace fssim::twin
