#pragma once
/// @file reactionless_job.hpp
/// @brief The reactionless job (`fssim reactionless`, fssim.reactionless): the planned move of a
/// scenario's `reactionless:` goal run through the device emulation, then the naive move of the
/// same end configuration, each measured (docs/REACTIONLESS.md). The CLI and Python describe
/// the job and print or return its result; neither repeats the runs or the file layout.
///
/// Files (when asked for): DIR/reactionless/ and DIR/naive/ hold each run's outputs and renders
/// (fssim/jobs/run_outputs.hpp); DIR/reactionless.json the report (writeReactionlessReport).

#include <filesystem>
#include <memory>
#include <string>

#include "fssim/reactionless/maneuver.hpp"
#include "fssim/simulation/runner.hpp"

namespace fssim::jobs {

struct ReactionlessJob {
  std::shared_ptr<const Scenario> scenario;  ///< with a `reactionless:` section
  bool naive = true;         ///< run the naive move too (when the section asks for it)
  bool write_files = true;   ///< each run's files into dir/reactionless and dir/naive
  std::filesystem::path dir; ///< "" : the parent of the scenario's outputs.dir
  bool render = true;        ///< the scenarios' render requests (with write_files)
  bool progress = false;     ///< render progress on stderr
};

struct ReactionlessResult {
  reactionless::ManeuverScenario ms;
  std::filesystem::path dir;  ///< where the files went (when written)
  RunResult run, naive_run;
  reactionless::MoveMetrics rl, naive;
  bool with_naive = false;  ///< the naive move was run (and measured, when complete)

  /// The run that stopped early (the job stops there: run, else naive_run), or nullptr.
  const RunResult* stoppedRun() const;
  /// The scenario of stoppedRun() (ms.scenario or ms.naive).
  const Scenario& stoppedScenario() const;

  /// reactionless.json (both runs side by side).
  std::string json() const;
  /// The summary `fssim reactionless` prints.
  std::string summary() const;
};

/// Runs the job. Throws InputError when the scenario has no `reactionless:` section.
ReactionlessResult runReactionless(const ReactionlessJob& job);

/// Writes `r.json()` to DIR/reactionless.json; returns the path.
std::filesystem::path writeReactionlessReport(const ReactionlessResult& r);

}  // namespace fssim::jobs
