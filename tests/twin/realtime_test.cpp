// The paced loop end to end, briefly and fast (K = 20): the twin from a testbed with no plan,
// the reference ground station replaying the default plan in real time. Timing is not asserted
// here (scripts/twin-timing.sh measures it); what is: the run ends at its duration, every
// datagram arrives well formed, the commands are taken, a stop request ends a run cleanly.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

constexpr double kSpeed = 20.0;

TEST(TwinRealtime, AShortFastRunDeliversEverythingWellFormed) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  const Scenario plan = loadScenario(test::sourceDir() / "scenarios" / "default.yaml");
  Simulation sim(tb, TestbedOptions{});
  twin::TwinOptions to;
  to.config.speed = kSpeed;
  to.config.lockstep = false;
  // 0.5 s of wall time: the ground station's 3 s (0.15 s) fit in it with a wide margin for a
  // loaded machine (it starts after the twin).
  to.config.duration = 10.0;
  to.state_every = 10;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  twin::GroundFigures gf;
  {
    test::TwinThread th(*tw);
    twin::GroundClientOptions go = block.groundOptions(false);
    go.speed = kSpeed;
    go.duration = 3.0;
    twin::GroundClient gc(plan, go);
    gc.run();
    gf = gc.figures();
    // Wait for the twin's own end (duration) rather than stopping it.
    while (!tw->ended()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    th.join();
  }
  EXPECT_EQ(tw->error(), "");
  // Paced: no step starts before its wall time W(t_k) = W_0 + t_k / K (less the shortest sleep
  // the twin skips, 0.2 ms), so the run takes at least 10 s / K; free-running it would take
  // ~0.1 s. The upper bound only catches a twin that does not keep up at all.
  const twin::TwinFigures f = tw->figures();
  EXPECT_EQ(f.speed, kSpeed);
  EXPECT_GE(f.wall_seconds, 10.0 / kSpeed - 1e-3);
  EXPECT_LT(f.wall_seconds, 10.0 / kSpeed + 10.0);
  EXPECT_EQ(static_cast<long>(f.lag.size()), 1);  // one 10 s window of wall time
  EXPECT_EQ(sim.stepIndex(), 10000);
  EXPECT_EQ(tw->recorder().result().state.rows(), 1001);
  EXPECT_EQ(tw->counters().commands_bad, 0);
  // 30 ticks in 3 s; one woken after the next was due is skipped (a loaded machine).
  EXPECT_EQ(gf.ticks + gf.ticks_skipped, 30);
  EXPECT_GE(gf.ticks, 20);
  EXPECT_EQ(tw->counters().commands_in, 4 * gf.ticks);
  for (const auto& c : tw->recorder().commands()) EXPECT_EQ(c.status, twin::CommandStatus::Taken);
  long ok = 0;
  for (const auto& L : gf.links) {
    EXPECT_EQ(L.bad_checksum + L.bad_size, 0) << L.name;
    ok += L.received;
  }
  EXPECT_GT(ok, 4 * 25);  // the ground station listened for ~3 of the 10 s
  EXPECT_GT(gf.vicon_datagrams, 250);
  EXPECT_EQ(gf.vicon_bad, 0);
}

TEST(TwinRealtime, AStopRequestEndsWithAFinalSample) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  Simulation sim(tb, TestbedOptions{});
  twin::TwinOptions to;
  to.config.speed = kSpeed;
  to.state_every = 7;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  {
    test::TwinThread th(*tw);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    th.join();  // requests the stop
  }
  EXPECT_TRUE(tw->ended());
  const StateSamples& st = tw->recorder().result().state;
  ASSERT_GT(st.rows(), 1);
  // The last row is the stop step's, whether or not it falls on the state_every grid.
  EXPECT_EQ(st.at(st.rows() - 1, 0), sim.time());
  EXPECT_EQ(tw->recorder().result().steps, sim.stepIndex());
}

}  // namespace
}  // namespace fssim
