// Bad command datagrams are dropped and counted and move no joint; a command beyond the driver's
// limits is limited as the emulated hardware limits it; a port already in use is named.
#include <gtest/gtest.h>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>

#include "fssim/devices/firmware.hpp"
#include "fssim/devices/servo_drive.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

using twin::CommandStatus;
using twin::Endpoint;
using twin::UdpSocket;

Testbed nominal() { return loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string()); }

// Sends raw datagrams of `bytes` to link `k`.
void sendRaw(const UdpSocket& s, const Endpoint& to, const std::vector<uint8_t>& bytes) {
  s.sendTo(to, bytes);
}

std::vector<uint8_t> floatBytes(float v) {
  const auto b = devices::encodeCommand(v);
  return {b.begin(), b.end()};
}

TEST(TwinBadDatagrams, AreDroppedCountedAndMoveNoJoint) {
  test::MujocoWarningGuard guard;
  Simulation sim(nominal(), TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const UdpSocket client = UdpSocket::bound({block.ground, 0}, "test client");
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<std::vector<uint8_t>> bad = {
      {},                                // empty
      {1, 2, 3},                         // short
      {0, 0, 0x80, 0x3f, 0},             // 1.0f plus a byte
      std::vector<uint8_t>(16, 0x41),    // telemetry-sized
      std::vector<uint8_t>(1000, 0xab),  // long garbage
      floatBytes(std::numeric_limits<float>::quiet_NaN()),
      {0xff, 0xff, 0xff, 0xff},  // a NaN pattern
      floatBytes(inf),
      floatBytes(-inf),
      floatBytes(1e30f),    // huge: beyond the driver's 32-bit register
      floatBytes(-400.0f),  // 400 rad/s x 6243390 /(rad/s) > 2^31 - 1
  };
  std::size_t sent = 0;
  {
    test::TwinThread th(*tw);
    for (int k = 0; k < 4; ++k)
      for (const auto& b : bad) {
        sendRaw(client, tw->linkEndpoint(k), b);
        ++sent;
      }
    for (int n = 0; n < 5; ++n) {  // five ticks; the first waits for every datagram sent
      const std::string reply =
          test::request(client, tw->controlEndpoint(), fmt::format("tick {} {}", n, sent));
      ASSERT_EQ(reply.rfind("done " + std::to_string(n) + " ", 0), 0u) << reply;
    }
    th.join();
  }
  const twin::TwinCounters& c = tw->counters();
  EXPECT_EQ(c.commands_in, static_cast<int64_t>(sent));
  EXPECT_EQ(c.commands_bad, static_cast<int64_t>(sent));
  EXPECT_EQ(c.commands_dropped, 0);
  const auto& log = tw->recorder().commands();
  ASSERT_EQ(log.size(), sent);
  for (std::size_t i = 0; i < log.size(); ++i) {
    const std::size_t j = i % bad.size();
    const CommandStatus want = j < 5   ? CommandStatus::BadLength
                               : j < 9 ? CommandStatus::NotFinite
                                       : CommandStatus::OutOfRange;
    EXPECT_EQ(log[i].status, want) << i;
    EXPECT_EQ(log[i].size, static_cast<int>(bad[j].size()));
  }
  for (int k = 0; k < 4; ++k) EXPECT_EQ(sim.devices().firmwareState(k).commands_taken, 0);
  // No joint moved: every recorded q and qdot is exactly zero.
  const StateSamples& st = tw->recorder().result().state;
  ASSERT_GT(st.rows(), 0);
  for (const char* col : {"q_A", "q_B", "q_C", "q_D", "qdot_A", "qdot_B", "qdot_C", "qdot_D"})
    for (double v : st.series(col)) EXPECT_EQ(v, 0.0) << col;
}

// Seeded garbage of every length but 4 on the link ports, and on the control port, between
// lockstep ticks: every datagram counted bad, none crashes the twin or moves a joint, and it keeps
// answering ticks.
TEST(TwinBadDatagrams, SeededGarbageOnEveryPortIsCountedAndTheTwinKeepsAnswering) {
  test::MujocoWarningGuard guard;
  Simulation sim(nominal(), TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const UdpSocket client = UdpSocket::bound({block.ground, 0}, "test client");
  const UdpSocket noise = UdpSocket::bound({block.ground, 0}, "test noise");  // gets the errors
  std::mt19937 rng(20261215);
  const auto garbage = [&](bool command) {
    std::size_t len = 4;
    while (len == 4) len = rng() % 2 ? rng() % 65 : 65 + rng() % 1400;
    std::vector<uint8_t> b(len);
    for (auto& x : b) x = static_cast<uint8_t>(rng());
    if (!command && !b.empty()) b[0] = '#';  // never a request by chance
    return b;
  };
  constexpr int kTicks = 40, kPerTick = 8, kControlPerTick = 3;
  int64_t sent = 0, control = 0;
  {
    test::TwinThread th(*tw);
    for (int n = 0; n < kTicks; ++n) {
      for (int i = 0; i < kPerTick; ++i, ++sent)
        sendRaw(noise, tw->linkEndpoint(static_cast<int>(rng() % 4)), garbage(true));
      for (int i = 0; i < kControlPerTick; ++i, ++control)
        sendRaw(noise, tw->controlEndpoint(), garbage(false));
      const std::string reply =
          test::request(client, tw->controlEndpoint(), fmt::format("tick {} {}", n, sent));
      ASSERT_EQ(reply.rfind("done " + std::to_string(n) + " ", 0), 0u) << reply;
    }
    ASSERT_EQ(test::request(client, tw->controlEndpoint(), "hello").rfind("twin ", 0), 0u);
    th.join();
  }
  const twin::TwinCounters& c = tw->counters();
  EXPECT_EQ(c.commands_in, sent);
  EXPECT_EQ(c.commands_bad, sent);
  EXPECT_EQ(c.control_bad, control);
  EXPECT_EQ(c.control_in, control + kTicks + 1);
  for (const auto& r : tw->recorder().commands()) EXPECT_EQ(r.status, CommandStatus::BadLength);
  EXPECT_EQ(sim.stepIndex(), kTicks * sim.scenario().steps_per_tick);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(sim.q(k), 0.0) << k;
    EXPECT_EQ(sim.qdot(k), 0.0) << k;
  }
}

TEST(TwinBadDatagrams, ACommandBeyondTheDriversLimitsIsLimitedAsTheDriverLimitsIt) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  // 50 rad/s: a valid datagram, far beyond the velocity loop's limit.
  constexpr float kFast = 50.0f;
  Simulation sim(tb, TestbedOptions{}), direct(tb, TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const UdpSocket client = UdpSocket::bound({block.ground, 0}, "test client");
  constexpr int kTicks = 3;
  {
    test::TwinThread th(*tw);
    test::sendCommand(client, tw->linkEndpoint(3), kFast);
    for (int n = 0; n < kTicks; ++n)
      ASSERT_NE(test::request(client, tw->controlEndpoint(), fmt::format("tick {} 1", n)), "");
    th.join();
  }
  // The same command given to the emulation directly.
  direct.sendVelocityCommand(3, kFast);
  for (long k = 0; k < kTicks * direct.scenario().steps_per_tick; ++k) direct.step();
  direct.updateDevices();  // the twin's final sample
  EXPECT_EQ(tw->recorder().commands().front().status, CommandStatus::Taken);
  const devices::ServoSI si = devices::servoSI(tb.links[3].servo);
  double peak = 0.0;
  for (double v : tw->recorder().result().state.series("qdot_D"))
    peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.5 * si.vel_limit);   // it did move fast ...
  EXPECT_LE(peak, 1.05 * si.vel_limit);  // ... but no faster than the velocity limit
  EXPECT_EQ(sim.devices().servo(3).setpoint(), direct.devices().servo(3).setpoint());
  EXPECT_LE(std::abs(sim.devices().servo(3).setpoint()), si.vel_limit);
  for (int i = 0; i < 4; ++i) {  // bit for bit the emulation's response
    EXPECT_EQ(sim.q(i), direct.q(i)) << i;
    EXPECT_EQ(sim.qdot(i), direct.qdot(i)) << i;
  }
}

// A flood of a link's port from anyone (links answer nobody and take commands from anyone, as the
// hardware does) fills the Wi-Fi shield's 30-datagram buffer: its 29 oldest are taken one per
// firmware tick, every later one but the newest is put out (port_full), and the ground station's
// command, the newest, is taken at the 30th tick, 2.9 s after the first (docs/TWIN.md).
TEST(TwinBadDatagrams, AFloodFillsTheShieldsBufferAsOnTheHardware) {
  test::MujocoWarningGuard guard;
  Simulation sim(nominal(), TestbedOptions{});
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const UdpSocket flood = UdpSocket::bound({twin::Ipv4::of(127, 200, 0, 5), 0}, "flood");
  const UdpSocket client = UdpSocket::bound({block.ground, 0}, "test client");
  // (Within the 128 datagrams the emulated network holds between two steps: lockstep reads them
  // all at once.)
  constexpr int kFlood = 100;
  constexpr int kCapacity = devices::LinkFirmware::kPortCapacity;
  {
    test::TwinThread th(*tw);
    for (int i = 0; i < kFlood; ++i) test::sendCommand(flood, tw->linkEndpoint(0), 0.0f);
    test::sendCommand(client, tw->linkEndpoint(0), 0.3f);
    for (int n = 0; n <= kCapacity; ++n)
      ASSERT_NE(test::request(client, tw->controlEndpoint(),
                              fmt::format("tick {} {}", n, kFlood + 1)),
                "");
    th.join();
  }
  const auto& log = tw->recorder().commands();
  ASSERT_EQ(log.size(), static_cast<std::size_t>(kFlood + 1));
  for (int i = 0; i < kFlood; ++i)
    EXPECT_EQ(log[static_cast<std::size_t>(i)].status,
              i < kCapacity - 1 ? CommandStatus::Taken : CommandStatus::PortFull)
        << i;
  const twin::CommandRecord& real = log.back();
  ASSERT_EQ(real.status, CommandStatus::Taken);
  constexpr double kTimeTol = 1e-9;  // [s] whole steps
  EXPECT_NEAR(real.t_taken - log.front().t_taken, 0.1 * (kCapacity - 1), kTimeTol);
  EXPECT_EQ(tw->counters().commands_dropped, kFlood + 1 - kCapacity);
}

TEST(TwinSockets, APortAlreadyInUseIsNamed) {
  Simulation sim(nominal(), TestbedOptions{});
  const test::LoopbackBlock block = test::LoopbackBlock::random();
  // Link B's command port is taken.
  const UdpSocket squatter = UdpSocket::bound({block.links_base.plus(1), 4097}, "squatter");
  twin::TwinOptions to;
  to.config = block.twinConfig();
  try {
    twin::Twin t(sim, to);
    FAIL() << "the twin bound a port in use";
  } catch (const twin::SocketError& e) {
    EXPECT_EQ(e.code(), EADDRINUSE);
    EXPECT_EQ(std::string(e.what()),
              fmt::format("UDP port 4097 on {} (link B commands) is already in use",
                          block.links_base.plus(1).str()));
  }
}

}  // namespace
}  // namespace fssim
