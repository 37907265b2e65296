#pragma once
// The figures of a finished run (internal to sim/simulation): base start and end, per-link
// peaks and packet counts, the momentum and CoM residuals, the true end-effector poses.

#include <span>
#include <vector>

#include "fssim/simulation/pad_edge_watch.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"

namespace fssim {

/// A joint this far past its travel [rad or m] (beyond MuJoCo's soft-limit give) is flagged.
inline constexpr double kLimitFlagTol = 1e-3;

/// What a run's state rows say, gathered row by row as they are recorded (so the rows need not
/// be kept: the twin streams them): the first and last rows, max |tau_i| and |qdot_i| per link,
/// max |P|, |L| per component, max |c(t) - c(0)| (the CoM drift), and per link the first row
/// whose q is past the travel by more than kLimitFlagTol. add() allocates nothing.
class RowFigures {
 public:
  /// `row_cols`: the width of the rows add() takes (the sampler's columns first; default: only
  /// those).
  RowFigures(const Testbed& tb, const StateSampler& cols, int row_cols = 0);
  void add(std::span<const double> row);
  long rows() const { return rows_; }
  /// The first and the last row added, whole (zeros before the first).
  const std::vector<double>& first() const { return first_; }
  const std::vector<double>& last() const { return last_; }
  /// base_start, base_end, links (name, q_end, peaks), momentum_max_abs and com_drift of `r`.
  void fill(const Testbed& tb, RunResult& r) const;
  /// The physics flags of the joints past their travel whose firmware made no limit stop
  /// (r.links[i].limit_stops already set).
  void flagJointsPastLimits(const Testbed& tb, RunResult& r) const;

 private:
  struct PerLink {
    double peak_torque = 0.0, peak_speed = 0.0, q_past = 0.0, t_past = -1.0;
    bool over = false;
  };
  const StateSampler& cols_;
  std::vector<double> lower_, upper_;  ///< per link; lower >= upper: no travel to check
  std::vector<PerLink> links_;
  std::vector<double> first_, last_;
  Eigen::Matrix<double, 6, 1> momentum_ = Eigen::Matrix<double, 6, 1>::Zero();
  double com_drift_ = 0.0;
  long rows_ = 0;
};

/// Fills r's figures from the rows' figures `rows` and `sim`'s devices (r.telemetry's accepted
/// packets added to `accepted`, per link; r.complete already set), and the physics flags (pads
/// off the table, joints past their travel).
void fillRunFigures(const Simulation& sim, const RowFigures& rows, const PadEdgeWatch& pads,
                    const std::vector<int64_t>& accepted, RunResult& r);

}  // namespace fssim
