// One physics step of the live twin with its network (twin.hpp, "One physics step").
#include <climits>
#include <cmath>
#include <limits>

#include "fssim/devices/telemetry.hpp"
#include "fssim/twin/twin.hpp"
#include "twin/twin_sockets.hpp"

namespace fssim::twin {

namespace {
constexpr double kTimeEps = 1e-9;  // [s]

CommandStatus statusOf(Fate f) {
  switch (f) {
    case Fate::Lost:
      return CommandStatus::Lost;
    case Fate::Silenced:
      return CommandStatus::Silenced;
    case Fate::Overflow:
      return CommandStatus::Overflow;
    case Fate::Passed:
      break;
  }
  return CommandStatus::InTransit;
}

float commandValue(std::span<const uint8_t> b) {
  return devices::decodeCommand({b[0], b[1], b[2], b[3]});
}
}  // namespace

double Twin::wallNow() const { return pacer_.wallSince(Clock::now()); }

void Twin::serviceNetwork() {
  for (int k = 0; k < sim_.numLinks(); ++k) drainCommands(k);
}

// Every datagram waiting on link k's command port enters the emulated network now.
void Twin::drainCommands(int k) {
  const UdpSocket& s = net_->link(k);
  while (const auto r = s.receive(buf_)) {
    ++counters_.commands_in;
    CommandRecord c;
    c.link = k;
    c.size = r->size;
    c.value = r->size == 4 ? commandValue(buf_) : std::numeric_limits<float>::quiet_NaN();
    c.t_arrival = realtime_ ? pacer_.simTimeAt(r->at) : sim_.time();
    c.wall_arrival = pacer_.wallSince(r->at);
    const int64_t idx = rec_.addCommand(c);
    const std::size_t kept = std::min<std::size_t>(static_cast<std::size_t>(r->size), buf_.size());
    const Fate f = cmd_faults_[static_cast<std::size_t>(k)].enter({buf_.data(), kept}, r->size,
                                                                  sim_.time(), idx);
    if (f != Fate::Passed) {
      rec_.command(idx).status = statusOf(f);
      ++counters_.commands_dropped;
    }
  }
}

// Commands leaving the emulated network by t reach the firmwares' buffers, if well formed.
void Twin::deliverCommands(double t) {
  Delivery d;
  for (int k = 0; k < sim_.numLinks(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    while (cmd_faults_[ku].deliver(t, d)) {
      int64_t idx = d.tag;
      if (d.duplicate) {  // the network's copy: a record of its own
        CommandRecord copy = rec_.command(idx);
        copy.duplicate = true;
        idx = rec_.addCommand(copy);
      }
      CommandRecord& c = rec_.command(idx);
      c.t_applied = t;
      const float v = d.size == 4 ? commandValue(d.view()) : c.value;
      if (d.size != 4)
        c.status = CommandStatus::BadLength;
      else if (!std::isfinite(v))
        c.status = CommandStatus::NotFinite;
      else if (std::fabs(static_cast<double>(v)) > max_command_[ku])
        c.status = CommandStatus::OutOfRange;
      if (isBad(c.status)) {
        ++counters_.commands_bad;
        continue;
      }
      c.status = CommandStatus::Queued;
      // A full buffer keeps the newcomer in place of its newest datagram (firmware.hpp).
      const devices::Arrival a = sim_.sendVelocityCommand(k, static_cast<double>(v), idx);
      if (a.displaced) notePortFull(a.displaced_tag);
    }
  }
}

// A datagram a full firmware buffer lost to a newer one (tag -1: the plan's or a loop's).
void Twin::notePortFull(int64_t tag) {
  ++counters_.commands_dropped;
  if (tag >= 0) rec_.command(tag).status = CommandStatus::PortFull;
}

// After the devices' update: the ticks that took (or refused) the twin's commands.
void Twin::noteTaken() {
  using Kind = devices::CommandEvent::Kind;
  for (const devices::CommandEvent& e : sim_.commandEvents()) {
    if (e.kind == Kind::Dropped) notePortFull(e.tag);  // lost to a plan's or a loop's command
    if (e.tag < 0 || (e.kind != Kind::Taken && e.kind != Kind::Refused)) continue;
    if (!rec_.holds(e.tag)) continue;  // already written out as it stood (a full window)
    CommandRecord& c = rec_.command(e.tag);
    c.t_taken = e.t;
    c.wall_taken = wallNow();
    c.status = e.kind == Kind::Refused ? CommandStatus::Refused : CommandStatus::Taken;
    if (!c.duplicate && latency_.size() < latency_.capacity())
      latency_.push_back(c.wall_taken - c.wall_arrival);
  }
}

// Telemetry that passed the scenario's emulated UDP path enters the twin's network; what leaves
// it now goes to the ground station from the link's socket.
void Twin::sendTelemetry(double t) {
  for (const ReceivedTelemetry& rx : sim_.receivedTelemetry()) {
    const devices::Datagram bytes =
        devices::encodeTelemetry(rx.value.position, rx.value.velocity, rx.value.torque);
    const int64_t idx = rec_.telemetryRecord(rx.link, rx.t_sent);
    if (tlm_faults_[static_cast<std::size_t>(rx.link)].enter(bytes, 16, t, idx) != Fate::Passed)
      ++counters_.telemetry_dropped;
  }
  Delivery d;
  for (int k = 0; k < sim_.numLinks(); ++k) {
    while (tlm_faults_[static_cast<std::size_t>(k)].deliver(t, d)) {
      if (!net_->link(k).sendTo(net_->ground(k), d.view())) {
        ++counters_.telemetry_dropped;
        continue;
      }
      ++counters_.telemetry_out;
      if (d.tag >= 0) rec_.markSent(d.tag, t);
      if (realtime_ && !d.duplicate) recordSendTiming(k, t);
    }
  }
}

// Real time: how late link k's telemetry left, and its interval since the link's previous one.
void Twin::recordSendTiming(int k, double t) {
  const auto ku = static_cast<std::size_t>(k);
  const Clock::time_point now = Clock::now();
  if (lateness_.size() < lateness_.capacity())
    lateness_.push_back(std::chrono::duration<double>(now - pacer_.due(t)).count());
  const double dt = std::chrono::duration<double>(now - last_send_[ku]).count();
  if (last_send_[ku] != Clock::time_point{} && dt < 1.5 * send_period_[ku] &&
      send_jitter_.size() < send_jitter_.capacity())
    send_jitter_.push_back(std::abs(dt - send_period_[ku]));
  last_send_[ku] = now;
}

// A motion-capture frame when one is due (frame f at t = f / rate).
void Twin::sendVicon(double t) {
  const ViconSettings& v = opt_.config.vicon;
  if (!v.enabled || t + kTimeEps < static_cast<double>(vicon_frame_) / v.rate_hz) return;
  const double f = std::floor(t * v.rate_hz + kTimeEps);
  vicon_.capture(sim_);
  const std::span<const ViconObject> objs = vicon_.objects();
  for (std::size_t i = 0; i < objs.size(); i += kViconMaxItems) {
    const auto part = objs.subspan(i, std::min<std::size_t>(kViconMaxItems, objs.size() - i));
    const int len = encodeViconDatagram(static_cast<uint32_t>(f), part, buf_);
    if (net_->vicon().sendTo(net_->viconDestination(),
                             {buf_.data(), static_cast<std::size_t>(len)}))
      ++counters_.vicon_out;
  }
  vicon_frame_ = static_cast<uint64_t>(f) + 1;
}

void Twin::step() {
  if (ended_) return;
  rec_.open();  // streaming: the files exist before the first row (a no-op once open)
  const double t = sim_.time();
  const bool final = stopping_ || sim_.finished();
  deliverCommands(t);  // the plan's commands (inside updateDevices) queue behind them
  sim_.updateDevices();
  noteTaken();
  rec_.afterUpdate(sim_, final);
  sendTelemetry(t);
  sendVicon(t);
  if (final) {
    ended_ = true;
  } else {
    sim_.integrate();
    if (sim_.diverged()) {
      error_ = sim_.error();
      ended_ = true;
    }
  }
  if (observer_) observer_(sim_);
  afterStep();
}

// Streaming: final commands written, buffers flushed when due; a write error ends the run.
void Twin::afterStep() {
  if (!rec_.streaming()) return;
  rec_.afterStep(Clock::now());
  if (rec_.streamError().empty() || !error_.empty()) return;
  error_ = rec_.streamError();
  ended_ = true;
}

}  // namespace fssim::twin
