#pragma once
/// @file baseline.hpp
/// @brief Regression mode of `fssim compare`: the comparison's key figures against a committed
/// baseline file (baselines/<scenario>.json, docs/COMPARE.md "Baselines").
///
/// A baseline holds named quantities, each with its value, a check and a tolerance:
/// - `equal`: |now - value| <= tol. Used for what the simulation and the thesis shortcut
///   produce (simulated drifts, frozen-attitude errors): a change means the physics, the
///   devices or the command plan changed. Written with tol = 1e-6 |value| + 1e-9.
/// - `at_most`: now <= value + tol. Used for the errors of the correct predictions (analytic,
///   informed): they may shrink, never grow. Written with tol = |value| + 1e-9 (at most double,
///   plus a floor at the integration noise).
/// Quantities: `t_end`, `sim.drift.{x,y,yaw}`, `<prediction>.{final_pos,final_yaw,max_pos,
/// max_yaw}` and the same per maneuver (`maneuver[i].sim_drift.x`, `maneuver[i].analytic.
/// final_pos`, ...); yaw errors as magnitudes. Units: m, rad, s.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/compare/comparison.hpp"

namespace fssim::compare {

enum class Check { Equal, AtMost };

struct Quantity {
  std::string name;
  double value = 0.0;
  Check check = Check::Equal;
  double tol = 0.0;
};

/// The quantities of a comparison with their default checks and tolerances.
std::vector<Quantity> quantities(const Comparison& c);

/// One quantity outside its tolerance, or missing on one side.
struct Regression {
  std::string name;
  double value = 0.0;     ///< now
  double baseline = 0.0;  ///< in the baseline
  double tol = 0.0;
  double excess = 0.0;  ///< by how much the check fails (beyond the tolerance)
  std::string message;  ///< one line saying which quantity regressed by how much
};

struct BaselineCheck {
  std::vector<Regression> regressions;
  int checked = 0;
  bool ok() const { return regressions.empty(); }
};

/// A baseline file: the run it was made from and its quantities.
struct Baseline {
  std::string scenario;
  /// > 0: made from a run shortened to this simulated time (`--max-duration`); a check must
  /// run the same shortened run.
  double max_duration = 0.0;
  std::vector<Quantity> quantities;
};

/// The baseline file's JSON for comparison `c` of a run shortened to `max_duration` (0: full).
nlohmann::ordered_json baselineJson(const Comparison& c, double max_duration = 0.0);

/// Writes baselineJson(c, max_duration) to `path` atomically.
void writeBaseline(const Comparison& c, const std::filesystem::path& path,
                   double max_duration = 0.0);

/// Reads a baseline file; a malformed one throws fssim::InputError naming the file and key.
Baseline readBaseline(const std::filesystem::path& path);

/// Checks `c` against `base`. A quantity in only one of them is a regression too (the scenario
/// changed: the baseline must be rewritten).
BaselineCheck checkBaseline(const Comparison& c, const std::vector<Quantity>& base);

}  // namespace fssim::compare
