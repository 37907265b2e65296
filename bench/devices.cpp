// Steps per second with every device on (emulated servos, firmware, torque sensor noise, lossy
// telemetry read back, pad drag, misalignment, tubing, tilt) beside bare mj_step of the same model
// in the same run (mujoco-testspeed style), two ways:
// - BM_Devices: the device layer alone in a bare loop (DeviceSet::beforeStep + mj_step);
// - BM_Step: the same through the step API (Simulation::step: devices, the physics step from the
//   forward pass it holds, mj_forward, telemetry events, divergence check), commanded the same
//   way; its overhead over BM_Devices is printed (target: at most 10 %);
// - BM_Scenario: the whole `fssim run` of scenarios/default.yaml (20 s) with those devices on,
//   as runScenario does it in memory (model build, recording every 10 steps, telemetry log,
//   captures and summary included; no files, no renders);
// - BM_RecorderRow: the recorder's cost per state row on its own (RunRecorder::afterUpdate).
// Prints the ratio
// devices / bare per bearing model (medians of 9 interleaved repetitions unless
// --benchmark_repetitions is given); the target is at least 0.85 (issue 25).
//
//   bench_devices [--benchmark_repetitions=N]

#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <cctype>
#include <chrono>
#include <memory>
#include <map>
#include <string>
#include <vector>

#include "fssim/devices/device_set.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/run_recorder.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "rate_reporter.hpp"

namespace {

using namespace fssim;
using namespace fssim::devices;

const Testbed& testbed() {
  static const Testbed tb =
      loadTestbed(std::string(FSSIM_SOURCE_DIR) + "/models/fss_marsman_nominal.yaml");
  return tb;
}

CompiledModelPtr model(BearingModel b) {
  ModelOptions opt;
  opt.bearing = b;
  opt.timestep = testbed().timestep;
  return CompiledModel::build(testbed(), opt);
}

DeviceConfig allOn() {
  DeviceConfig c;
  c.servo = ServoMode::Emulated;
  c.random_firmware_phase = true;
  c.torque_sensor.noise_counts = 2000;
  c.telemetry_loss = 0.02;
  c.telemetry_reorder = 0.01;
  c.drag_time_constant = 60;
  PadImperfection p;
  p.target = "base";
  p.misalignment = Eigen::Vector2d(0.002, 0.001);
  c.pads.push_back(p);
  c.tubing_damping = 0.001;
  c.tilt.angle = 50e-6;
  c.tilt.direction = 0.5;
  return c;
}

void BM_Bare(benchmark::State& st, BearingModel b) {
  const CompiledModelPtr cm = model(b);
  const mjModel* m = cm->mj();
  MjDataPtr d(mj_makeData(m));
  for (auto _ : st) {
    mj_step(m, d.get());
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_Devices(benchmark::State& st, BearingModel b) {
  const CompiledModelPtr cm = model(b);
  const mjModel* m = cm->mj();
  MjDataPtr d(mj_makeData(m));
  DeviceSet dev(*cm, allOn(), 1);
  const int n = testbed().numJoints();
  long k = 0;
  Telemetry t;
  for (auto _ : st) {
    // The ground station: a new velocity for every joint each second, alternating sign.
    if (k % 1000 == 0) {
      const double v = (k / 1000) % 2 == 0 ? 0.1 : -0.1;
      for (int i = 0; i < n; ++i) dev.setVelocityCommand(i, v, d->time);
    }
    dev.beforeStep(m, d.get());
    mj_step(m, d.get());
    for (int i = 0; i < n; ++i)
      while (dev.receiveTelemetry(i, t)) benchmark::DoNotOptimize(t);
    ++k;
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_Step(benchmark::State& st, BearingModel b) {
  TestbedOptions o;
  o.bearing = b;
  o.devices = allOn();
  o.seed = 1;
  Simulation sim(testbed(), o);
  const int n = testbed().numJoints();
  for (auto _ : st) {
    // The same ground station as BM_Devices.
    const long k = sim.stepIndex();
    if (k % 1000 == 0) {
      const double v = (k / 1000) % 2 == 0 ? 0.1 : -0.1;
      for (int i = 0; i < n; ++i) sim.sendVelocityCommand(i, v);
    }
    sim.step();
    benchmark::DoNotOptimize(sim.receivedTelemetry().data());
  }
  if (sim.diverged()) st.SkipWithError(sim.error().c_str());
  st.SetItemsProcessed(st.iterations());
}

// The default scenario with every device on, under bearing model b.
Scenario scenarioWithAllDevices(BearingModel b) {
  Scenario s = loadScenario(std::string(FSSIM_SOURCE_DIR) + "/scenarios/default.yaml");
  s.devices = allOn();
  s.bearing = b;
  s.render.clear();
  return s;
}

void BM_Scenario(benchmark::State& st, BearingModel b) {
  const Scenario s = scenarioWithAllDevices(b);
  RunOptions opt;
  opt.write_files = false;
  opt.progress = false;
  long steps = 0;
  for (auto _ : st) {
    const RunResult r = runScenario(s, opt);
    if (!r.complete) st.SkipWithError(r.error.c_str());
    steps += r.steps;
  }
  st.SetItemsProcessed(steps);
}

// The recorder's own cost per state row (run_recorder.hpp: a row of every column, the
// end-effector poses, the telemetry log, the pad watch), timed alone: the default scenario with
// every device on is stepped untimed, and RunRecorder::afterUpdate after each step is timed
// (a row at every step). A fresh recorder every 5000 rows, outside the timing.
void BM_RecorderRow(benchmark::State& st, BearingModel b) {
  const auto s = std::make_shared<const Scenario>(scenarioWithAllDevices(b));
  auto sim = std::make_unique<Simulation>(s);
  constexpr long kChunk = 5000;
  RecorderOptions ro;
  ro.state_every = 1;
  ro.expected_steps = kChunk;
  auto rec = std::make_unique<RunRecorder>(*sim, ro);
  long rows = 0;
  for (auto _ : st) {
    if (sim->finished()) {
      sim->reset();
      rec = std::make_unique<RunRecorder>(*sim, ro);
    } else if (rows % kChunk == 0 && rows > 0) {
      rec = std::make_unique<RunRecorder>(*sim, ro);
    }
    sim->updateDevices();
    const auto t0 = std::chrono::steady_clock::now();
    rec->afterUpdate(*sim, false);
    const auto t1 = std::chrono::steady_clock::now();
    st.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (!sim->finished()) sim->integrate();
    ++rows;
  }
  st.SetItemsProcessed(rows);
}

BENCHMARK_CAPTURE(BM_RecorderRow, ideal, BearingModel::Ideal)->UseManualTime();
BENCHMARK_CAPTURE(BM_Scenario, ideal, BearingModel::Ideal)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Scenario, contact, BearingModel::Contact)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Bare, ideal, BearingModel::Ideal);
BENCHMARK_CAPTURE(BM_Devices, ideal, BearingModel::Ideal);
BENCHMARK_CAPTURE(BM_Step, ideal, BearingModel::Ideal);
BENCHMARK_CAPTURE(BM_Bare, contact, BearingModel::Contact);
BENCHMARK_CAPTURE(BM_Devices, contact, BearingModel::Contact);
BENCHMARK_CAPTURE(BM_Step, contact, BearingModel::Contact);

// The ratio of each BM_Devices/x to BM_Bare/x.
void printRatios(const fssim::bench::RateReporter& rep) {
  for (const char* b : {"ideal", "contact"}) {
    const auto bare = rep.rate(fmt::format("BM_Bare/{}", b));
    if (!bare) continue;
    for (const char* what : {"Devices", "Step", "Scenario"}) {
      const auto dev = rep.rate(fmt::format("BM_{}/{}", what, b));
      if (!dev) continue;
      std::string name = what;
      for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      fmt::print("{:8s} bare {:10.0f} steps/s  {:8s} {:10.0f} steps/s  ratio {:.3f}{}\n", b, *bare,
                 name, *dev, *dev / *bare, name == "step" ? "" : " (target >= 0.85)");
    }
    // The step API's own cost per step over the device layer's bare loop.
    const auto dev = rep.rate(fmt::format("BM_Devices/{}", b));
    const auto step = rep.rate(fmt::format("BM_Step/{}", b));
    if (dev && step)
      fmt::print("{:8s} step API overhead over the device loop: {:+.1f} % (target <= +10 %)\n", b,
                 100.0 * (*dev / *step - 1.0));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<char*> args;
  const std::vector<std::string> own = fssim::bench::interleavedArgs(argc, argv, args);
  int n = static_cast<int>(own.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  fssim::bench::RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  printRatios(reporter);
  benchmark::Shutdown();
  return 0;
}
