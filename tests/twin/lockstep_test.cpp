// Lockstep: a scenario's plan commanded over UDP by the reference ground station, to a twin that
// does not run the plan itself, gives the recording of `fssim run`, byte for byte.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

namespace fssim {
namespace {

struct Recordings {
  std::string state, telemetry;          // twin
  std::string run_state, run_telemetry;  // fssim run
  RunResult twin_result;
  twin::TwinCounters counters;
  std::vector<twin::CommandRecord> commands;
  long gs_received = 0, gs_bad = 0;
};

// Runs `name` through fssim run and through the twin commanded over UDP; writes both recordings
// with the writers of `fssim run` and reads them back.
Recordings runBoth(const std::shared_ptr<const Scenario>& scenario) {
  test::TempDir dir("twin_lockstep");
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  const RunResult ref = runScenario(*scenario, ro);
  writeRunOutputs(*scenario, ref, dir / "run");

  OpenOptions oo;
  oo.run_plan = false;  // the plan comes over UDP only
  Simulation sim(scenario, oo);
  twin::TwinOptions to;
  to.config.lockstep = true;
  test::LoopbackBlock block;
  auto tw = test::makeTwin(sim, to, block);
  Recordings out;
  {
    test::TwinThread th(*tw);
    twin::GroundClient gc(*scenario, block.groundOptions());
    gc.run();
    th.join();
    for (const auto& r : gc.telemetry()) (r.ok ? out.gs_received : out.gs_bad) += 1;
  }
  EXPECT_TRUE(tw->ended());
  EXPECT_EQ(tw->error(), "");
  tw->write(dir / "twin");
  out.state = test::readText(dir / "twin" / "state.csv");
  out.telemetry = test::readText(dir / "twin" / "telemetry.csv");
  out.run_state = test::readText(dir / "run" / "state.csv");
  out.run_telemetry = test::readText(dir / "run" / "telemetry.csv");
  out.twin_result = tw->recorder().result();
  out.counters = tw->counters();
  out.commands = tw->recorder().commands();
  return out;
}

Recordings runBoth(const std::string& name) {
  return runBoth(
      std::make_shared<const Scenario>(loadScenario(test::sourceDir() / "scenarios" / name)));
}

void expectMeaningful(const Recordings& r, int links, long ticks) {
  // Every tick but the final one carried one command per link, and every one was taken.
  EXPECT_EQ(r.counters.commands_in, links * ticks);
  EXPECT_EQ(r.counters.commands_bad, 0);
  EXPECT_EQ(static_cast<long>(r.commands.size()), links * ticks);
  for (const auto& c : r.commands) EXPECT_EQ(c.status, twin::CommandStatus::Taken);
  // The ground station heard every datagram the twin sent, all with good checksums.
  EXPECT_EQ(r.gs_received, r.counters.telemetry_out);
  EXPECT_EQ(r.gs_bad, 0);
  EXPECT_EQ(r.counters.telemetry_out, static_cast<long>(r.twin_result.telemetry.size()));
}

TEST(TwinLockstep, DefaultScenarioOverUdpEqualsFssimRunByteForByte) {
  test::MujocoWarningGuard guard;
  const Recordings r = runBoth("default.yaml");
  ASSERT_FALSE(r.state.empty());
  EXPECT_TRUE(r.state == r.run_state) << "state.csv differs";
  EXPECT_TRUE(r.telemetry == r.run_telemetry) << "telemetry.csv differs";
  // The arm moved, on the commands that came over UDP only: joint A went out to 30 deg.
  const StateSamples& st = r.twin_result.state;
  const std::vector<double> qA = st.series("q_A");
  EXPECT_GT(*std::max_element(qA.begin(), qA.end()), 0.5);
  expectMeaningful(r, 4, 200);  // 20 s at 10 Hz: ticks 0..199 carry commands, 200 is final
}

TEST(TwinLockstep, ClosedLoopTargetsOnReceivedTelemetryEqualFssimRun) {
  test::MujocoWarningGuard guard;
  // all_joints ends with a position target: each command depends on the telemetry heard.
  const Recordings r = runBoth("all_joints.yaml");
  EXPECT_TRUE(r.state == r.run_state) << "state.csv differs";
  EXPECT_TRUE(r.telemetry == r.run_telemetry) << "telemetry.csv differs";
  expectMeaningful(r, 4, 120);
  const StateSamples& st = r.twin_result.state;
  for (const char* q : {"q_A", "q_B", "q_C", "q_D"})  // back to zero by the target loop
    EXPECT_LT(std::abs(st.at(st.rows() - 1, st.column(q))), 0.02) << q;
}

// Telemetry held back behind the next datagram, under a position target that closes on it. The
// packet carries no send time or sequence number, so the ground station over UDP takes the last
// datagram to arrive; fssim run's emulated ground station took the one sent last and differed
// (a new user's finding: from t = 4.13 s on a target scenario with reorder 0.1).
TEST(TwinLockstep, ReorderedTelemetryUnderATargetEqualsFssimRun) {
  test::MujocoWarningGuard guard;
  test::TempDir dir("twin_lockstep_reorder");
  std::string text = test::readText(test::sourceDir() / "scenarios" / "all_joints.yaml");
  const std::string tb = "testbed: models/fss_marsman_nominal.yaml";
  text.replace(text.find(tb), tb.size(),
               "testbed: " + (test::sourceDir() / "models" / "fss_marsman_nominal.yaml").string() +
                   "\ndevices: {telemetry: {reorder: 0.3}}");
  test::writeText(dir / "reordered.yaml", text);
  const auto scenario = std::make_shared<const Scenario>(loadScenario(dir / "reordered.yaml"));
  const Recordings r = runBoth(scenario);
  // The reordering acts: the same scenario without it records another run.
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  const RunResult plain =
      runScenario(loadScenario(test::sourceDir() / "scenarios" / "all_joints.yaml"), ro);
  EXPECT_NE(stateCsv(plain.state), r.run_state) << "the reordering changed nothing";
  EXPECT_TRUE(r.state == r.run_state) << "state.csv differs";
  EXPECT_TRUE(r.telemetry == r.run_telemetry) << "telemetry.csv differs";
}

}  // namespace
}  // namespace fssim
