#pragma once
// Shared by the twin's tests: loopback addresses of their own (a random 127.X.Y.0/24 block per
// test, so that parallel tests and other developers' runs on the machine do not collide), and a
// twin run in a thread that is always stopped and joined.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <thread>

#include "fssim/devices/telemetry.hpp"
#include "fssim/twin/ground_client.hpp"
#include "fssim/twin/twin.hpp"
#include "fssim/twin/twin_config.hpp"

namespace fssim::test {

/// A loopback block 127.X.Y.0/24: links from .1, the ground station at .200.
struct LoopbackBlock {
  twin::Ipv4 links_base, ground;

  static LoopbackBlock random() {
    std::random_device rd;
    const auto x = static_cast<uint8_t>(20 + rd() % 220), y = static_cast<uint8_t>(rd() % 256);
    return {twin::Ipv4::of(127, x, y, 1), twin::Ipv4::of(127, x, y, 200)};
  }
  /// The twin's settings on this block (lockstep unless told otherwise).
  twin::TwinConfig twinConfig(bool lockstep = true) const {
    twin::TwinConfig c;
    c.links_base = links_base;
    c.ground = ground;
    c.lockstep = lockstep;
    return c;
  }
  twin::GroundClientOptions groundOptions(bool lockstep = true) const {
    twin::GroundClientOptions o;
    o.twin = links_base;
    o.listen = ground;
    o.lockstep = lockstep;
    o.reply_timeout = 10.0;
    return o;
  }
};

/// Runs twin.run() in a thread; the destructor stops and joins it.
class TwinThread {
 public:
  explicit TwinThread(twin::Twin& t) : t_(t), th_([this] { t_.run(); }) {}
  ~TwinThread() { join(); }
  void join() {
    if (!th_.joinable()) return;
    t_.requestStop();
    th_.join();
  }

 private:
  twin::Twin& t_;
  std::thread th_;
};

/// Makes a twin on a fresh loopback block, retrying a few blocks if one is taken.
inline std::unique_ptr<twin::Twin> makeTwin(Simulation& sim, twin::TwinOptions opt,
                                            LoopbackBlock& block) {
  for (int attempt = 0;; ++attempt) {
    block = LoopbackBlock::random();
    opt.config.links_base = block.links_base;
    opt.config.ground = block.ground;
    try {
      return std::make_unique<twin::Twin>(sim, opt);
    } catch (const twin::SocketError&) {
      if (attempt == 5) throw;
    }
  }
}

/// Sends `msg` from `s` to `to` and returns the reply ("" after `timeout_s`).
inline std::string request(const twin::UdpSocket& s, const twin::Endpoint& to,
                           const std::string& msg, double timeout_s = 10.0) {
  s.sendTo(to, {reinterpret_cast<const uint8_t*>(msg.data()), msg.size()});
  const auto until = twin::Clock::now() + std::chrono::duration_cast<twin::Clock::duration>(
                                              std::chrono::duration<double>(timeout_s));
  std::array<uint8_t, 512> buf{};
  std::array<bool, 1> readable{};
  const std::array<int, 1> fds{s.fd()};
  while (twin::Clock::now() < until) {
    if (const auto r = s.receive(buf))
      return {reinterpret_cast<const char*>(buf.data()), static_cast<std::size_t>(r->size)};
    twin::waitReadable(fds, until, readable);
  }
  return "";
}

/// Sends a 4-byte float32 command to `to`.
inline void sendCommand(const twin::UdpSocket& s, const twin::Endpoint& to, float v) {
  s.sendTo(to, devices::encodeCommand(v));
}

}  // namespace fssim::test
