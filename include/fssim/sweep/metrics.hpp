#pragma once
/// @file metrics.hpp
/// @brief The metrics of one case (the `metrics:` of a sweep file) from its scenario and run:
/// fields of the run summary (scenario/outputs.hpp summaryJson) and of the compare report
/// (compare/report.hpp reportJson of compare::compareRun), derived quantities (derived.hpp),
/// ratios of columns. A metric that cannot be had is NaN (written as an empty cell / null)
/// with the reason.

#include <string>
#include <vector>

#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

struct MetricValues {
  std::vector<double> values;  ///< one per SweepSpec::metrics, NaN when missing
  std::string error;           ///< first reason a metric is missing ("" when none)
};

/// The metrics of a finished run. `param_values` are the case's parameter values (for ratios).
MetricValues evaluateMetrics(const SweepSpec& spec, const Scenario& s, const RunResult& r,
                             const std::vector<Value>& param_values);

/// Runs an opened case (`sim`, fresh from its Simulation constructor: the case's one compiled
/// model) as a case is run: through runSimulation, in memory (nothing written), no progress;
/// one state row per physics step when a metric needs it (compare::runForComparison).
/// `max_duration` > 0 shortens it.
RunResult runCaseSimulation(const SweepSpec& spec, Simulation& sim, double max_duration = 0.0);

/// Checks the JSON paths of the `summary:` and `compare:` metrics against a short run of `s`
/// (case 0, a few ground-station ticks; its own Simulation): a key the documents do not have is an
/// InputError at the metric's line with a did-you-mean from the document's keys. An index past
/// the end of a list (the short run has fewer maneuvers or captures) is left to the cases.
void validateMetrics(const SweepSpec& spec, const Scenario& s);

}  // namespace fssim::sweep
