// The twin's step does no heap allocation: commands in through the emulated network, devices,
// recording, telemetry and motion capture out.
#include <gtest/gtest.h>

#include "support/malloc_counter.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"
#include "fssim/sections/builtin_sections.hpp"

namespace fssim {
namespace {

TEST(TwinNoMalloc, StepsWithTrafficAndFaultsAllocateNothing) {
  test::MujocoWarningGuard guard;
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  Simulation sim(s);  // with its plan: plan commands and UDP commands share the buffers
  twin::TwinOptions to;
  to.config.lockstep = true;
  to.config.faults.commands.reorder = 0.2;
  to.config.faults.commands.delay = 0.05;
  to.config.faults.telemetry.loss = 0.1;
  to.config.faults.telemetry.duplicate = 0.1;
  to.config.faults.telemetry.jitter = 0.02;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  long observed = 0;  // the live-feed hook is called once per step, allocating nothing
  double t_seen = -1.0;
  tw->setStepObserver([&](const Simulation& s_) {
    ++observed;
    t_seen = s_.time();
  });
  const twin::UdpSocket client = twin::UdpSocket::bound({block.ground, 0}, "test client");
  const auto run = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      if (k % 100 == 50)
        for (int i = 0; i < 4; ++i) test::sendCommand(client, tw->linkEndpoint(i), 0.01f * i);
      if (k % 100 == 60) client.sendTo(tw->linkEndpoint(1), std::array<uint8_t, 3>{1, 2, 3});
      tw->serviceNetwork();
      tw->step();
    }
  };
  run(500);  // warm-up
  test::startCountingAllocations();
  run(3000);
  const long allocations = test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(observed, 3500);
  EXPECT_EQ(t_seen, sim.time());
  EXPECT_GT(tw->counters().commands_in, 100);
  EXPECT_GT(tw->counters().telemetry_out, 100);
  EXPECT_GT(tw->counters().vicon_out, 300);
  EXPECT_GT(tw->counters().commands_bad, 30);
}

}  // namespace
}  // namespace fssim
