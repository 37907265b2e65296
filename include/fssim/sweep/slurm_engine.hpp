#pragma once
/// @file slurm_engine.hpp
/// @brief The slurm engine: the pending cases of a sweep as one Slurm job array.
///
/// Submission (submitSlurm): the pending cases are cut into contiguous chunks of
/// `cases_per_task`, one array task each, so the array has at most MaxArraySize tasks
/// (`scontrol show config`). Automatic chunking: cases_per_task = max(ceil(P / MaxArraySize),
/// ceil(P / C)) for P pending cases and C CPUs in the partition (`sinfo -h -o %C`): one task
/// per CPU, which keeps Slurm's per-task start-up (about a second here) a small share.
/// Written to DIR/slurm/submit-K/: `tasks.txt` (line t: the cases of task t, as ranges),
/// `job.sh` (the sbatch script: `fssim sweep run-case DIR --task-file tasks.txt --task
/// $SLURM_ARRAY_TASK_ID`, one CPU per task, log DIR/slurm/logs/%A_%a.log), and the job is
/// recorded in DIR/slurm/jobs.json. A task skips cases that have a record, so a requeued task
/// (node failure) redoes only what is missing.
///
/// Balancing (runSlurmTask): a task runs its own chunk first, then takes the cases of the other
/// chunks that no task has started yet, from their far end, so tasks that start late or run on
/// a slower CPU do not leave the others idle at the end. A task claims each case before running
/// it (an O_EXCL file submit-K/claims/NNNNNN naming the task; a requeued task takes back its
/// own claims).
///
/// Following (followSlurm): the records are counted (progress, ETA); the job counts as done
/// when every case has a record, or when `squeue` no longer lists it (then the cases without
/// a record are reported, with the task states from `sacct` where accounting is on).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "fssim/sweep/case_builder.hpp"
#include "fssim/sweep/spec.hpp"
#include "fssim/sweep/sweep_dir.hpp"

namespace fssim::sweep {

struct SlurmOptions {
  long cases_per_task = 0;    ///< 0: the sweep file's slurm.cases_per_task, else automatic
  int max_running = 0;        ///< > 0: at most this many tasks at once (--array=...%N)
  std::filesystem::path exe;  ///< the fssim binary the tasks run (default: this one)
  bool progress = true;
};

struct SlurmJob {
  std::string id;
  long tasks = 0;
  long cases_per_task = 0;
  long cases = 0;
  std::filesystem::path script;
};

/// Cases per task for `pending` cases (see above).
long autoCasesPerTask(long pending, long max_array_size, long cpus);
/// Contiguous chunks of at most `per_task` cases.
std::vector<std::vector<long>> chunkCases(const std::vector<long>& pending, long per_task);

/// MaxArraySize of the cluster (`scontrol show config`); throws std::runtime_error when
/// Slurm does not answer.
long slurmMaxArraySize();
/// CPUs of `partition` ("" = the default) from `sinfo`; 1 when unknown.
long slurmCpus(const std::string& partition);

/// Writes the task list and script, submits them with sbatch, records the job.
SlurmJob submitSlurm(const SweepSpec& spec, const SweepDir& dir, const std::vector<long>& pending,
                     const SlurmOptions& opt);

/// Is the job still queued or running? (`squeue`; false once Slurm no longer knows it.)
bool slurmJobActive(const std::string& id);
/// The ids of the jobs submitted for this folder (DIR/slurm/jobs.json).
std::vector<std::string> slurmJobs(const SweepDir& dir);

/// Waits until every case of `cases` has a record or the job has left the queue; returns
/// notes on cases left without a record (empty when all finished).
std::vector<std::string> followSlurm(const SweepSpec& spec, const SweepDir& dir,
                                     const SlurmJob& job, const std::vector<long>& cases,
                                     bool progress);

/// The order task `task` of a tasks.txt of `tasks` chunks tries cases in: its own chunk, then
/// each other chunk (task + 1, task + 2, ... round) from its last case back.
std::vector<long> taskOrder(const std::vector<std::vector<long>>& chunks, long task);

/// Runs array task `task` of `task_file` (balancing, above): each case of taskOrder that this
/// task claims first is run with runWorkerCases. Returns the number not ok. InputError naming
/// the file when it is malformed or has no task `task`.
long runSlurmTask(const SweepSpec& spec, const CaseBuilder& b, const SweepDir& dir,
                  const std::filesystem::path& task_file, long task,
                  const std::function<void(long, const std::string&)>& done);

}  // namespace fssim::sweep
