#include "fssim/simulation/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "fssim/simulation/outputs.hpp"
#include "fssim/simulation/run_recorder.hpp"
#include "fssim/util/progress.hpp"

namespace fssim {

long runSteps(const Scenario& s, const RunOptions& opt) {
  if (!(opt.max_duration > 0)) return s.steps;
  const double k = opt.max_duration / s.timestep;  // compared in double: no overflow
  if (k >= static_cast<double>(s.steps)) return s.steps;
  return std::max(1L, std::lround(k));
}

RunResult runSimulation(Simulation& sim, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario& s = sim.scenario();
  if (sim.totalSteps() < 0)
    throw std::invalid_argument("runSimulation needs a simulation opened from a scenario");
  const long steps = runSteps(s, opt);
  sim.endAfter(steps);
  RecorderOptions ro;
  ro.state_every = opt.state_every > 0 ? opt.state_every : s.outputs.state_every;
  ro.expected_steps = steps - sim.stepIndex() + 1;
  RunRecorder rec(sim, ro);
  const MujocoWarningScope warnings;  // what this thread's stepping raises
  ProgressBar bar(fmt::format("fssim run {}", s.name), steps, opt.progress && stderrIsTerminal());

  std::string error;
  for (long k = sim.stepIndex(); k <= steps; ++k) {
    sim.updateDevices();
    rec.afterUpdate(sim, k == steps);
    if (k == steps) break;
    sim.integrate();
    if (sim.diverged()) {
      error = sim.error();
      break;
    }
    if ((k & 255) == 0) bar.update(k);
  }
  bar.finish();
  rec.finish(sim, error, warnings);
  RunResult r = rec.release();
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  Simulation sim(std::make_shared<const Scenario>(s));
  RunResult r = runSimulation(sim, opt);
  r.out_dir = opt.out_dir.empty() ? s.outputs.dir : opt.out_dir;
  if (opt.write_files) r.files = writeRunOutputs(s, r, r.out_dir);
  return r;
}

}  // namespace fssim
