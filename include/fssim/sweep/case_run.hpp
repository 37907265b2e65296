#pragma once
/// @file case_run.hpp
/// @brief One sweep case: its scenario made and run, its metrics taken, and its record (the
/// case JSON, `cases/NNN/NNNNNN.json` in the sweep folder) with the parameters and seed it ran
/// with. A record depends on nothing but the sweep's inputs (no wall time, host or worker), so
/// every engine writes the same bytes.
///
/// Status: `ok`; `diverged` (the run stopped early: RunResult::error); `failed` (the loaders
/// refused the case's values, the run threw, or a metric could not be had); `crashed` (the
/// worker process running it died: written by the engine).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/sweep/case_builder.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

struct CaseRecord {
  long index = 0;
  uint64_t seed = 0;
  std::vector<Value> values;    ///< one per SweepSpec::parameters
  std::string status;           ///< ok | diverged | failed | crashed
  std::string reason;           ///< why, when not ok
  std::vector<double> metrics;  ///< one per SweepSpec::metrics, NaN when missing
  double t_end = 0.0;           ///< simulated time reached [s]
  long steps = 0;               ///< physics steps done

  bool ok() const { return status == "ok"; }
};

/// The record of case i before it runs: index, seed, parameter values.
CaseRecord caseSkeleton(const SweepSpec& spec, const CaseBuilder& b, long i);

/// What a case ran, kept for `fssim sweep rerun` (to write the run's files and renders on the
/// case's own compiled model).
struct CaseOutputs {
  std::unique_ptr<Simulation> sim;  ///< null when the case's scenario did not load or open
  RunResult run;
};

/// Runs case i and returns its record. Never throws for a problem of the case itself.
/// The case's scenario is parsed once (CaseBuilder::caseScenario) and opened once: one
/// Simulation, so one model compilation per case (tested with CompiledModel::compileCount).
/// `keep`, when given, receives the simulation and the run.
CaseRecord runCase(const SweepSpec& spec, const CaseBuilder& b, long i,
                   CaseOutputs* keep = nullptr);

/// The case JSON (ordered keys, shortest round-trip numbers, NaN as null), ending with its
/// "checksum": "fnv1a64:" + 16 hex digits of FNV-1a 64 over the compact JSON of every other key
/// (recordProblem checks it).
std::string caseJson(const SweepSpec& spec, const CaseRecord& r);
/// Why `text` is not a whole, unedited case record, "" when it is: empty, not JSON (a write cut
/// short), no checksum, or a checksum its content does not match (edited by hand).
std::string recordProblem(const std::string& text);
/// Reads a case JSON written by caseJson; throws std::runtime_error naming `file` when it does
/// not match the sweep (other parameters or metrics).
CaseRecord parseCaseJson(const SweepSpec& spec, const std::string& text, const std::string& file);

/// Whether two case JSON texts record the same case: equal in every key but `provenance` and
/// `checksum` (a
/// rerun by another fssim build that gives the same numbers reproduces the case). A text that is
/// not JSON equals nothing.
bool sameCase(const std::string& a, const std::string& b);

}  // namespace fssim::sweep
