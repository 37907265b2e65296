// `fssim reactionless SCENARIO.yaml [-o DIR] [--no-naive] [--no-render]`: plans the scenario's
// `reactionless:` goal, runs it through the device emulation, runs the naive move of the same
// end configuration, and reports both (stdout summary, reactionless.json).

#include <fmt/format.h>

#include <cstdio>

#include "cli/command.hpp"
#include "cli/run_outputs.hpp"
#include "fssim/reactionless/maneuver.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/progress.hpp"

namespace fssim::cli {
namespace {

struct ReactionlessArgs {
  std::string scenario;
  std::string out_dir;
  bool no_naive = false;
  bool no_render = false;
  bool no_files = false;
};

std::function<int()> setupReactionless(CLI::App& app) {
  auto a = std::make_shared<ReactionlessArgs>();
  app.add_option("scenario", a->scenario, "scenario with a reactionless: goal")->required();
  app.add_option("-o,--out", a->out_dir, "output folder (default: the scenario's outputs.dir)");
  app.add_flag("--no-naive", a->no_naive, "skip the naive comparison run");
  app.add_flag("--no-render", a->no_render, "skip the scenario's render requests");
  app.add_flag("--no-files", a->no_files, "write nothing, print the summary only");
  return [a] {
    reactionless::ManeuverScenario ms = reactionless::loadManeuverScenario(a->scenario);
    const std::filesystem::path dir = a->out_dir.empty() ? ms.scenario.outputs.dir.parent_path()
                                                         : std::filesystem::path(a->out_dir);
    const bool files = !a->no_files, render = !a->no_render && !a->no_files;
    // One simulation (one compiled model) per run, its renders included.
    const auto run = [&](const Scenario& s, const std::filesystem::path& out) {
      Simulation sim(std::make_shared<const Scenario>(s));
      RunResult r = runSimulation(sim);
      if (files)
        writeRunAndRenders(sim, r, out, render ? s.render : std::vector<RenderRequest>{},
                           stderrIsTerminal());
      return r;
    };
    const RunResult r = run(ms.scenario, dir / "reactionless");
    if (!r.complete) {
      std::fprintf(stderr, "fssim reactionless: run stopped at %.3f s: %s\n", r.t_end,
                   r.error.c_str());
      return kFailure;
    }
    const reactionless::MoveMetrics rl = reactionless::measureRun(ms.scenario, r.state, ms.plan);
    reactionless::MoveMetrics nv;
    const bool naive = ms.spec.naive && !a->no_naive;
    if (naive) {
      const RunResult rn = run(ms.naive, dir / "naive");
      if (!rn.complete) {
        std::fprintf(stderr, "fssim reactionless: naive run stopped at %.3f s: %s\n", rn.t_end,
                     rn.error.c_str());
        return kFailure;
      }
      nv = reactionless::measureRun(ms.naive, rn.state, ms.naive_plan);
    }
    std::fputs(reactionless::formatManeuverSummary(ms, rl, naive ? &nv : nullptr).c_str(), stdout);
    if (!a->no_files) {
      const auto json_path = dir / "reactionless.json";
      writeFileAtomic(json_path, reactionless::maneuverJson(ms, rl, naive ? &nv : nullptr));
      std::printf("wrote %s\n", json_path.string().c_str());
    }
    return kOk;
  };
}

const Registrar reg{{"reactionless",
                     "plan and run a reactionless maneuver, beside the naive move of the same goal",
                     70, setupReactionless}};

}  // namespace
}  // namespace fssim::cli
