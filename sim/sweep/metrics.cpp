#include "fssim/sweep/metrics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <optional>

#include "fssim/compare/comparison.hpp"
#include "fssim/compare/report.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/sweep/derived.hpp"
#include "fssim/sweep/json_path.hpp"
#include "fssim/sweep/param_space.hpp"

namespace fssim::sweep {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Ground-station ticks of the short run that validates the metric paths.
constexpr long kValidationTicks = 3;

bool needsSummary(const SweepSpec& spec) {
  for (const auto& m : spec.metrics)
    if (m.source == MetricSpec::Source::Summary) return true;
  return false;
}

bool needsManeuvers(const SweepSpec& spec) {
  for (const auto& m : spec.metrics)
    if (m.source == MetricSpec::Source::Derived && derivedPerManeuver(m.path)) return true;
  return false;
}

// The JSON documents a run's metrics read.
struct Documents {
  std::optional<nlohmann::ordered_json> summary, compare;
  std::string compare_error;
};

Documents documents(const SweepSpec& spec, const Scenario& s, const RunResult& r) {
  Documents d;
  if (needsSummary(spec)) d.summary = nlohmann::ordered_json::parse(summaryJson(s, r));
  if (spec.needsCompare()) {
    try {
      d.compare = compare::reportJson(compare::compareRun(s, r));
    } catch (const std::exception& e) {
      d.compare_error = e.what();
    }
  }
  return d;
}

// A column's value in this case: a parameter (numbers only) or an earlier metric.
double columnValue(const SweepSpec& spec, const std::string& name, const std::vector<Value>& params,
                   const std::vector<double>& metrics) {
  const int p = spec.parameterIndex(name);
  if (p >= 0) {
    const Value& v = params[static_cast<std::size_t>(p)];
    return v.numeric ? v.number : kNaN;
  }
  return metrics[static_cast<std::size_t>(spec.metricIndex(name))];
}

}  // namespace

RunResult runCaseSimulation(const SweepSpec& spec, Simulation& sim, double max_duration) {
  if (spec.needsEveryStep()) return compare::runForComparison(sim, max_duration, false);
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  ro.max_duration = max_duration;
  return runSimulation(sim, ro);
}

MetricValues evaluateMetrics(const SweepSpec& spec, const Scenario& s, const RunResult& r,
                             const std::vector<Value>& param_values) {
  MetricValues out;
  out.values.assign(spec.metrics.size(), kNaN);
  const Documents d = documents(spec, s, r);
  std::vector<ManeuverFigures> maneuvers;
  std::string maneuver_error;
  if (needsManeuvers(spec)) {
    try {
      maneuvers = maneuverFigures(s, r);
    } catch (const std::exception& e) {
      maneuver_error = e.what();
    }
  }
  const auto miss = [&](const MetricSpec& m, const std::string& why) {
    if (out.error.empty()) out.error = fmt::format("metric '{}': {}", m.name, why);
  };
  for (std::size_t k = 0; k < spec.metrics.size(); ++k) {
    const MetricSpec& m = spec.metrics[k];
    double v = kNaN;
    switch (m.source) {
      case MetricSpec::Source::Summary:
      case MetricSpec::Source::Compare: {
        const bool sum = m.source == MetricSpec::Source::Summary;
        const auto& doc = sum ? d.summary : d.compare;
        if (!doc) {
          miss(m, "no compare report: " + d.compare_error);
          break;
        }
        const JsonLookup l = lookupNumber(*doc, parseKeyPath(m.path));
        if (l.found) {
          v = l.value;
        } else {
          miss(m, fmt::format("{} '{}': {}", sum ? "summary" : "compare", m.path, l.why));
        }
        break;
      }
      case MetricSpec::Source::Derived:
        if (derivedPerManeuver(m.path) && !maneuver_error.empty()) {
          miss(m, maneuver_error);
          break;
        }
        try {
          v = derivedValue(m.path, m.maneuver, s, maneuvers);
        } catch (const std::exception& e) {
          miss(m, e.what());
        }
        break;
      case MetricSpec::Source::Ratio:
        v = columnValue(spec, m.num, param_values, out.values) /
            columnValue(spec, m.den, param_values, out.values);
        break;
    }
    out.values[k] = m.abs ? std::abs(v) : v;
  }
  return out;
}

void validateMetrics(const SweepSpec& spec, const Scenario& s) {
  if (!needsSummary(spec) && !spec.needsCompare()) return;
  const double t =
      std::min(s.duration, static_cast<double>(kValidationTicks * s.steps_per_tick) * s.timestep);
  Simulation sim(std::make_shared<const Scenario>(s));
  const RunResult r = runCaseSimulation(spec, sim, t);
  const Documents d = documents(spec, s, r);
  for (std::size_t k = 0; k < spec.metrics.size(); ++k) {
    const MetricSpec& m = spec.metrics[k];
    if (m.source != MetricSpec::Source::Summary && m.source != MetricSpec::Source::Compare)
      continue;
    const bool sum = m.source == MetricSpec::Source::Summary;
    const auto& doc = sum ? d.summary : d.compare;
    if (!doc) continue;  // the short run is too short to compare: left to the cases
    const JsonLookup l = lookupNumber(*doc, parseKeyPath(m.path));
    if (!l.found && !l.past_end)
      throw InputError(spec.file, m.line,
                       fmt::format("metrics[{}].{}", k, sum ? "summary" : "compare"),
                       fmt::format("metric '{}': {} has no '{}': {}", m.name,
                                   sum ? "the run summary" : "the compare report", m.path, l.why));
  }
}

}  // namespace fssim::sweep
