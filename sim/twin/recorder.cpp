#include "fssim/twin/recorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fssim/devices/telemetry.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::twin {

namespace {

void putTime(std::string& out, double t) {
  out += ',';
  if (t >= 0) fmt::format_to(std::back_inserter(out), "{}", t);
}

}  // namespace

const char* toString(CommandStatus s) {
  switch (s) {
    case CommandStatus::InTransit:
      return "in_transit";
    case CommandStatus::Queued:
      return "queued";
    case CommandStatus::Taken:
      return "taken";
    case CommandStatus::Refused:
      return "refused";
    case CommandStatus::BadLength:
      return "bad_length";
    case CommandStatus::NotFinite:
      return "not_finite";
    case CommandStatus::OutOfRange:
      return "out_of_range";
    case CommandStatus::Lost:
      return "lost";
    case CommandStatus::Silenced:
      return "silenced";
    case CommandStatus::PortFull:
      return "port_full";
    case CommandStatus::Overflow:
      return "overflow";
  }
  return "?";
}

const char* const kCommandsHeader =
    "link,size,value,status,duplicate,t_arrival,t_applied,t_taken,wall_arrival,wall_taken\n";

void appendCommandRow(std::string& out, const Testbed& tb, const CommandRecord& r) {
  fmt::format_to(std::back_inserter(out), "{},{},", tb.links[static_cast<std::size_t>(r.link)].name,
                 r.size);
  if (r.size == 4) fmt::format_to(std::back_inserter(out), "{}", r.value);
  fmt::format_to(std::back_inserter(out), ",{},{}", toString(r.status), r.duplicate ? 1 : 0);
  putTime(out, r.t_arrival);
  putTime(out, r.t_applied);
  putTime(out, r.t_taken);
  putTime(out, r.wall_arrival);
  putTime(out, r.wall_taken);
  out += '\n';
}

std::string commandsCsv(const Testbed& tb, const std::vector<CommandRecord>& c) {
  std::string out = kCommandsHeader;
  for (const CommandRecord& r : c) appendCommandRow(out, tb, r);
  return out;
}

namespace {
RecorderOptions twinRecording(int state_every, long expected_steps, RecordSink* sink,
                              double horizon) {
  RecorderOptions o;
  o.state_every = state_every;
  o.expected_steps = expected_steps;
  o.accept_on_arrival = false;  // accepted when it leaves the twin (markSent)
  o.accept_horizon = horizon;
  o.sink = sink;
  return o;
}

// A command whose status can still change: held by the emulated network or the firmware.
bool isOpen(CommandStatus s) { return s == CommandStatus::InTransit || s == CommandStatus::Queued; }

constexpr std::size_t kCommandsFile = 0;  // the stream's own file: commands.csv
}  // namespace

TwinRecorder::TwinRecorder(const Simulation& sim, int state_every, long expected_steps,
                           const std::filesystem::path& stream_dir, double accept_horizon)
    : stream_(stream_dir.empty() ? nullptr
                                 : std::make_unique<RecordStream>(
                                       sim.scenario(), std::vector<std::string>{"twin.json"})),
      run_(sim, twinRecording(state_every, expected_steps, stream_.get(), accept_horizon)),
      tb_(sim.model().testbed()),
      stream_dir_(stream_dir) {
  if (stream_) {
    open_ = RecordWindow<CommandRecord>(kCommandWindow);
    return;
  }
  // A few commands per link and ground-station tick.
  const auto steps = static_cast<std::size_t>(std::max(expected_steps, 1L));
  const std::size_t ticks =
      steps / static_cast<std::size_t>(std::max(1L, sim.scenario().steps_per_tick)) + 2;
  commands_.reserve(ticks * static_cast<std::size_t>(sim.numLinks()) * 2);
}

void TwinRecorder::open() {
  if (!stream_ || stream_->isOpen()) return;
  stream_->open(stream_dir_, run_.columns(), {{"commands.csv", kCommandsHeader}});
}

const std::string& TwinRecorder::streamError() const {
  static const std::string none;
  return stream_ ? stream_->error() : none;
}

int64_t TwinRecorder::addCommand(const CommandRecord& c) {
  if (!stream_) {
    commands_.push_back(c);
    return static_cast<int64_t>(commands_.size()) - 1;
  }
  if (open_.full()) closeCommands(false);
  if (open_.full()) closeCommands(true);  // the oldest leaves as it stands
  return open_.push(c);
}

CommandRecord& TwinRecorder::command(int64_t i) {
  if (!stream_) return commands_[static_cast<std::size_t>(i)];
  CommandRecord* c = open_.find(i);
  return c != nullptr ? *c : scratch_;
}

bool TwinRecorder::holds(int64_t i) { return !stream_ || open_.find(i) != nullptr; }

// The oldest commands that are final go to commands.csv (oldest_only: just the oldest one,
// final or not).
void TwinRecorder::closeCommands(bool oldest_only) {
  while (!open_.empty() && (oldest_only || !isOpen(open_.front().status))) {
    if (!stream_->failed()) {  // after a write error rows are dropped (record_stream.hpp)
      appendCommandRow(stream_->ownBuffer(kCommandsFile), tb_, open_.front());
      stream_->rowDone(kCommandsFile);
    }
    open_.popFront();
    if (oldest_only) return;
  }
}

void TwinRecorder::afterStep(RecordStream::Clock::time_point now) {
  if (!stream_) return;
  closeCommands(false);
  stream_->flushIfDue(now);
}

void TwinRecorder::finish(const Simulation& sim, const std::string& error,
                          const MujocoWarningScope& warnings) {
  run_.finish(sim, error, warnings);
  if (stream_)
    while (!open_.empty()) closeCommands(true);
}

std::vector<std::filesystem::path> TwinRecorder::write(const Scenario& s,
                                                       const std::filesystem::path& dir) const {
  if (stream_) {
    std::vector<std::filesystem::path> files = stream_->finish();
    if (stream_->failed()) return files;
    const std::filesystem::path p = stream_->dir() / "summary.json";
    writeFileAtomic(p, summaryJson(s, run_.result()));
    files.push_back(p);
    return files;
  }
  std::vector<std::filesystem::path> files = writeRunOutputs(s, run_.result(), dir);
  const std::filesystem::path p = dir / "commands.csv";
  writeFileAtomic(p, commandsCsv(s.testbed, commands_));
  files.push_back(p);
  return files;
}

void TwinRecorder::complete() const {
  if (stream_ && !stream_->failed()) stream_->complete();
}

}  // namespace fssim::twin
