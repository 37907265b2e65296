// The reference ground station: its sockets, the lockstep and real-time loops (ground_client.hpp).
#include "fssim/twin/ground_client.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "fssim/control/control_spec.hpp"

namespace fssim::twin {

namespace {

constexpr auto kCollectWait = std::chrono::seconds(1);  // for the datagrams a reply counts
constexpr auto kHelloRetry = std::chrono::milliseconds(100);
constexpr auto kTail = std::chrono::milliseconds(300);  // real time: the last datagrams

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

}  // namespace

GroundClientOptions GroundClientOptions::from(const TwinConfig& c) {
  GroundClientOptions o;
  o.twin = c.hostAddress();
  o.same_host = c.bind.has_value();
  o.listen = c.ground;
  o.command_port = c.command_port;
  o.telemetry_port = c.telemetry_port;
  o.control_port = c.control_port;
  o.vicon = c.vicon.enabled;
  o.vicon_port = c.vicon.port;
  o.lockstep = c.lockstep;
  o.speed = c.speed;
  o.control_token = c.control_token;
  return o;
}

namespace {
// Links the scenario's closed loops command (the twin runs the loops): the plan skips them.
std::vector<char> loopLinksOf(const Scenario& s) {
  const control::ControlSpec* c = control::controlOf(s);
  return c ? control::loopLinks(*c, s.testbed.numJoints()) : std::vector<char>{};
}
}  // namespace

GroundClient::GroundClient(const Scenario& s, const GroundClientOptions& o)
    : s_(s), o_(o), gs_(&s.plan, s.q_initial, s.steps_per_tick, s.timestep, loopLinksOf(s)) {
  const int n = s.testbed.numJoints();
  std::vector<int> fds = {stop_.fd()};
  for (int k = 0; k < n; ++k) {
    tlm_.push_back(
        UdpSocket::bound({o.listen, o.telemetry_port + TwinConfig::kTelemetryPortStep * k},
                         fmt::format("ground station, link {} telemetry",
                                     s.testbed.links[static_cast<std::size_t>(k)].name)));
    tlm_.back().enableArrivalTimestamps();
    fds.push_back(tlm_.back().fd());
  }
  if (o.vicon) {
    vicon_sock_ = UdpSocket::bound({o.listen, o.vicon_port}, "ground station, motion capture");
    vicon_sock_.enableArrivalTimestamps();
    fds.push_back(vicon_sock_.fd());
  }
  control_ = UdpSocket::bound({o.listen, 0}, "ground station, commands and control");
  fds.push_back(control_.fd());
  poll_ = std::make_unique<PollSet>(std::move(fds));
  if (!s.testbed.links.empty()) period_ = 1.0 / s.testbed.links.front().servo.firmware_rate_hz;
  const double ticks = (o.duration > 0 ? o.duration : s.duration) * s.ground_rate_hz + 2;
  rx_.reserve(static_cast<std::size_t>(ticks) * static_cast<std::size_t>(n));
  rx_at_.reserve(rx_.capacity());
  sent_.reserve(rx_.capacity());
}

GroundClient::~GroundClient() = default;

Endpoint GroundClient::linkEndpoint(int k) const {
  return o_.same_host ? Endpoint{o_.twin, o_.command_port + k}
                      : Endpoint{o_.twin.plus(static_cast<uint32_t>(k)), o_.command_port};
}

bool GroundClient::poll(Clock::time_point deadline) {
  const bool any = poll_->wait(deadline);
  if (poll_->readable(0)) {
    stop_.consume();
    stopped_ = true;
  }
  return any;
}

// Every waiting telemetry and motion-capture datagram; `t_row` < 0: rows carry arrival times.
void GroundClient::drain(double t_row) {
  for (std::size_t k = 0; k < tlm_.size(); ++k) {
    while (const auto r = tlm_[k].receive(buf_)) {
      ++tlm_total_;
      TelemetryRow row;
      row.t = t_row >= 0 ? t_row : std::chrono::duration<double>(r->at - wall0_).count();
      row.link = static_cast<int>(k);
      row.size = r->size;
      if (r->size == 16) {
        devices::Datagram d;
        std::memcpy(d.data(), buf_.data(), d.size());
        for (int i = 0; i < 4; ++i) {
          const float f =
              devices::decodeCommand({d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]});
          (i == 0   ? row.fields.position
           : i == 1 ? row.fields.velocity
           : i == 2 ? row.fields.torque
                    : row.fields.checksum) = f;
        }
        if (const auto tm = devices::parseTelemetry(d)) {
          row.ok = true;
          gs_.receive(static_cast<int>(k), tm->position);  // the last arrival is what it heard
        }
      }
      rx_.push_back(row);
      rx_at_.push_back(r->at);
    }
  }
  if (!vicon_sock_.open()) return;
  while (const auto r = vicon_sock_.receive(buf_)) {
    ++vicon_total_;
    const std::size_t len = std::min<std::size_t>(static_cast<std::size_t>(r->size), buf_.size());
    auto d = static_cast<std::size_t>(r->size) <= buf_.size()
                 ? decodeViconDatagram({buf_.data(), len})
                 : std::nullopt;
    if (!d) {
      ++vicon_bad_;
      continue;
    }
    vicon_rx_.push_back(std::move(*d));
    vicon_at_.push_back(r->at);
    vicon_t_.push_back(t_row >= 0 ? t_row : std::chrono::duration<double>(r->at - wall0_).count());
  }
}

// Sends `text` to the twin's control port and returns its reply ("" on timeout).
std::string GroundClient::request(const char* text, std::size_t len, double timeout_s,
                                  double t_row) {
  const Endpoint to{o_.twin, o_.control_port};
  const std::string msg = withControlToken(o_.control_token, {text, len});
  control_.sendTo(to, {reinterpret_cast<const uint8_t*>(msg.data()), msg.size()});
  const Clock::time_point until = Clock::now() + seconds(timeout_s);
  while (Clock::now() < until && !stopped_) {
    if (const auto r = control_.receive(buf_))
      return {reinterpret_cast<const char*>(buf_.data()),
              std::min<std::size_t>(static_cast<std::size_t>(r->size), buf_.size())};
    poll(until);
    drain(t_row);
  }
  return "";
}

HelloReply GroundClient::hello(double wait_s) {
  const Clock::time_point until = Clock::now() + seconds(wait_s);
  const Endpoint to{o_.twin, o_.control_port};
  while (Clock::now() < until && !stopped_) {
    const std::string reply =
        request("hello", 5, std::chrono::duration<double>(kHelloRetry).count(), -1.0);
    if (reply.empty()) continue;
    const auto h = parseHello(reply);
    if (!h)
      throw std::runtime_error(
          fmt::format("the twin at {} answered '{}' to hello", to.str(), reply));
    if (h->links != s_.testbed.numJoints())
      throw std::runtime_error(fmt::format("the twin at {} has {} links, the scenario {}", to.str(),
                                           h->links, s_.testbed.numJoints()));
    if (h->lockstep != o_.lockstep)
      throw std::runtime_error(fmt::format("the twin at {} runs {}, the ground station {}",
                                           to.str(), h->lockstep ? "in lockstep" : "in real time",
                                           o_.lockstep ? "in lockstep" : "in real time"));
    return *h;
  }
  throw std::runtime_error(fmt::format(
      "no twin answers at {} (is `fssim twin` running there, with --ground {} and the same "
      "control token?)",
      to.str(), o_.listen.str()));
}

void GroundClient::sendCommands(double t_plan, double t_row) {
  for (int k = 0; k < s_.testbed.numJoints(); ++k) {
    if (!gs_.plans(k)) continue;  // a closed loop of the twin commands it
    const float v = static_cast<float>(gs_.command(k, t_plan));
    const std::array<uint8_t, 4> b = devices::encodeCommand(v);
    control_.sendTo(linkEndpoint(k), b);
    sent_.push_back({t_row, k, v});
    ++commands_total_;
  }
}

// Waits until the datagrams a tick reply counts have all arrived (at most a second).
void GroundClient::collect(uint64_t telemetry, uint64_t vicon, double t_row) {
  const Clock::time_point until = Clock::now() + kCollectWait;
  drain(t_row);
  while ((tlm_total_ < telemetry || (o_.vicon && vicon_total_ < vicon)) && Clock::now() < until &&
         !stopped_) {
    poll(until);
    drain(t_row);
  }
}

void GroundClient::run() {
  wall0_ = Clock::now();
  const HelloReply h = hello(o_.reply_timeout);
  // The twin's step and tick (its model's): the plan's tick times are whole steps of them.
  if (h.steps_per_tick != gs_.stepsPerTick() || h.dt != s_.timestep)
    gs_ = GroundStation(&s_.plan, s_.q_initial, h.steps_per_tick, h.dt, loopLinksOf(s_));
  if (o_.lockstep)
    runLockstep(h);
  else
    runRealtime(h);
  wall_seconds_ = std::chrono::duration<double>(Clock::now() - wall0_).count();
}

void GroundClient::runLockstep(const HelloReply& h) {
  const long end_steps = o_.duration > 0 ? std::max(1L, std::lround(o_.duration / h.dt)) : s_.steps;
  long remaining = h.remaining, k = h.step;
  uint64_t seq = static_cast<uint64_t>(k / std::max(1L, h.steps_per_tick));
  std::array<char, 64> msg{};
  bool twin_ended = false;
  while (!stopped_) {
    const double t = static_cast<double>(k) * h.dt;  // as Simulation::time()
    if (remaining != 0 && k >= end_steps) break;     // our end before the twin's
    if (remaining != 0) sendCommands(t, t);          // none at the twin's final tick
    const int len = formatTick(seq, commands_total_, msg);
    const std::string reply =
        request(msg.data(), static_cast<std::size_t>(len), o_.reply_timeout, t);
    const auto rep = parseTickReply(reply);
    if (!rep || rep->seq != seq)
      throw std::runtime_error(reply.empty()
                                   ? fmt::format("the twin did not answer tick {}", seq)
                                   : fmt::format("the twin answered '{}' to tick {}", reply, seq));
    twin_tlm_ = rep->telemetry;
    collect(rep->telemetry, rep->vicon, t);
    ++ticks_;
    if (rep->end) {
      twin_ended = true;
      break;
    }
    remaining = rep->remaining;
    k = rep->step;
    ++seq;
  }
  // A twin that has not reached its end would wait for ticks: stopped (it writes its recording).
  if (!twin_ended) request("stop", 4, o_.reply_timeout, -1.0);
}

void GroundClient::runRealtime(const HelloReply& h) {
  const double tick = static_cast<double>(h.steps_per_tick) * h.dt;
  const double end = o_.duration > 0 ? o_.duration : s_.duration;
  period_ /= o_.speed;
  const Clock::time_point start = Clock::now();
  for (long n = 0; !stopped_; ++n) {
    const double t = static_cast<double>(n) * tick;
    if (t >= end - 1e-9) break;
    const Clock::time_point due = start + seconds(t / o_.speed);
    while (Clock::now() < due && !stopped_) {
      poll(due);
      drain(-1.0);
    }
    if (stopped_) break;
    drain(-1.0);
    if (Clock::now() >= start + seconds((t + tick) / o_.speed)) {
      ++ticks_skipped_;  // stale: the next tick is due already
      continue;
    }
    sendCommands(o_.repeat ? std::fmod(t, s_.duration) : t, t);
    ++ticks_;
  }
  const Clock::time_point until = Clock::now() + kTail;
  while (Clock::now() < until && !stopped_) {
    poll(until);
    drain(-1.0);
  }
  if (o_.stop_twin) request("stop", 4, o_.reply_timeout, -1.0);
}

}  // namespace fssim::twin
