#include "fssim/twin/recorder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fssim/devices/telemetry.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/atomic_file.hpp"
#include "simulation/run_figures.hpp"

namespace fssim::twin {

namespace {

// Field i (0..3) of a telemetry datagram: a little-endian float32, read as commands are.
float field(const devices::Datagram& d, int i) {
  return devices::decodeCommand({d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]});
}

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

TwinRecorder::TwinRecorder(const Simulation& sim, int state_every, long expected_steps)
    : sampler_(sim.model()), pads_(sim), every_(std::max(1, state_every)) {
  r_.state.columns = sampler_.columns();
  row_.assign(static_cast<std::size_t>(sampler_.cols()), 0.0);
  const auto steps = static_cast<std::size_t>(std::max(expected_steps, 1L));
  r_.state.values.reserve((steps / static_cast<std::size_t>(every_) + 2) * row_.size());
  // At most one telemetry datagram per link and ground-station tick (firmware ticks at the
  // ground station's rate or slower), and a few commands per link and tick.
  const Scenario& s = sim.scenario();
  const std::size_t ticks = steps / static_cast<std::size_t>(std::max(1L, s.steps_per_tick)) + 2;
  const auto n = static_cast<std::size_t>(sim.numLinks());
  r_.telemetry.reserve(ticks * n);
  commands_.reserve(ticks * n * 2);
}

void TwinRecorder::afterUpdate(const Simulation& sim, bool final) {
  for (const EmittedTelemetry& e : sim.emittedTelemetry()) {
    TelemetryRecord tr;
    tr.t = e.t_sent;
    tr.link = e.link;
    tr.position = field(e.bytes, 0);
    tr.velocity = field(e.bytes, 1);
    tr.torque = field(e.bytes, 2);
    tr.checksum = field(e.bytes, 3);
    r_.telemetry.push_back(tr);
  }
  if (sim.stepIndex() % every_ == 0 || final) {
    sampler_.sample(sim.mj(), sim.data(), sim.time(), sim.outputTorques().data(), row_.data());
    r_.state.values.insert(r_.state.values.end(), row_.begin(), row_.end());
    pads_.check(sim);
    if (hook_) hook_(row_);
  }
}

int64_t TwinRecorder::telemetryRecord(int link, double t_sent) const {
  // Records are in time order, and a datagram is sent at most a few ticks after it was emitted.
  for (std::size_t j = r_.telemetry.size(); j-- > 0;) {
    const TelemetryRecord& rec = r_.telemetry[j];
    if (rec.t < t_sent) break;
    if (rec.link == link && rec.t == t_sent && !rec.accepted) return static_cast<int64_t>(j);
  }
  return -1;
}

void TwinRecorder::markSent(int64_t i, double t) {
  TelemetryRecord& rec = r_.telemetry[static_cast<std::size_t>(i)];
  if (rec.accepted) return;
  rec.accepted = true;
  rec.t_received = t;
}

int64_t TwinRecorder::addCommand(const CommandRecord& c) {
  commands_.push_back(c);
  return static_cast<int64_t>(commands_.size()) - 1;
}

void TwinRecorder::finish(const Simulation& sim, const std::string& error) {
  r_.error = error;
  r_.complete = error.empty();
  r_.steps = sim.stepIndex();
  r_.t_end = static_cast<double>(r_.steps) * sim.scenario().timestep;
  fillRunFigures(sim, sampler_, pads_, r_);
}

std::vector<std::filesystem::path> TwinRecorder::write(const Scenario& s,
                                                       const std::filesystem::path& dir) const {
  Scenario without_captures = s;
  without_captures.outputs.captures = false;
  std::vector<std::filesystem::path> files = writeRunOutputs(without_captures, r_, dir);
  const std::filesystem::path p = dir / "commands.csv";
  writeFileAtomic(p, commandsCsv(s.testbed, commands_));
  files.push_back(p);
  return files;
}

}  // namespace fssim::twin
