#pragma once
/// @file compare_job.hpp
/// @brief The comparison job (`fssim compare`, fssim.compare): a scenario run with a state row
/// per step, its base drift compared with the analytic predictions (docs/COMPARE.md), written
/// when asked for (compare.json, compare.csv, the gnuplot script and plots) with, optionally,
/// the ghost video. The CLI's baseline regression mode works on the result.

#include <filesystem>
#include <memory>
#include <optional>

#include "fssim/compare/comparison.hpp"
#include "fssim/compare/ghost_video.hpp"
#include "fssim/compare/report.hpp"
#include "fssim/simulation/runner.hpp"

namespace fssim::jobs {

struct CompareJob {
  std::shared_ptr<const Scenario> scenario;
  double max_duration = 0.0;  ///< stop the run after this simulated time [s] (0: the whole run)
  bool progress = false;      ///< run progress on stderr
  std::optional<std::filesystem::path> dir;  ///< the comparison's files go here (none: no file)
  bool plots = true;                         ///< run gnuplot (with dir)
  std::optional<compare::GhostVideoOptions> video;  ///< the ghost video too (with dir)
};

struct CompareResult {
  RunResult run;
  compare::Comparison comparison;
  compare::WrittenOutputs written;  ///< files and notices of writeComparison (with dir)
  RenderResult video;               ///< the ghost video (with dir and video)
};

/// Runs the job: the simulation (compiled once, checked against the scenario), the
/// comparison, then the files asked for.
CompareResult runCompare(const CompareJob& job);

}  // namespace fssim::jobs
