// The twin's emulated network seen from outside, on the wire (lockstep, the test steps the twin
// itself; fixed seeds): every fault on in both directions gives, for one seed, the same
// datagrams at the same simulated times and the same command fates, run after run (another seed
// does not); the byte-swap fault rotates fields so that the ground station's checksum rejects
// the datagram, at a rate within binomial bounds, while exchanged fields pass it; a telemetry
// delay holds each datagram exactly that long in simulated time.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>
#include <vector>

#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

using twin::UdpSocket;

constexpr int kStepsPerTick = 10;  // 10 ms steps (ideal servos), firmware at 10 Hz
constexpr double kDt = 0.01;       // [s]

struct Heard {
  std::vector<uint8_t> bytes;
  double t = 0.0;  // simulated time of the step that sent it [s]
  bool operator==(const Heard&) const = default;
};

struct FaultRun {
  std::vector<std::vector<Heard>> telemetry;            // per link, as the ground station heard
  std::vector<std::vector<devices::Datagram>> emitted;  // per link, the firmwares' bytes
  std::vector<twin::CommandRecord> commands;
  twin::FaultCounters tlm;
};

// `ticks` firmware ticks of the nominal testbed; before each, one command per link (distinct
// tiny velocities) that the twin reads before it steps.
FaultRun run(const twin::TwinFaults& faults, int ticks) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  TestbedOptions o;
  o.devices.servo = devices::ServoMode::Ideal;
  o.timestep = kDt;
  Simulation sim(tb, o);
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.vicon.enabled = false;
  to.config.faults = faults;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const twin::TwinConfig cfg = block.twinConfig();
  const int n = sim.numLinks();
  std::vector<UdpSocket> ground;
  for (int k = 0; k < n; ++k)
    ground.push_back(UdpSocket::bound({cfg.ground, cfg.telemetryPort(k)}, "test ground station"));
  const UdpSocket client = UdpSocket::bound({block.ground, 0}, "test client");
  FaultRun r;
  r.telemetry.resize(static_cast<std::size_t>(n));
  r.emitted.resize(static_cast<std::size_t>(n));
  std::array<uint8_t, 64> buf{};
  int64_t sent = 0;
  for (int tick = 0; tick < ticks; ++tick) {
    for (int k = 0; k < n; ++k)
      test::sendCommand(client, tw->linkEndpoint(k), 1e-5f * static_cast<float>(tick * n + k + 1));
    sent += n;
    // Loopback delivers at once; the bound only guards against a stalled machine.
    const auto until = twin::Clock::now() + std::chrono::seconds(5);
    do tw->serviceNetwork();
    while (tw->counters().commands_in < sent && twin::Clock::now() < until &&
           (std::this_thread::yield(), true));
    EXPECT_EQ(tw->counters().commands_in, sent);
    for (int j = 0; j < kStepsPerTick; ++j) {
      const double t = sim.time();
      tw->step();
      for (const EmittedTelemetry& e : sim.emittedTelemetry())
        r.emitted[static_cast<std::size_t>(e.link)].push_back(e.bytes);
      for (int k = 0; k < n; ++k)
        while (const auto d = ground[static_cast<std::size_t>(k)].receive(buf))
          r.telemetry[static_cast<std::size_t>(k)].push_back(
              {{buf.begin(), buf.begin() + std::min<int>(d->size, buf.size())}, t});
    }
  }
  r.commands = tw->recorder().commands();
  r.tlm = tw->figures().telemetry_faults;
  return r;
}

twin::TwinFaults everything(uint64_t seed) {
  twin::TwinFaults f;
  f.seed = seed;
  for (twin::FaultSettings* s : {&f.commands, &f.telemetry}) {
    s->loss = 0.1;
    s->duplicate = 0.1;
    s->reorder = 0.1;
    s->delay = 0.02;
    s->jitter = 0.05;
  }
  f.telemetry.swap = 0.1;
  f.silent.push_back({2, 3.0, 5.0});
  return f;
}

// What of a command's fate is simulated (the wall-clock fields are not reproducible).
bool sameFates(const std::vector<twin::CommandRecord>& a,
               const std::vector<twin::CommandRecord>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].link != b[i].link || a[i].value != b[i].value || a[i].status != b[i].status ||
        a[i].duplicate != b[i].duplicate || a[i].t_arrival != b[i].t_arrival ||
        a[i].t_applied != b[i].t_applied || a[i].t_taken != b[i].t_taken)
      return false;
  return true;
}

TEST(TwinFaultWire, OneSeedGivesTheSameDatagramsAndCommandFatesEveryRun) {
  test::MujocoWarningGuard guard;
  const FaultRun a = run(everything(11), 100);
  const FaultRun b = run(everything(11), 100);
  const FaultRun c = run(everything(12), 100);
  EXPECT_TRUE(a.telemetry == b.telemetry);
  EXPECT_TRUE(sameFates(a.commands, b.commands));
  EXPECT_FALSE(a.telemetry == c.telemetry);
  EXPECT_FALSE(sameFates(a.commands, c.commands));
  // Every fault happened, on the wire: fewer, more, late, out of order, swapped, silent.
  const twin::FaultCounters& f = a.tlm;
  EXPECT_GT(f.lost, 0);
  EXPECT_GT(f.duplicated, 0);
  EXPECT_GT(f.reordered, 0);
  EXPECT_GT(f.swapped, 0);
  EXPECT_GT(f.silenced, 0);
  long taken = 0, lost = 0, silenced = 0;
  for (const auto& r : a.commands) {
    taken += r.status == twin::CommandStatus::Taken;
    lost += r.status == twin::CommandStatus::Lost;
    silenced += r.status == twin::CommandStatus::Silenced;
    if (r.t_taken >= 0) {
      EXPECT_GE(r.t_taken, r.t_arrival + 0.02 - 1e-9);  // the delay
    }
  }
  EXPECT_GT(taken, 0);
  EXPECT_GT(lost, 0);
  EXPECT_GT(silenced, 0);
  // Link C said nothing in [3, 5) s (but for what was in transit at 3 s: delay + jitter).
  for (const Heard& h : a.telemetry[2]) EXPECT_FALSE(h.t >= 3.07 && h.t < 5.0 - 1e-9) << h.t;
}

// The datagram `e` with its four fields rotated by one: (v, tau, checksum, q).
bool isRotation(const std::vector<uint8_t>& rx, const devices::Datagram& e) {
  for (int i = 0; i < 16; ++i)
    if (rx[static_cast<std::size_t>(i)] != e[static_cast<std::size_t>((i + 4) % 16)]) return false;
  return true;
}

TEST(TwinFaultWire, RotatedFieldsFailTheChecksumAtTheSwapRateExchangedOnesPassIt) {
  test::MujocoWarningGuard guard;
  constexpr double kSwap = 0.2, kSigmas = 4.0;
  twin::TwinFaults f;
  f.seed = 4;
  f.telemetry.swap = kSwap;
  const FaultRun r = run(f, 150);
  long total = 0, rotated = 0;
  for (std::size_t k = 0; k < r.telemetry.size(); ++k) {
    ASSERT_EQ(r.telemetry[k].size(), r.emitted[k].size());  // nothing lost: one for one
    for (std::size_t i = 0; i < r.emitted[k].size(); ++i) {
      const std::vector<uint8_t>& rx = r.telemetry[k][i].bytes;
      const devices::Datagram& e = r.emitted[k][i];
      devices::Datagram d{};
      std::copy(rx.begin(), rx.end(), d.begin());
      ++total;
      if (std::equal(e.begin(), e.end(), rx.begin())) {
        EXPECT_TRUE(devices::parseTelemetry(d));
        continue;
      }
      EXPECT_TRUE(isRotation(rx, e)) << k << " " << i;
      EXPECT_FALSE(devices::parseTelemetry(d)) << k << " " << i;  // the checksum sees it
      ++rotated;
    }
  }
  const double mean = kSwap * total, sd = std::sqrt(total * kSwap * (1 - kSwap));
  EXPECT_LE(std::abs(rotated - mean), kSigmas * sd) << rotated << " of " << total;
  EXPECT_EQ(rotated, r.tlm.swapped);

  f.telemetry.swap_kind = twin::SwapKind::Exchange;
  const FaultRun x = run(f, 50);
  long exchanged = 0;
  for (std::size_t k = 0; k < x.telemetry.size(); ++k)
    for (std::size_t i = 0; i < x.telemetry[k].size(); ++i) {
      devices::Datagram d{};
      std::copy(x.telemetry[k][i].bytes.begin(), x.telemetry[k][i].bytes.end(), d.begin());
      EXPECT_TRUE(devices::parseTelemetry(d)) << k << " " << i;  // the checksum cannot see it
      exchanged += d != x.emitted[k][i];
    }
  EXPECT_GT(exchanged, 0);
}

TEST(TwinFaultWire, ATelemetryDelayHoldsEachDatagramThatLongInSimulatedTime) {
  test::MujocoWarningGuard guard;
  twin::TwinFaults f;
  f.telemetry.delay = 0.05;
  const FaultRun r = run(f, 30);
  const FaultRun now = run(twin::TwinFaults{}, 30);
  for (std::size_t k = 0; k < r.telemetry.size(); ++k) {
    ASSERT_EQ(now.telemetry[k].size(), 30u);
    ASSERT_EQ(r.telemetry[k].size(), 30u);  // the last tick's sent within the run
    for (std::size_t i = 0; i < r.telemetry[k].size(); ++i) {
      EXPECT_EQ(r.telemetry[k][i].bytes, now.telemetry[k][i].bytes);
      EXPECT_NEAR(r.telemetry[k][i].t - now.telemetry[k][i].t, 0.05, 1e-9) << k << " " << i;
    }
  }
}

}  // namespace
}  // namespace fssim
