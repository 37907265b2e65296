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

// A full firmware buffer keeps a newcomer in place of its newest datagram (firmware.hpp): the
// waiting list q[head .. head + count) does the same. Returns the entry put out (-1: none, or
// the plan's).
template <std::size_t N>
int64_t replaceNewest(std::array<int64_t, N>& q, int head, int count, int64_t idx) {
  if (count == 0) return -1;
  int64_t& last = q[static_cast<std::size_t>((head + count - 1) % static_cast<int>(N))];
  const int64_t out = last;
  last = idx;
  return out;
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
      const int64_t dropped = sim_.devices().firmwareState(k).commands_dropped;
      sim_.sendVelocityCommand(k, static_cast<double>(v));
      if (sim_.devices().firmwareState(k).commands_dropped > dropped) {
        const int64_t out = replaceNewest(pending_[ku], pending_head_[ku], pending_count_[ku], idx);
        if (out >= 0) rec_.command(out).status = CommandStatus::PortFull;
        ++counters_.commands_dropped;
        rec_.command(idx).status = CommandStatus::Queued;
        continue;
      }
      c.status = CommandStatus::Queued;
      auto& q = pending_[ku];
      if (pending_count_[ku] < kPending) {
        q[static_cast<std::size_t>((pending_head_[ku] + pending_count_[ku]) % kPending)] = idx;
        ++pending_count_[ku];
      }
    }
  }
}

// After the devices' update: which waiting commands link k's firmware took (oldest first).
void Twin::trackTaken(int k, int64_t dropped_before) {
  const auto ku = static_cast<std::size_t>(k);
  const devices::FirmwareState& fw = sim_.devices().firmwareState(k);
  // A plan command the full buffer took in place of its newest one (the entry before the plan's,
  // at the end of the list): that one is out.
  if (plan_tick_ && fw.commands_dropped > dropped_before && pending_count_[ku] > 0) {
    const int64_t out = pending_count_[ku] > 1 ? replaceNewest(pending_[ku], pending_head_[ku],
                                                               pending_count_[ku] - 1, -1)
                                               : -1;
    if (out >= 0) rec_.command(out).status = CommandStatus::PortFull;
    --pending_count_[ku];
  }
  const bool refused = fw.commands_refused > refused_seen_[ku];
  while (taken_seen_[ku] < fw.commands_taken) {
    ++taken_seen_[ku];
    if (pending_count_[ku] == 0) continue;
    const int64_t idx = pending_[ku][static_cast<std::size_t>(pending_head_[ku])];
    pending_head_[ku] = (pending_head_[ku] + 1) % kPending;
    --pending_count_[ku];
    if (idx < 0) continue;  // the plan's
    CommandRecord& c = rec_.command(idx);
    c.t_taken = fw.t_tick;
    c.wall_taken = wallNow();
    c.status = refused ? CommandStatus::Refused : CommandStatus::Taken;
  }
  refused_seen_[ku] = fw.commands_refused;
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
  const double t = sim_.time();
  const bool final = stopping_ || sim_.finished();
  deliverCommands(t);
  // The plan's commands (sent inside updateDevices, as Simulation does) queue behind them.
  plan_tick_ = sim_.runsPlan() && sim_.groundStation().tickAt(sim_.stepIndex()) && !sim_.finished();
  for (int k = 0; k < sim_.numLinks(); ++k) {
    const auto ku = static_cast<std::size_t>(k);
    dropped_before_[ku] = sim_.devices().firmwareState(k).commands_dropped;
    if (plan_tick_ && pending_count_[ku] < kPending) {
      pending_[ku][static_cast<std::size_t>((pending_head_[ku] + pending_count_[ku]) % kPending)] =
          -1;
      ++pending_count_[ku];
    }
  }
  sim_.updateDevices();
  for (int k = 0; k < sim_.numLinks(); ++k)
    trackTaken(k, dropped_before_[static_cast<std::size_t>(k)]);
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
}

}  // namespace fssim::twin
