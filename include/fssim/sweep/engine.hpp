#pragma once
/// @file engine.hpp
/// @brief Running the pending cases of a sweep.
///
/// Local engine: a pool of worker processes, each the fssim binary itself running
/// `fssim sweep run-case DIR --stdin` (one process per worker: the MuJoCo passive-force hook
/// mjcb_passive is process-global, and a crash stays in its process). The driver hands out one
/// case at a time to whichever worker is free and reads "done I STATUS" back, so fast and slow
/// cases balance. Workers write the case records themselves, atomically. A worker that dies
/// while running a case (not by SIGINT/SIGTERM/SIGHUP) gets that case recorded as `crashed`
/// and is replaced; SIGINT/SIGTERM to the driver stop the workers and leave the finished
/// records for a resume. Worker stderr goes to DIR/logs/worker-K.log.
///
/// The `run-case` side: runWorkerCases() runs given cases, skipping those with a record.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fssim/sweep/case_builder.hpp"
#include "fssim/sweep/spec.hpp"
#include "fssim/sweep/sweep_dir.hpp"

namespace fssim::sweep {

struct LocalOptions {
  int workers = 0;            ///< 0: one per online CPU
  std::filesystem::path exe;  ///< the fssim binary (default: this one)
  bool progress = true;       ///< progress bar with ETA on stderr when it is a terminal
};

struct EngineRun {
  long ran = 0;  ///< cases run by this call
  long bad = 0;  ///< of them not ok
  bool interrupted = false;
  int workers = 0;  ///< workers used
};

/// Number of online CPUs.
int onlineCpus();

/// Runs `pending` on local workers.
EngineRun runLocal(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                   const std::vector<long>& pending, const LocalOptions& opt);

/// Runs `cases` in this process (a worker or a Slurm task), writing each record atomically;
/// cases that have a record are skipped. `done(i, status)` is called after each ("skipped"
/// for those skipped). Returns the number not ok.
long runWorkerCases(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                    const std::vector<long>& cases,
                    const std::function<void(long, const std::string&)>& done);

/// "0-9,12,15-20" for a sorted list of case numbers, and back (InputError-free: throws
/// std::invalid_argument on a malformed list).
std::string caseRanges(const std::vector<long>& cases);
std::vector<long> parseCaseRanges(const std::string& text);

}  // namespace fssim::sweep
