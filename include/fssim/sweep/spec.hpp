#pragma once
/// @file spec.hpp
/// @brief A sweep file (docs/SWEEPS.md): one base scenario, parameters written into it by
/// dotted paths, how their values combine into cases, and what is measured, plotted and
/// summarised. Read and validated in full by parseSweep(); every problem is an
/// fssim::InputError naming the sweep file, the line and the key. The parameter paths
/// themselves are checked against the scenario and testbed loaders by CaseBuilder
/// (case_builder.hpp), before anything runs.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace fssim::sweep {

/// A parameter value: the YAML scalar written into the document and, for numbers, the number.
struct Value {
  std::string text;     ///< as written into the scenario/testbed YAML (shortest round trip)
  double number = 0.0;  ///< the value when `numeric`
  bool numeric = false;
};

/// One step of a dotted path: a map key, or a list index (`index` >= 0).
struct PathStep {
  std::string key;
  int index = -1;
};

/// Where a parameter is written: `testbed.<key path>` (the scenario's testbed, through
/// `testbed.overrides`) or `scenario.<key path>`; keys separated by '.', list elements `[i]`.
struct ParamPath {
  enum class Root { Testbed, Scenario };
  Root root = Root::Scenario;
  std::string text;             ///< as written, e.g. "testbed.base.inertia[2]"
  std::vector<PathStep> steps;  ///< after the root
  int line = 0;                 ///< in the sweep file
  std::string key;              ///< its key in the sweep file, e.g. "parameters[1].path"
  /// The part after the root, e.g. "base.inertia[2]".
  std::string relative() const;
};

/// A swept quantity: its values, written to every one of its paths.
struct Parameter {
  std::string name;  ///< column of the results table
  std::vector<ParamPath> paths;
  std::vector<Value> values;  ///< expanded from `values`, `grid` or `random`
  int line = 0;
};

/// How parameters combine into cases: a tree whose leaves are parameters. A product runs every
/// combination (the last entry varies fastest), a zip takes the i-th value of every entry (all
/// entries must have the same count).
struct Combination {
  enum class Op { Leaf, Product, Zip };
  Op op = Op::Product;
  int parameter = -1;  ///< Leaf: index into SweepSpec::parameters
  std::vector<Combination> children;
  int line = 0;
};

/// A per-case metric: a number taken from the run.
struct MetricSpec {
  enum class Source {
    Summary,  ///< a field of the run's summary.json (scenario/outputs.hpp) by JSON path
    Compare,  ///< a field of the compare report (compare/report.hpp) by JSON path
    Derived,  ///< a quantity computed from the testbed and the run (derived.hpp)
    Ratio,    ///< one metric or parameter divided by another
  };
  std::string name;
  Source source = Source::Summary;
  std::string path;      ///< Summary/Compare: JSON path; Derived: the quantity's name
  int maneuver = -1;     ///< Derived per-maneuver quantities: index, -1 = max over all
  std::string num, den;  ///< Ratio: column names
  bool abs = false;      ///< take |value|
  int line = 0;
};

/// A gnuplot figure of the results table.
struct FigureSpec {
  enum class Type { Lines, Points, Map };
  std::string name;  ///< figures/<name>.png
  Type type = Type::Lines;
  std::string x;
  std::vector<std::string> y;  ///< Lines/Points: one curve each; Map: exactly one
  std::string z;               ///< Map: the column shown as colour
  std::string series;          ///< Lines/Points: one curve per distinct value of this column
  std::vector<std::pair<std::string, Value>> where;  ///< only rows with these column values
  bool log_x = false, log_y = false, log_z = false;
  std::vector<double> levels;  ///< horizontal lines (Lines/Points)
  std::string title, x_label, y_label;
  int width = 640, height = 420;
  int line = 0;
};

/// Where a metric crosses given levels as one parameter varies, per combination of the others
/// (thresholds.csv and the stdout summary).
struct ThresholdSpec {
  std::string name;
  std::string metric;  ///< the metric compared with each level
  std::string along;   ///< the parameter that varies
  std::string report;  ///< the column reported at the crossing (log-log interpolation)
  std::vector<double> levels;
  int line = 0;
};

/// Options of the slurm engine.
struct SlurmSpec {
  std::string partition, time, account;  ///< sbatch --partition, --time, --account ("": none)
  std::vector<std::string> extra;        ///< further sbatch arguments, verbatim
  long cases_per_task = 0;               ///< 0: automatic (slurm_engine.hpp)
};

struct SweepSpec {
  std::string name;
  std::string file;                ///< the sweep file
  std::filesystem::path scenario;  ///< the base scenario (resolved)
  uint64_t seed = 0;               ///< seeds random parameters and per-case seeds
  bool per_case_seed = false;      ///< `case_seed: per_case`: each case its own scenario seed
  std::vector<Parameter> parameters;
  Combination combination;
  std::vector<MetricSpec> metrics;
  std::vector<FigureSpec> figures;
  std::vector<ThresholdSpec> thresholds;
  SlurmSpec slurm;

  /// Number of cases.
  long cases() const;
  /// Index into each parameter's values for case `i` (0 <= i < cases()).
  std::vector<int> valueIndices(long i) const;
  /// Index of the parameter / metric called `name`, or -1.
  int parameterIndex(const std::string& name) const;
  int metricIndex(const std::string& name) const;
  /// Does any metric need a compare report / per-step state rows?
  bool needsCompare() const;
  bool needsEveryStep() const;
};

/// Reads and validates a sweep file. The scenario is looked up beside the sweep file first,
/// then in the source tree.
SweepSpec loadSweep(const std::filesystem::path& path);
SweepSpec parseSweep(const YAML::Node& root, const std::filesystem::path& file);

/// The scenario seed of case `i` with `case_seed: per_case` (splitmix64 of seed + i).
uint64_t perCaseSeed(uint64_t sweep_seed, long i);

}  // namespace fssim::sweep
