#pragma once
/// @file sweep_dir.hpp
/// @brief The folder of one sweep (docs/SWEEPS.md, "Where results land"):
///
///     DIR/sweep.json               what the folder holds: sweep file, inputs' fingerprint, counts
///     DIR/cases/000/000017.json    one record per finished case (case_run.hpp), written
///                                  atomically; 1000 per subfolder
///     DIR/results.csv, .jsonl      the table (table.hpp), rebuilt from the records
///     DIR/thresholds.csv           threshold crossings (when the sweep asks for them)
///     DIR/figures/NAME.png         figures (figures.hpp) with their .gp and .dat
///     DIR/logs/                    worker stderr (local engine); set-aside.log (below)
///     DIR/slurm/                   job scripts, task lists, task logs, submitted jobs
///
/// A finished case is one whose record is whole and unedited (its checksum matches,
/// case_run.hpp): an interrupted sweep resumes by running the others. A record that is not (a
/// write cut short by a crash or a full disk, an empty file, a hand edit) is set aside, renamed
/// NNNNNN.json.set-aside-K with a line in logs/set-aside.log and on stderr, and its case runs
/// again; nothing is ever used from it. The fingerprint (below) makes sure a folder is only resumed or collected with the
/// inputs it was started with.

#include <filesystem>
#include <string>
#include <vector>

#include "fssim/sweep/case_builder.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

/// What sweep.json says.
struct Manifest {
  std::string name;
  std::filesystem::path sweep_file;  ///< absolute
  std::string fingerprint;           ///< 16 hex digits
  long cases = 0;
};

class SweepDir {
 public:
  explicit SweepDir(std::filesystem::path root);

  const std::filesystem::path& root() const { return root_; }
  std::filesystem::path manifestFile() const { return root_ / "sweep.json"; }
  std::filesystem::path caseFile(long i) const;
  std::filesystem::path casesDir() const { return root_ / "cases"; }
  std::filesystem::path slurmDir() const { return root_ / "slurm"; }
  std::filesystem::path logsDir() const { return root_ / "logs"; }
  std::filesystem::path figuresDir() const { return root_ / "figures"; }

  /// Whether case i has a whole, unedited record; one that is not is set aside (above).
  bool finished(long i) const;
  /// Whether case i's record file exists (a stat, no check: progress while a sweep runs).
  bool hasRecord(long i) const;
  /// The cases of 0..n-1 without a finished record, in order (bad records set aside).
  std::vector<long> pending(long n) const;
  /// Number of record files among `cases` (hasRecord).
  long countFinished(const std::vector<long>& cases) const;
  std::filesystem::path setAsideLog() const { return logsDir() / "set-aside.log"; }

  /// Writes sweep.json for `spec`, or checks that the one there is for the same sweep and
  /// inputs (InputError naming the folder otherwise).
  void claim(const SweepSpec& spec, const CaseBuilder& b) const;
  /// Reads sweep.json; InputError when the folder holds no sweep.
  Manifest manifest() const;
  /// Throws InputError when `spec` and its inputs are not the ones of the manifest.
  void checkInputs(const SweepSpec& spec, const CaseBuilder& b) const;

 private:
  void setAside(long i, const std::string& why) const;

  std::filesystem::path root_;
};

/// FNV-1a 64, as 16 hex digits, over what shapes the case records: the sweep's seeds,
/// parameters (paths and values), combination and metrics, and the contents of the base
/// scenario and testbed files. Figures, thresholds, Slurm options and comments may change.
std::string fingerprint(const SweepSpec& spec, const CaseBuilder& b);

/// An exclusive lock on DIR/.lock for one driver at a time (flock; released by the destructor,
/// or by the kernel when the process dies). Throws InputError when another process holds it.
class DirLock {
 public:
  explicit DirLock(const std::filesystem::path& dir);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace fssim::sweep
