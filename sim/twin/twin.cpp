// The live twin: construction, the real-time and lockstep loops, the control port (twin.hpp).
#include "fssim/twin/twin.hpp"

#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fssim/twin/control_protocol.hpp"
#include "twin/twin_sockets.hpp"

namespace fssim::twin {

namespace {

constexpr auto kStatusPeriod = std::chrono::milliseconds(250);
constexpr auto kLockstepIdle = std::chrono::milliseconds(250);
// A step due sooner than this starts at once instead of after a sleep that short: at high
// speeds the twin then wakes once per few steps (a wake-up costs tens of microseconds here).
constexpr auto kMinSleep = std::chrono::microseconds(200);
// Before a firmware tick the twin wakes this much early and polls until the tick is due.
constexpr auto kTickMargin = std::chrono::microseconds(1000);
constexpr auto kCommandWait = std::chrono::seconds(1);  // a tick waits this long for commands
constexpr long kTenMinutes = 600;                       // [s] default reserve without an end

// CPU time of the calling thread [s].
double threadCpu() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// Applies the configured duration to `sim` and returns the steps to reserve storage for.
long prepareRun(Simulation& sim, const TwinOptions& opt) {
  const double dt = sim.timestep();
  if (opt.config.duration > 0) sim.endAfter(std::max(1L, std::lround(opt.config.duration / dt)));
  if (sim.totalSteps() >= 0) return sim.totalSteps() - sim.stepIndex() + 1;
  if (opt.reserve_steps > 0) return opt.reserve_steps;
  return std::lround(static_cast<double>(kTenMinutes) / dt);
}

}  // namespace

Twin::Twin(Simulation& sim, const TwinOptions& opt)
    : sim_(sim),
      opt_(opt),
      net_(std::make_unique<TwinSockets>(opt.config, sim.model().testbed())),
      rec_(sim, opt.state_every > 0 ? opt.state_every : sim.scenario().outputs.state_every,
           prepareRun(sim, opt), opt.record_dir,
           // A telemetry record is final this long after it was sent (run_recorder.hpp).
           1.0 + opt.config.faults.telemetry.delay + opt.config.faults.telemetry.jitter),
      vicon_(sim),
      pacer_(opt.config.speed),
      lag_(10.0, 256) {
  const Testbed& tb = sim.model().testbed();
  const auto n = static_cast<std::size_t>(sim.numLinks());
  const TwinFaults& f = opt.config.faults;
  const uint64_t seed = f.seed.value_or(sim.scenario().seed);
  for (std::size_t k = 0; k < n; ++k) {
    std::vector<std::pair<double, double>> silent;
    for (const SilentWindow& w : f.silent)
      if (w.link == static_cast<int>(k)) silent.emplace_back(w.from, w.to);
    // Streams apart from the devices' (0x100 + i, 0x200 + i and the named ones).
    cmd_faults_.emplace_back(f.commands, silent, seed, 0x7477696e0000ull + 2 * k);
    tlm_faults_.emplace_back(f.telemetry, silent, seed, 0x7477696e0000ull + 2 * k + 1);
    max_command_.push_back(maxVelocityCommand(tb.links[k].servo));
  }
  const long ticks = prepareRun(sim, opt) / std::max(1L, sim.scenario().steps_per_tick) + 2;
  lateness_.reserve(static_cast<std::size_t>(ticks) * n * 2);
  send_jitter_.reserve(lateness_.capacity());
  latency_.reserve(lateness_.capacity());
  last_send_.assign(n, Clock::time_point{});
  for (const Link& L : tb.links) {
    fw_period_.push_back(1.0 / L.servo.firmware_rate_hz);
    send_period_.push_back(fw_period_.back() / opt.config.speed);
  }
  tick_margin_ = kTickMargin;
}

Twin::~Twin() = default;

const WakeEvent& Twin::stopEvent() const { return net_->stop(); }
void Twin::requestStop() const { net_->stop().notify(); }
Endpoint Twin::linkEndpoint(int k) const { return net_->link(k).local(); }
Endpoint Twin::controlEndpoint() const { return net_->control().local(); }

double Twin::nextFirmwareTick() const {
  double t = std::numeric_limits<double>::infinity();
  for (int k = 0; k < sim_.numLinks(); ++k) {
    const devices::FirmwareState& fw = sim_.devices().firmwareState(k);
    // Before a link's first tick its phase is unknown (0 unless random): every step may be one.
    t = std::min(t, fw.ticks > 0 ? fw.t_tick + fw_period_[static_cast<std::size_t>(k)] : 0.0);
  }
  return t;
}

long Twin::remaining() const {
  return sim_.totalSteps() < 0 ? -1 : sim_.totalSteps() - sim_.stepIndex();
}

void Twin::run() {
  realtime_ = !opt_.config.lockstep;
  if (opt_.rt_priority > 0) {
    const std::string why = realtimeScheduling(opt_.rt_priority);
    scheduling_ = why.empty() ? fmt::format("SCHED_FIFO {}", opt_.rt_priority) : why;
  }
  rec_.open();                        // streaming: the folder ready before the first tick
  const MujocoWarningScope warnings;  // what this thread's stepping raises
  const double cpu0 = threadCpu();
  wall0_ = Clock::now();
  pacer_.start(sim_.time(), wall0_);
  next_status_ = wall0_;
  if (realtime_)
    runRealtime();
  else
    runLockstep();
  lag_.finish();
  wall_seconds_ = pacer_.wallSince(Clock::now());
  cpu_seconds_ = threadCpu() - cpu0;
  if (opt_.status_line) {
    drawStatus(Clock::now());
    std::fputc('\n', stderr);
  }
  rec_.finish(sim_, error_, warnings);
}

// Each step at its wall time; datagrams are read while waiting.
void Twin::runRealtime() {
  preciseTimers();
  while (!ended_) {
    const Clock::time_point due = pacer_.due(sim_.time());
    const Clock::time_point now0 = Clock::now();
    if (sim_.time() + 1e-9 >= nextFirmwareTick()) {
      // A firmware tick: wake early and look until it is due, so that the wake-up's own delay
      // does not make the telemetry late.
      waitAndService(due - tick_margin_, false);
      while (Clock::now() < due && !stopping_) waitAndService(Clock::now(), false);
    } else {
      waitAndService(due - now0 > kMinSleep ? due : now0, false);  // (now0: one look, no sleep)
    }
    const Clock::time_point now = Clock::now();
    if (!stopping_)
      lag_.record(pacer_.wallSince(now),
                  std::max(0.0, std::chrono::duration<double>(now - due).count()));
    step();
  }
}

// Ticks come from the control port; a stop request ends with a final sample.
void Twin::runLockstep() {
  while (!ended_) {
    waitAndService(Clock::now() + kLockstepIdle, true);
    if (stopping_ && !ended_) step();
    afterStep();  // idle: the streamed rows still reach the disk
  }
}

// Waits until `deadline` (at least one poll), serving the control port and reading commands;
// returns early on a stop request or the end.
bool Twin::waitAndService(Clock::time_point deadline, bool lockstep) {
  PollSet& ps = net_->poll();  // one slot per socket, however many links
  do {
    const Clock::time_point until = opt_.status_line ? std::min(deadline, next_status_) : deadline;
    ps.wait(until);
    if (ps.readable(TwinSockets::kStopSlot)) {
      net_->stop().consume();
      stopping_ = true;
      return true;
    }
    for (int k = 0; k < sim_.numLinks(); ++k)
      if (ps.readable(static_cast<std::size_t>(TwinSockets::kFirstLinkSlot + k))) drainCommands(k);
    if (ps.readable(TwinSockets::kControlSlot)) handleControl(lockstep);
    const Clock::time_point now = Clock::now();
    if (opt_.status_line && now >= next_status_) drawStatus(now);
  } while (Clock::now() < deadline && !stopping_ && !ended_);
  return stopping_;
}

void Twin::handleControl(bool lockstep) {
  while (!ended_) {
    const auto r = net_->control().receive(buf_);
    if (!r) return;
    ++counters_.control_in;
    const std::size_t len = std::min<std::size_t>(static_cast<std::size_t>(r->size), buf_.size());
    // Only the ground station (its address, its token if set) is heard, and nobody else is
    // answered: no reply can be aimed at a spoofed source (docs/TWIN.md, "Threat model").
    const ControlRequest q =
        r->from.addr == opt_.config.ground
            ? parseControlRequest({reinterpret_cast<const char*>(buf_.data()), len},
                                  opt_.config.control_token)
            : ControlRequest{ControlKind::Refused, 0, 0};
    int n = 0;
    switch (q.kind) {
      case ControlKind::Refused:
        ++counters_.control_refused;
        continue;
      case ControlKind::Hello: {
        HelloReply h;
        h.links = sim_.numLinks();
        h.dt = sim_.timestep();
        h.steps_per_tick = sim_.scenario().steps_per_tick;
        h.step = sim_.stepIndex();
        h.remaining = remaining();
        h.lockstep = lockstep;
        n = formatHello(h, text_);
        break;
      }
      case ControlKind::Stop:
        stopping_ = true;
        step();  // the final sample
        n = formatStopped(sim_.stepIndex(), sim_.time(), text_);
        break;
      case ControlKind::Tick:
        if (lockstep) {
          replyTick(q.seq, q.commands, r->from);
          continue;
        }
        ++counters_.control_bad;
        n = formatError("not in lockstep mode", text_);
        break;
      case ControlKind::Bad:
        ++counters_.control_bad;
        n = formatError("unknown request (hello, tick SEQ COMMANDS, stop)", text_);
        break;
    }
    net_->control().sendTo(
        r->from, {reinterpret_cast<const uint8_t*>(text_.data()), static_cast<std::size_t>(n)});
  }
}

// One ground-station tick: the client's commands first (all of them: it says how many it sent),
// then up to steps_per_tick steps, then the reply.
void Twin::replyTick(uint64_t seq, uint64_t commands, const Endpoint& to) {
  const auto send = [&] {
    net_->control().sendTo(to, {reinterpret_cast<const uint8_t*>(last_reply_.data()),
                                static_cast<std::size_t>(last_reply_len_)});
  };
  if (have_last_tick_ && seq == last_tick_seq_) {
    send();  // a retransmission: answered again, not advanced
    return;
  }
  const Clock::time_point until = Clock::now() + kCommandWait;
  serviceNetwork();
  while (counters_.commands_in < static_cast<int64_t>(commands) && Clock::now() < until) {
    net_->poll().wait(until);
    serviceNetwork();
  }
  for (long j = 0; j < sim_.scenario().steps_per_tick && !ended_; ++j) step();
  TickReply rep;
  rep.end = ended_;
  rep.seq = seq;
  rep.step = sim_.stepIndex();
  rep.t = sim_.time();
  rep.telemetry = static_cast<uint64_t>(counters_.telemetry_out);
  rep.vicon = static_cast<uint64_t>(counters_.vicon_out);
  rep.remaining = remaining();
  last_reply_len_ = formatTickReply(rep, last_reply_);
  last_tick_seq_ = seq;
  have_last_tick_ = true;
  send();
}

void Twin::drawStatus(Clock::time_point now) {
  const TwinCounters& c = counters_;
  std::fprintf(stderr,
               "\r\x1b[Kfssim twin  t %.2f s  lag %.2f ms (max %.2f)  in %lld  out %lld  "
               "dropped %lld  bad %lld",
               sim_.time(), 1e3 * lag_.last(), 1e3 * lag_.max(), static_cast<long long>(c.in()),
               static_cast<long long>(c.out()), static_cast<long long>(c.dropped()),
               static_cast<long long>(c.bad()));
  std::fflush(stderr);
  next_status_ = now + kStatusPeriod;
}

}  // namespace fssim::twin
