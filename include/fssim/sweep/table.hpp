#pragma once
/// @file table.hpp
/// @brief The results of a sweep, rebuilt from its case records (never from a run in memory),
/// so the bytes do not depend on the engine, the number of workers or the order cases ran in.
///
/// - `results.csv`: `case,status,seed,<parameters>,<metrics>,reason`, one row per case in case
///   order; numbers shortest round trip; a missing metric is an empty cell; status `missing`
///   for a case without a record;
/// - `results.jsonl`: one JSON object per case, same content;
/// - `thresholds.csv`: `threshold,along,level,<parameters>,report,value,note`: for each
///   threshold, each combination of the other parameters and each level, the value of the
///   `report` column where the metric crosses the level as `along` grows (first sign change of
///   metric - level between neighbouring values of `along`, interpolated linearly in
///   log(metric) against log(report), or linearly when either is not positive); `note` says
///   why a value is empty (never crosses, already past the level at the first value).

#include <string>
#include <vector>

#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/spec.hpp"
#include "fssim/sweep/sweep_dir.hpp"

namespace fssim::sweep {

struct Table {
  std::vector<CaseRecord> rows;  ///< one per case, in order (status "missing" when no record)
  long ok = 0, failed = 0, diverged = 0, crashed = 0, missing = 0;
  long bad() const { return failed + diverged + crashed + missing; }
};

/// Reads the records of cases 0..spec.cases()-1 from `dir`.
Table collectTable(const SweepSpec& spec, const SweepDir& dir);

/// The value of column `name` (case, seed, a parameter, a metric) in a row; NaN when it is not
/// a number.
double columnValue(const SweepSpec& spec, const CaseRecord& r, const std::string& name);

std::string resultsCsv(const SweepSpec& spec, const Table& t);
std::string resultsJsonl(const SweepSpec& spec, const Table& t);

/// One threshold crossing.
struct Crossing {
  int threshold = 0;  ///< index into SweepSpec::thresholds
  double level = 0.0;
  std::vector<Value> group;  ///< the other parameters' values (the `along` entry is empty)
  double value = 0.0;        ///< NaN when there is no crossing
  std::string note;
};

std::vector<Crossing> thresholdCrossings(const SweepSpec& spec, const Table& t);
std::string thresholdsCsv(const SweepSpec& spec, const std::vector<Crossing>& c);

/// The stdout summary of the results (counts, metric ranges, thresholds, failed cases).
std::string resultsSummary(const SweepSpec& spec, const Table& t, const std::vector<Crossing>& c);

/// Writes results.csv, results.jsonl and (with thresholds) thresholds.csv into `dir`
/// atomically; returns their paths.
std::vector<std::filesystem::path> writeTables(const SweepSpec& spec, const Table& t,
                                               const std::vector<Crossing>& c, const SweepDir& dir);

}  // namespace fssim::sweep
