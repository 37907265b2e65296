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

std::string commandsCsv(const Testbed& tb, const std::vector<CommandRecord>& c) {
  std::string out =
      "link,size,value,status,duplicate,t_arrival,t_applied,t_taken,wall_arrival,wall_taken\n";
  for (const CommandRecord& r : c) {
    fmt::format_to(std::back_inserter(out), "{},{},",
                   tb.links[static_cast<std::size_t>(r.link)].name, r.size);
    if (r.size == 4) fmt::format_to(std::back_inserter(out), "{}", r.value);
    fmt::format_to(std::back_inserter(out), ",{},{}", toString(r.status), r.duplicate ? 1 : 0);
    putTime(out, r.t_arrival);
    putTime(out, r.t_applied);
    putTime(out, r.t_taken);
    putTime(out, r.wall_arrival);
    putTime(out, r.wall_taken);
    out += '\n';
  }
  return out;
}

namespace {
RecorderOptions twinRecording(int state_every, long expected_steps) {
  RecorderOptions o;
  o.state_every = state_every;
  o.expected_steps = expected_steps;
  o.accept_on_arrival = false;  // accepted when it leaves the twin (markSent)
  return o;
}
}  // namespace

TwinRecorder::TwinRecorder(const Simulation& sim, int state_every, long expected_steps)
    : run_(sim, twinRecording(state_every, expected_steps)) {
  // A few commands per link and ground-station tick.
  const auto steps = static_cast<std::size_t>(std::max(expected_steps, 1L));
  const std::size_t ticks =
      steps / static_cast<std::size_t>(std::max(1L, sim.scenario().steps_per_tick)) + 2;
  commands_.reserve(ticks * static_cast<std::size_t>(sim.numLinks()) * 2);
}

int64_t TwinRecorder::addCommand(const CommandRecord& c) {
  commands_.push_back(c);
  return static_cast<int64_t>(commands_.size()) - 1;
}

std::vector<std::filesystem::path> TwinRecorder::write(const Scenario& s,
                                                       const std::filesystem::path& dir) const {
  std::vector<std::filesystem::path> files = writeRunOutputs(s, run_.result(), dir);
  const std::filesystem::path p = dir / "commands.csv";
  writeFileAtomic(p, commandsCsv(s.testbed, commands_));
  files.push_back(p);
  return files;
}

}  // namespace fssim::twin
