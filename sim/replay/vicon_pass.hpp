#pragma once
// The Vicon half of a replay (internal to sim/replay): the replay's noise-free motion capture at
// every step, the lag between the Vicon stream and the links' telemetry estimated from it, and
// the frames compared at that lag (replay.hpp, points 1 and 4).
//
// The arrivals alone cannot tell a frame's instant from its latency: a frame taken at X arrives
// at X + L_v, a tick at Y at Y + L_t, and only the sums are seen; and the Vicon clock's rate
// against the links' is known only as well as the two host-clock lines give it (the links' 10 Hz
// line is the weaker one). The motion tells both: frame i, whose arrival puts it at step k_i,
// is compared against the replay's capture at step
//     k_i' = round(x_i + s + d (x_i - x_0)),   x_i the unrounded k_i,
// first on the grid s in [-S, S] whole steps, d = j delta (delta = 0.5 / span steps, |j| <= J
// from the lines' rate uncertainty, at most kMaxDrifts), then around the best on a grid ten
// times finer in s and five in d (a fraction of a step: x_0 is not on the step grid); the
// (s, d) whose sum of squared position residuals (every object, x and y) is least is the
// estimate (the centre of the candidates within round-off of the least: rounding to whole
// steps makes the least a small region; the coarse grid's ties go to the smallest |d|, |s|). When
// the cost does not vary by more than (1 um)^2 per frame over the candidates (nothing moved
// enough), the lag is undetermined and s = d = 0; when the least lies at the edge of the range
// searched, the lag found is used but not determined either (the truth may lie beyond).

#include <cstdint>
#include <vector>

#include "fssim/devices/mocap.hpp"
#include "fssim/replay/replay.hpp"
#include "fssim/simulation/simulation.hpp"
#include "replay/alignment.hpp"
#include "replay/residuals.hpp"

namespace fssim::replay {

/// Largest |j| of the drift candidates.
inline constexpr long kMaxDrifts = 40;

struct ViconLag {
  double shift = 0.0;       ///< frames compared at their step + shift (at the first frame)
  double drift = 0.0;       ///< plus drift x (steps since the first frame)
  /// The cost varies with the candidates and its least is inside the range searched.
  bool determined = false;
  /// The least cost lies at the edge of the range (|s| within half a step of S, |d| within half
  /// a grid step of the largest drift): the (s, d) found are used, but not determined.
  bool at_edge = false;
  double cost_best = 0.0, cost_unshifted = 0.0;  ///< sum of squared residuals [m^2]
};

class ViconPass {
 public:
  ViconPass(const Simulation& sim, std::size_t n_objects, long steps);
  /// The capture of step `steps recorded so far` (after its updateDevices). No allocation.
  void record(const Simulation& sim, bool moving);
  /// The (s, d) as above for S = max_shift and drifts up to max_drift.
  ViconLag estimateLag(const LogStreams& s, const Alignment& a, long max_shift,
                       double max_drift) const;
  /// The rows (ReplayResult::vicon_rows) and statistics of the frames at `lag`.
  void compare(const LogStreams& s, const Alignment& a, const ViconLag& lag, ReplayResult& r,
               ResidualStats& stats) const;
  /// Whether step k was maneuvering.
  bool moving(long k) const { return moving_[static_cast<std::size_t>(k)] != 0; }

 private:
  const double* pose(long k) const {
    return pose_.data() + static_cast<std::size_t>(k) * 3 * n_obj_;
  }
  /// The step frame i is compared at under (shift, drift) (may be outside the replay).
  long stepOf(const Alignment& a, std::size_t i, double shift, double drift) const;
  /// Sum of squared x, y residuals of the frames at (shift, drift) whose steps are `margin`
  /// inside the recorded ones.
  double cost(const LogStreams& s, const Alignment& a, double shift, double drift,
              long margin) const;
  /// The least cost of the grid shift0 + i ds (|i| <= ns) x drift0 + j dd (|j| <= nd) into
  /// `lag`; returns the largest cost seen.
  double search(const LogStreams& s, const Alignment& a, long margin, double shift0, double ds,
                long ns, double drift0, double dd, long nd, ViconLag& lag) const;

  devices::Mocap truth_;
  devices::MocapSample sample_;
  std::size_t n_obj_;
  std::vector<double> pose_;  ///< per step, x, y, yaw of each object
  std::vector<uint8_t> moving_;
};

}  // namespace fssim::replay
