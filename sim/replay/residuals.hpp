#pragma once
// Residual statistics of a replay per quantity and segment (internal to sim/replay).

#include <array>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace fssim::replay {

/// max |r| and RMS of a quantity's residuals, over the whole replay and per segment.
class ResidualStats {
 public:
  explicit ResidualStats(std::vector<std::string> quantities);
  /// Residual `r` of quantity `q` in a maneuvering (or coasting) part.
  void add(std::size_t q, double r, bool maneuvering);
  /// {quantity: {all|maneuvering|coasting: {n, max_abs, rms}}}.
  nlohmann::ordered_json json() const;

 private:
  struct Acc {
    long n = 0;
    double max_abs = 0.0, sum_sq = 0.0;
  };
  std::vector<std::string> names_;
  std::vector<std::array<Acc, 3>> acc_;  ///< all, maneuvering, coasting
};

/// The angle a - b wrapped to (-pi, pi] [rad].
inline double angleDiff(double a, double b) {
  double d = std::remainder(a - b, 2.0 * M_PI);
  if (d <= -M_PI) d += 2.0 * M_PI;
  return d;
}

/// The segments of a replay: maneuvering or coasting spans [from, to) of replay time.
class Segments {
 public:
  /// The state at time t (called in time order).
  void at(double t, bool maneuvering);
  /// [{kind, from_s, to_s}, ...] closed at `t_end`.
  nlohmann::ordered_json json(double t_end) const;

 private:
  std::vector<std::pair<double, bool>> starts_;
};

}  // namespace fssim::replay
