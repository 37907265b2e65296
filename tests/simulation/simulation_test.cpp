// The step API: stepping a simulation from outside gives what `fssim run` records, bit for bit;
// reset and the seed make it repeatable; a velocity command is taken at the firmware's next
// tick; a testbed opens without a scenario; what only the compiled model can check is refused at
// the scenario's keys; one model compilation per simulation; no heap allocation per step.
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "support/malloc_counter.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

std::filesystem::path scenarioPath(const std::string& name) {
  return test::sourceDir() / "scenarios" / (name + ".yaml");
}

std::shared_ptr<const Scenario> load(const std::string& name) {
  return std::make_shared<const Scenario>(loadScenario(scenarioPath(name)));
}

// Every state row of `rows` equals, bit for bit, what a sampler reads at the same steps.
TEST(Simulation, SteppedFromOutsideItRecordsWhatTheRunnerRecords) {
  test::MujocoWarningGuard guard;
  const auto s = load("default");
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  ro.max_duration = 3.0;
  const RunResult run = runScenario(*s, ro);
  ASSERT_TRUE(run.complete) << run.error;

  Simulation sim(s);
  sim.endAfter(run.steps);
  StateSampler sampler(sim.model());
  std::vector<double> row(static_cast<std::size_t>(sampler.cols()));
  int r = 0;
  const int every = s->outputs.state_every;
  for (long k = 0; k <= run.steps; ++k) {
    sim.updateDevices();
    if (k % every == 0 || k == run.steps) {
      sampler.sample(sim.mj(), sim.data(), sim.time(), sim.outputTorques().data(), row.data());
      for (int c = 0; c < sampler.cols(); ++c)
        ASSERT_EQ(row[static_cast<std::size_t>(c)], run.state.at(r, c))
            << "row " << r << " column " << sampler.columns()[static_cast<std::size_t>(c)];
      ++r;
    }
    if (k < run.steps) sim.integrate();
  }
  EXPECT_EQ(r, run.state.rows());
  EXPECT_TRUE(sim.finished());
  EXPECT_THROW(sim.integrate(), std::logic_error);
}

TEST(Simulation, ResetAndTheSeedMakeItRepeatable) {
  test::MujocoWarningGuard guard;
  // Noisy sensors and a lossy telemetry path: everything random comes from the seed.
  const auto s = load("calibration_campaign");
  Simulation a(s), b(s);
  const auto state = [](const Simulation& sim) {
    std::vector<double> v(sim.data()->qpos, sim.data()->qpos + sim.mj()->nq);
    v.insert(v.end(), sim.data()->qvel, sim.data()->qvel + sim.mj()->nv);
    for (int i = 0; i < sim.numLinks(); ++i) v.push_back(sim.torqueReading(i));
    return v;
  };
  a.advanceTo(2.0);
  const auto first = state(a);
  const auto mocap = a.captureMocap();
  a.reset();
  EXPECT_EQ(a.time(), 0.0);
  a.advanceTo(2.0);
  b.advanceTo(2.0);
  EXPECT_EQ(state(a), first);
  EXPECT_EQ(state(b), first);
  EXPECT_EQ(a.captureMocap().base.x, mocap.base.x);
}

TEST(Simulation, AVelocityCommandIsTakenAtTheFirmwaresNextTick) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  TestbedOptions o;
  o.devices.servo = devices::ServoMode::Ideal;
  Simulation sim(tb, o);
  EXPECT_FALSE(sim.runsPlan());
  EXPECT_EQ(sim.totalSteps(), -1);
  const long per_tick = sim.scenario().steps_per_tick;  // 100 steps of 1 ms: 10 Hz
  sim.advanceTo(0.05);                                  // between firmware ticks
  constexpr double kCommand = 0.2;                      // [rad/s]
  sim.sendVelocityCommand(1, kCommand);
  // Nothing happens before the tick at 0.1 s ...
  while (sim.stepIndex() < per_tick) {
    sim.step();
    EXPECT_EQ(sim.devices().driverCommand(1), 0.0) << "t = " << sim.time();
  }
  // ... which takes it: the float32 of the datagram, in the driver's 0.1 counts/s.
  sim.updateDevices();
  const double cpr = tb.links[1].servo.encoder_counts_per_rad;
  const double sent = static_cast<float>(kCommand);
  EXPECT_EQ(sim.devices().driverCommand(1), std::round(sent * cpr * 10.0) / (cpr * 10.0));
  ASSERT_EQ(sim.emittedTelemetry().size(), static_cast<std::size_t>(sim.numLinks()));
  sim.integrate();
  sim.advanceTo(1.1);
  // The ideal servo tracks it: ~0.2 rad/s after a second.
  EXPECT_NEAR(sim.qdot(1), kCommand, 1e-6);
  EXPECT_NEAR(sim.q(1), kCommand * 1.0, 5e-3);
  EXPECT_THROW(sim.sendVelocityCommand(7, 0.1), std::out_of_range);
  // An internally actuated system keeps its (zero) momentum: on ideal bearings P_x, P_y, L_z.
  const Eigen::Matrix<double, 6, 1> h = sim.momentum();
  for (int c : {0, 1, 5}) EXPECT_LT(std::abs(h[c]), 1e-10) << c;
}

// The fate of each command comes back as events of the updateDevices it happened in, with the
// sender's tag: the caller's command taken at the firmware's next tick, the plan's queued.
TEST(Simulation, CommandEventsSayWhatBecameOfEachCommand) {
  test::MujocoWarningGuard guard;
  using Kind = devices::CommandEvent::Kind;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  Simulation sim(tb, TestbedOptions{});
  sim.advanceTo(0.05);
  EXPECT_FALSE(sim.sendVelocityCommand(2, 0.1, 42).displaced);
  int taken = 0;
  while (sim.stepIndex() <= sim.scenario().steps_per_tick) {
    sim.updateDevices();
    for (const devices::CommandEvent& e : sim.commandEvents()) {
      EXPECT_EQ(e.kind, Kind::Taken);
      EXPECT_EQ(e.link, 2);
      EXPECT_EQ(e.tag, 42);
      EXPECT_DOUBLE_EQ(e.t, 0.1);  // the firmware tick that took it
      EXPECT_FLOAT_EQ(e.value, 0.1f);
      ++taken;
    }
    sim.integrate();
  }
  EXPECT_EQ(taken, 1);
  // A scenario's plan: one Queued event per link at a ground-station tick, tag -1.
  Simulation run(load("default"));
  run.updateDevices();
  int queued = 0;
  for (const devices::CommandEvent& e : run.commandEvents())
    if (e.kind == Kind::Queued && e.tag == -1) ++queued;
  EXPECT_EQ(queued, run.numLinks());
}

TEST(Simulation, TelemetryBytesAreTheFirmwaresDatagrams) {
  test::MujocoWarningGuard guard;
  Simulation sim(load("default"));
  int emitted = 0, received = 0;
  while (sim.time() < 1.0) {
    sim.updateDevices();
    for (const EmittedTelemetry& e : sim.emittedTelemetry()) {
      ++emitted;
      const auto t = devices::parseTelemetry(e.bytes);
      ASSERT_TRUE(t.has_value());
      EXPECT_EQ(e.bytes, devices::encodeTelemetry(t->position, t->velocity, t->torque));
      EXPECT_EQ(e.bytes, sim.devices().latestPacket(e.link));
    }
    received += static_cast<int>(sim.receivedTelemetry().size());
    sim.integrate();
  }
  // 10 Hz per link over [0, 1): 10 ticks of 4 links; no loss is configured.
  EXPECT_EQ(emitted, 40);
  EXPECT_EQ(received, 40);
}

TEST(Simulation, OneModelCompilationPerSimulation) {
  const auto s = load("default");
  const long before = CompiledModel::compileCount();
  Simulation sim(s);
  sim.advanceTo(0.01);
  sim.reset();
  EXPECT_EQ(CompiledModel::compileCount() - before, 1);
}

TEST(Simulation, StepAllocatesNothing) {
  test::MujocoWarningGuard guard;
  Simulation sim(load("default"));
  sim.advanceTo(0.6);  // every device has started, the first move is under way
  test::startCountingAllocations();
  for (int k = 0; k < 1000; ++k) sim.step();
  EXPECT_EQ(test::stopCountingAllocations(), 0);
}

// Checks that need the compiled model fail at open, at the scenario key they concern.
InputError openError(const std::string& text) {
  test::TempDir dir("sim_open");
  const auto file = dir / "s.yaml";
  test::writeText(file, text);
  try {
    Simulation sim(std::make_shared<const Scenario>(loadScenario(file)));
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", 0, "", "");
}

TEST(Simulation, CompiledModelChecksNameTheScenarioKey) {
  const InputError dt =
      openError("testbed: models/fss_marsman_nominal.yaml\ntimestep: 0.02\nduration: 1\n");
  EXPECT_EQ(dt.line(), 2);
  EXPECT_EQ(dt.key(), "timestep");
  EXPECT_THAT(dt.what(), HasSubstr("too large for the devices"));
  // Without a timestep key the testbed's is the one too large: blamed on the testbed key.
  const InputError tb_dt = openError(
      "duration: 1\n"
      "testbed: {file: models/fss_marsman_nominal.yaml, overrides: {timestep: 0.02}}\n");
  EXPECT_EQ(tb_dt.line(), 2);
  EXPECT_EQ(tb_dt.key(), "testbed");
  EXPECT_THAT(tb_dt.what(), HasSubstr("the testbed's timestep"));
  const InputError cam = openError(
      "testbed: models/fss_marsman_nominal.yaml\nduration: 1\n"
      "render:\n  - {kind: still, times: [0.5], camera: topp}\n");
  EXPECT_EQ(cam.line(), 4);
  EXPECT_EQ(cam.key(), "render[0].camera");
  EXPECT_THAT(cam.what(), HasSubstr("did you mean 'top'"));
  // A pad above the table is refused by the contact model.
  const InputError pad = openError(
      "testbed:\n  file: models/fss_marsman_nominal.yaml\n"
      "  overrides: {base: {com_height: 0.5}}\n"
      "bearing: contact\nduration: 1\n");
  EXPECT_EQ(pad.line(), 4);
  EXPECT_EQ(pad.key(), "bearing");
  EXPECT_THAT(pad.what(), HasSubstr("on the table"));
}

}  // namespace
}  // namespace fssim
