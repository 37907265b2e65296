#include "fssim/twin/pacer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace fssim::twin {

TimingSummary summarize(std::vector<double>& samples) {
  TimingSummary s;
  s.n = static_cast<long>(samples.size());
  if (samples.empty()) return s;
  std::sort(samples.begin(), samples.end());
  const auto at = [&](double q) {
    // Nearest-rank percentile.
    const std::size_t i = static_cast<std::size_t>(std::ceil(q * static_cast<double>(s.n))) - 1;
    return samples[std::min(i, samples.size() - 1)];
  };
  s.mean = std::accumulate(samples.begin(), samples.end(), 0.0) / static_cast<double>(s.n);
  s.p50 = at(0.50);
  s.p99 = at(0.99);
  s.max = samples.back();
  return s;
}

LagMonitor::LagMonitor(double window_s, std::size_t reserve_windows) : window_(window_s) {
  windows_.reserve(reserve_windows);
}

void LagMonitor::record(double wall, double lag) {
  if (open_ && wall >= cur_.wall_start + window_) finish();
  if (!open_) {
    cur_ = LagWindow{};
    cur_.wall_start = window_ * std::floor(wall / window_);
    sum_ = 0.0;
    open_ = true;
  }
  cur_.max = std::max(cur_.max, lag);
  sum_ += lag;
  ++cur_.steps;
  last_ = lag;
  max_ = std::max(max_, lag);
  ++steps_;
}

void LagMonitor::finish() {
  if (!open_) return;
  cur_.mean = cur_.steps > 0 ? sum_ / static_cast<double>(cur_.steps) : 0.0;
  windows_.push_back(cur_);
  open_ = false;
}

}  // namespace fssim::twin
