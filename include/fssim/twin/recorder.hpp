#pragma once
/// @file recorder.hpp
/// @brief What the live twin records, in the files of `fssim run` (outputs.hpp) plus its own:
/// - `state.csv`: StateSampler rows (state_sampler.hpp), every state_every steps and at the end,
///   taken exactly where fssim run takes them (after the devices' update of the step);
/// - `telemetry.csv`: one row per datagram a link's firmware emitted; `accepted` = the datagram
///   left the twin for the ground station: it passed the scenario's emulated UDP path and the
///   checksum, as in fssim run, and then the twin's own fault injector; `t_received` = the
///   simulated time it was sent on the wire (later than t by the injector's delay);
/// - `commands.csv`: every datagram received on a link's command port (commandsCsv below);
/// - `captures.csv` and `summary.json` as fssim run writes them.
/// In memory (storage reserved for the expected run, written by write() at the end), or
/// streamed into the recording's folder as the run goes (record_stream.hpp: a killed twin
/// leaves whole rows and the INCOMPLETE marker): then only the open ends of the logs are kept,
/// the telemetry records not yet final (RunRecorder) and the commands whose status may still
/// change (in_transit, queued) with every one received after the oldest of them, at most
/// kCommandWindow (a record still open when the window is full is written as it stands).
/// A row callback lets a live viewer publish rows.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "fssim/simulation/record_stream.hpp"
#include "fssim/simulation/run_recorder.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::twin {

/// What became of a received command datagram.
enum class CommandStatus {
  InTransit,   ///< held by the emulated network (delay, reorder)
  Queued,      ///< in the firmware's UDP buffer, not taken yet
  Taken,       ///< taken at a firmware tick and forwarded to the driver
  Refused,     ///< taken, refused by the firmware's joint-limit rule
  BadLength,   ///< not 4 bytes: dropped (bad)
  NotFinite,   ///< NaN or infinite: dropped (bad)
  OutOfRange,  ///< beyond the driver's 32-bit velocity register: dropped (bad)
  Lost,        ///< lost by the emulated network
  Silenced,    ///< the link was not answering
  PortFull,    ///< the firmware's UDP buffer was full
  Overflow,    ///< the emulated network's buffer was full
};
const char* toString(CommandStatus s);
/// True for the statuses of a malformed datagram.
inline bool isBad(CommandStatus s) {
  return s == CommandStatus::BadLength || s == CommandStatus::NotFinite ||
         s == CommandStatus::OutOfRange;
}

struct CommandRecord {
  int link = 0;
  int size = 0;        ///< datagram length [bytes]
  float value = 0.0f;  ///< the float32 it carries (size 4), else NaN
  CommandStatus status = CommandStatus::InTransit;
  bool duplicate = false;     ///< a copy made by the emulated network
  double t_arrival = 0.0;     ///< simulated time it reached the link's socket [s]
  double t_applied = -1.0;    ///< ... reached the firmware's buffer (after the emulated network)
  double t_taken = -1.0;      ///< firmware tick that took it [s]
  double wall_arrival = 0.0;  ///< [s] since the twin started (wall clock: not reproducible)
  double wall_taken = -1.0;   ///< [s] since the twin started
};

/// commands.csv: `link,size,value,status,duplicate,t_arrival,t_applied,t_taken,wall_arrival,
/// wall_taken` (times empty when they never happened).
std::string commandsCsv(const Testbed& tb, const std::vector<CommandRecord>& c);
extern const char* const kCommandsHeader;
/// One row of commands.csv (commandsCsv is these after kCommandsHeader).
void appendCommandRow(std::string& out, const Testbed& tb, const CommandRecord& r);

/// The run's recording (run_recorder.hpp: the recorder of every path) with the twin's own
/// additions: telemetry accepted when it leaves the twin (markSent), and the command log.
class TwinRecorder {
 public:
  using RowHook = RunRecorder::RowHook;
  /// Commands held at most while streaming (about 64 B each).
  static constexpr std::size_t kCommandWindow = std::size_t{1} << 16;

  /// Storage for `expected_steps` physics steps (grown beyond if the run is longer), or, with
  /// `stream_dir`, streamed there (open() before the first step). `accept_horizon` [s]:
  /// RecorderOptions::accept_horizon.
  TwinRecorder(const Simulation& sim, int state_every, long expected_steps,
               const std::filesystem::path& stream_dir = {}, double accept_horizon = 1.0);

  bool streaming() const { return stream_ != nullptr; }
  /// Streaming: prepares the folder and creates the files (record_stream.hpp); throws naming
  /// a file that cannot be written. No effect when already open or not streaming.
  void open();

  /// After Simulation::updateDevices (RunRecorder::afterUpdate).
  void afterUpdate(Simulation& sim, bool final) { run_.afterUpdate(sim, final); }
  /// At the end of each step and while idle: commands that became final are written,
  /// buffers flushed when due (record_stream.hpp).
  void afterStep(RecordStream::Clock::time_point now);
  /// Streaming: why the recording stopped being written ("": it did not).
  const std::string& streamError() const;
  /// Index of the telemetry record of `link` emitted at t_sent, not yet marked sent (-1: none).
  int64_t telemetryRecord(int link, double t_sent) const {
    return run_.telemetryRecord(link, t_sent);
  }
  /// Record i left the twin at simulated time t.
  void markSent(int64_t i, double t) { run_.markAccepted(i, t); }

  int64_t addCommand(const CommandRecord& c);
  /// Record i (while streaming, a record already written is a scratch copy: changes are lost).
  CommandRecord& command(int64_t i);
  /// Whether record i is still held (always without streaming): command(i) is the record.
  bool holds(int64_t i);
  /// Every command record in memory (streaming: empty; they are in commands.csv).
  const std::vector<CommandRecord>& commands() const { return commands_; }
  /// Command records held while streaming (the window's use).
  std::size_t openCommands() const { return open_.size(); }
  const RunRecorder& runRecorder() const { return run_; }

  /// Called with every state row as it is recorded (for a live viewer).
  void setRowHook(RowHook hook) { run_.setRowHook(std::move(hook)); }
  const std::vector<std::string>& columns() const { return run_.columns(); }
  const RunResult& result() const { return run_.result(); }

  /// The run's figures (as fssim run's), once it stopped; `error` empty when complete.
  void finish(const Simulation& sim, const std::string& error, const MujocoWarningScope& warnings);
  /// Writes state.csv, telemetry.csv, captures.csv and summary.json (fssim run's writer) and
  /// commands.csv into `dir`, each atomically; returns the paths. Streaming: the streamed
  /// files finished (fsync'ed; `dir` is the stream's) and summary.json written, unless the
  /// stream failed (then nothing more is written and the marker stays).
  std::vector<std::filesystem::path> write(const Scenario& s,
                                           const std::filesystem::path& dir) const;
  /// Streaming, after write() and the owner's last file: the INCOMPLETE marker removed.
  void complete() const;

 private:
  void closeCommands(bool oldest_only);

  std::unique_ptr<RecordStream> stream_;  ///< before run_: the recorder's sink
  RunRecorder run_;
  const Testbed& tb_;
  std::filesystem::path stream_dir_;
  std::vector<CommandRecord> commands_;
  RecordWindow<CommandRecord> open_{1};  ///< streaming: the commands not yet written
  CommandRecord scratch_;
};

}  // namespace fssim::twin
