// The twin's emulated network end to end (lockstep, fixed seeds): telemetry loss seen by the
// ground station and command reordering seen by the firmwares within binomial bounds of the
// settings; a silent link; and the recording says which telemetry left the twin.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

using twin::CommandStatus;

constexpr double kSigmas = 4.0;

void expectBinomial(long count, long trials, double p, const char* what) {
  const double mean = p * static_cast<double>(trials);
  const double sd = std::sqrt(static_cast<double>(trials) * p * (1.0 - p));
  EXPECT_LE(std::abs(static_cast<double>(count) - mean), kSigmas * sd)
      << what << ": " << count << " of " << trials << ", expected " << mean << " +- " << sd;
}

TEST(TwinFaults, TelemetryLossSeenByTheGroundStationIsWithinBinomialBounds) {
  test::MujocoWarningGuard guard;
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  OpenOptions oo;
  oo.run_plan = false;
  Simulation sim(s, oo);
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.faults.telemetry.loss = 0.2;
  to.config.faults.seed = 3;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  long received = 0;
  {
    test::TwinThread th(*tw);
    twin::GroundClient gc(*s, block.groundOptions());
    gc.run();
    th.join();
    for (const auto& r : gc.telemetry()) received += r.ok ? 1 : 0;
  }
  const auto& tel = tw->recorder().result().telemetry;
  const long emitted = static_cast<long>(tel.size());
  ASSERT_EQ(emitted, 4 * 201);  // 10 Hz over 20 s, both ends, four links
  expectBinomial(emitted - received, emitted, 0.2, "telemetry lost");
  // The recording marks exactly the datagrams that left the twin.
  const long accepted = std::count_if(tel.begin(), tel.end(), [](auto& r) { return r.accepted; });
  EXPECT_EQ(accepted, received);
  EXPECT_EQ(tw->counters().telemetry_dropped, emitted - received);
}

// A minimal ground station: a sequence-numbered command to link A every other tick (the
// firmware takes one per tick: the idle tick empties its buffer again after a reordering).
struct CommandRun {
  std::vector<twin::CommandRecord> log;
  long commands = 0;
};

CommandRun commandTicks(const twin::FaultSettings& f, int commands,
                        const std::vector<twin::SilentWindow>& silent = {}) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  TestbedOptions o;  // ideal servos allow 10 ms steps: ten per tick keep the test quick
  o.devices.servo = devices::ServoMode::Ideal;
  o.timestep = 0.01;
  Simulation sim(tb, o);
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.vicon.enabled = false;
  to.config.faults.commands = f;
  to.config.faults.silent = silent;
  to.config.faults.seed = 5;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  const twin::UdpSocket client = twin::UdpSocket::bound({block.ground, 0}, "test client");
  {
    test::TwinThread th(*tw);
    for (int n = 0; n < 2 * commands; ++n) {
      // Tiny distinct velocities: the value is the sequence number.
      if (n % 2 == 0)
        test::sendCommand(client, tw->linkEndpoint(0), 1e-6f * static_cast<float>(n / 2 + 1));
      const std::string r =
          test::request(client, tw->controlEndpoint(), fmt::format("tick {} {}", n, n / 2 + 1));
      EXPECT_EQ(r.rfind("done", 0), 0u) << r;
    }
    th.join();
  }
  return {tw->recorder().commands(), commands};
}

TEST(TwinFaults, CommandReorderingSeenByTheFirmwareIsWithinBinomialBounds) {
  test::MujocoWarningGuard guard;
  twin::FaultSettings f;
  f.reorder = 0.1;
  f.loss = 0.05;
  const CommandRun run = commandTicks(f, 1000);
  // The firmware takes one command per tick, oldest first: a held-back command is taken after
  // the one sent after it.
  std::vector<std::pair<double, float>> taken;  // (t_taken, sequence value)
  long lost = 0;
  for (const auto& c : run.log) {
    if (c.status == CommandStatus::Lost) ++lost;
    if (c.status == CommandStatus::Taken) taken.emplace_back(c.t_taken, c.value);
  }
  std::sort(taken.begin(), taken.end());
  long held = 0;
  float newest = 0.0f;
  for (const auto& [t, v] : taken) {
    if (v < newest) ++held;
    newest = std::max(newest, v);
  }
  // None left waiting but, perhaps, the last one held back (no successor to follow).
  EXPECT_GE(static_cast<long>(taken.size()) + lost, run.commands - 1);
  expectBinomial(lost, run.commands, 0.05, "commands lost");
  const long survivors = run.commands - lost;
  expectBinomial(held, survivors - held, 0.1, "commands reordered");
}

TEST(TwinFaults, ASilentLinkTakesNoCommandsInItsWindow) {
  test::MujocoWarningGuard guard;
  const CommandRun run = commandTicks({}, 20, {{0, 1.0, 2.0}});
  for (const auto& c : run.log) {
    const bool inside = c.t_arrival >= 1.0 - 1e-9 && c.t_arrival < 2.0 - 1e-9;
    EXPECT_EQ(c.status, inside ? CommandStatus::Silenced : CommandStatus::Taken) << c.t_arrival;
  }
}

}  // namespace
}  // namespace fssim
