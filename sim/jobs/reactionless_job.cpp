#include "fssim/jobs/reactionless_job.hpp"

#include "fssim/jobs/run_outputs.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::jobs {

namespace {

// One run (one simulation, one compiled model), its files and renders when asked for.
RunResult runOne(const Scenario& s, const ReactionlessJob& job, const std::filesystem::path& out) {
  Simulation sim(std::make_shared<const Scenario>(s));
  RunResult r = runSimulation(sim);
  if (job.write_files)
    writeRunAndRenders(sim, r, out, job.render ? s.render : std::vector<RenderRequest>{},
                       job.progress);
  return r;
}

}  // namespace

const RunResult* ReactionlessResult::stoppedRun() const {
  if (!run.complete) return &run;
  if (with_naive && !naive_run.complete) return &naive_run;
  return nullptr;
}

const Scenario& ReactionlessResult::stoppedScenario() const {
  return !run.complete ? ms.scenario : ms.naive;
}

std::string ReactionlessResult::json() const {
  return reactionless::maneuverJson(ms, rl, with_naive ? &naive : nullptr);
}

std::string ReactionlessResult::summary() const {
  return reactionless::formatManeuverSummary(ms, rl, with_naive ? &naive : nullptr);
}

ReactionlessResult runReactionless(const ReactionlessJob& job) {
  ReactionlessResult res;
  res.ms = reactionless::maneuverScenario(*job.scenario);
  res.dir = job.dir.empty() ? res.ms.scenario.outputs.dir.parent_path() : job.dir;
  res.run = runOne(res.ms.scenario, job, res.dir / "reactionless");
  if (!res.run.complete) return res;
  res.rl = reactionless::measureRun(res.ms.scenario, res.run.state, res.ms.plan);
  res.with_naive = res.ms.spec.naive && job.naive;
  if (!res.with_naive) return res;
  res.naive_run = runOne(res.ms.naive, job, res.dir / "naive");
  if (!res.naive_run.complete) return res;
  res.naive = reactionless::measureRun(res.ms.naive, res.naive_run.state, res.ms.naive_plan);
  return res;
}

std::filesystem::path writeReactionlessReport(const ReactionlessResult& r) {
  const std::filesystem::path path = r.dir / "reactionless.json";
  writeFileAtomic(path, r.json());
  return path;
}

}  // namespace fssim::jobs
