#pragma once
// The Vicon half of a replay (internal to sim/replay): the replay's noise-free motion capture at
// every step, the lag between the Vicon stream and the links' telemetry estimated from it, and
// the frames compared at that lag (replay.hpp, points 1 and 4).
//
// The arrivals alone cannot tell a frame's instant from its latency: a frame taken at X arrives
// at X + L_v, a tick at Y at Y + L_t, and only the sums are seen. The motion can: the frames
// are compared against the replay's capture shifted by s steps, s in [-S, S], and the shift
// whose sum of squared position residuals (every object, x and y) is least is the estimate
// (ties: the smallest |s|). When the cost does not vary by more than (1 um)^2 per frame over
// the shifts (nothing moved enough), the lag is undetermined and s = 0.

#include <cstdint>
#include <vector>

#include "fssim/devices/mocap.hpp"
#include "fssim/replay/replay.hpp"
#include "fssim/simulation/simulation.hpp"
#include "replay/alignment.hpp"
#include "replay/residuals.hpp"

namespace fssim::replay {

struct ViconLag {
  long shift = 0;                                ///< frames compared at their step + shift
  bool determined = false;                       ///< the cost varies with the shift
  double cost_best = 0.0, cost_unshifted = 0.0;  ///< sum of squared residuals [m^2]
};

class ViconPass {
 public:
  ViconPass(const Simulation& sim, std::size_t n_objects, long steps);
  /// The capture of step `steps recorded so far` (after its updateDevices). No allocation.
  void record(const Simulation& sim, bool moving);
  ViconLag estimateLag(const LogStreams& s, const Alignment& a, long max_shift) const;
  /// The rows (ReplayResult::vicon_rows) and statistics of the frames at `shift`.
  void compare(const LogStreams& s, const Alignment& a, long shift, ReplayResult& r,
               ResidualStats& stats) const;
  /// Whether step k was maneuvering.
  bool moving(long k) const { return moving_[static_cast<std::size_t>(k)] != 0; }

 private:
  const double* pose(long k) const {
    return pose_.data() + static_cast<std::size_t>(k) * 3 * n_obj_;
  }
  /// Sum of squared x, y residuals of the frames whose steps +- max_shift are recorded.
  double cost(const LogStreams& s, const Alignment& a, long shift, long max_shift) const;

  devices::Mocap truth_;
  devices::MocapSample sample_;
  std::size_t n_obj_;
  std::vector<double> pose_;  ///< per step, x, y, yaw of each object
  std::vector<uint8_t> moving_;
};

}  // namespace fssim::replay
