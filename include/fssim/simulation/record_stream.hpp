#pragma once
/// @file record_stream.hpp
/// @brief A run's recording streamed into its folder as the run goes (the live twin's:
/// docs/TWIN.md, "The recording"): the RecordSink of a RunRecorder writing the rows of
/// state.csv, telemetry.csv and captures.csv (outputs.hpp: the same bytes writeRunOutputs
/// writes, those the scenario's `outputs` enable) and of the owner's own files, row by row.
///
/// The folder while the run goes and after:
/// - open(): an older recording's summary.json is removed first (a reader that finds
///   summary.json finds a whole recording), then the marker file `INCOMPLETE` is written
///   (atomically: incompleteMarker), the older recording's other files are removed, and each
///   streamed file is created with its header;
/// - while running: every file holds whole rows only (a row is appended to its file's buffer
///   whole and the buffer is written out whole), written out when a buffer holds
///   StreamFile::kFlushBytes and at least every kFlushPeriod of wall time (flushIfDue), so a
///   killed process leaves a valid prefix of each file up to its last flush, beside INCOMPLETE;
/// - finish(): the rest written, each file fsync'ed; the owner then writes summary.json (and
///   anything else) atomically and calls complete(), which removes INCOMPLETE.
/// A write error is kept (failed(), error(): "error while writing FILE: REASON"): rows after it
/// are dropped, the marker stays. Memory: one StreamFile buffer (kBufferBytes reserved) per
/// file; appending a row allocates nothing.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/simulation/run_recorder.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim {

/// The INCOMPLETE marker's text: a JSON object with summary.json's keys that do not depend on
/// the run (scenario, scenario_file, testbed, testbed_file, bearing, ... provenance),
/// "complete": false and "error" saying why, so that `fssim view` opens the folder with it in
/// place of summary.json.
std::string incompleteMarker(const Scenario& s);

class RecordStream : public RecordSink {
 public:
  static constexpr const char* kMarker = "INCOMPLETE";
  static constexpr std::chrono::milliseconds kFlushPeriod{500};
  using Clock = std::chrono::steady_clock;

  /// `stale`: names of files an older recording in the folder may hold besides the streamed
  /// ones and summary.json (removed on open).
  explicit RecordStream(const Scenario& s, std::vector<std::string> stale = {});

  /// Prepares `dir` (created) as above; `columns`: state.csv's header; `own`: the owner's
  /// streamed files, each a name and its header. Throws naming a file that cannot be written.
  void open(const std::filesystem::path& dir, const std::vector<std::string>& columns,
            const std::vector<NamedText>& own);
  bool isOpen() const { return open_; }
  const std::filesystem::path& dir() const { return dir_; }

  void stateRow(std::span<const double> row) override;
  void telemetryRow(const TelemetryRecord& r) override;
  void captureRow(const CaptureRecord& c) override;
  /// The owner's file i (open's `own`): append a whole row to buffer(), then call rowDone(i).
  std::string& ownBuffer(std::size_t i) { return own_[i].buffer(); }
  void rowDone(std::size_t i) { done(own_[i]); }

  /// Writes every buffer out when kFlushPeriod passed since the last time.
  void flushIfDue(Clock::time_point now);
  /// The rest written, every file fsync'ed and closed; returns their paths.
  std::vector<std::filesystem::path> finish();
  /// After the owner's last file: the marker removed, the folder synced.
  void complete();

  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  void done(StreamFile& f);
  template <class F>
  void guarded(F&& f);

  const Scenario& s_;
  std::vector<std::string> stale_;
  std::filesystem::path dir_;
  bool open_ = false;
  StreamFile state_, telemetry_, captures_;
  std::vector<StreamFile> own_;
  std::vector<double> scratch_;
  Clock::time_point last_flush_{};
  std::string error_;
};

}  // namespace fssim
