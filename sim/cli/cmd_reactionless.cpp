// `fssim reactionless SCENARIO.yaml [-o DIR] [--no-naive] [--no-render]`: plans the scenario's
// `reactionless:` goal, runs it through the device emulation, runs the naive move of the same
// end configuration, and reports both (stdout summary, reactionless.json).

#include <fmt/format.h>

#include <cstdio>

#include "cli/command.hpp"
#include "fssim/jobs/reactionless_job.hpp"
#include "fssim/sections/builtin_sections.hpp"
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
  app.add_option("-o,--output,--out", a->out_dir,
                 "output folder (default: the scenario's outputs.dir)");
  app.add_flag("--no-naive", a->no_naive, "skip the naive comparison run");
  app.add_flag("--no-render", a->no_render, "skip the scenario's render requests");
  app.add_flag("--no-files", a->no_files, "write nothing, print the summary only");
  return [a] {
    if (!a->out_dir.empty()) checkOutputFolder(a->out_dir, "-o");
    jobs::ReactionlessJob job;
    job.scenario = std::make_shared<const Scenario>(loadScenario(a->scenario));
    job.naive = !a->no_naive;
    job.write_files = !a->no_files;
    job.dir = a->out_dir;
    job.render = !a->no_render && !a->no_files;
    job.progress = stderrIsTerminal();
    const jobs::ReactionlessResult res = jobs::runReactionless(job);
    if (const RunResult* r = res.stoppedRun()) {
      std::fprintf(stderr, "fssim reactionless: %s stopped at %.3f s: %s\n",
                   r == &res.run ? "run" : "naive run", r->t_end, r->error.c_str());
      return kFailure;
    }
    std::fputs(res.summary().c_str(), stdout);
    if (job.write_files)
      std::printf("wrote %s\n", jobs::writeReactionlessReport(res).string().c_str());
    return kOk;
  };
}

const Registrar reg{{"reactionless",
                     "plan and run a reactionless maneuver, beside the naive move of the same goal",
                     70, setupReactionless}};

}  // namespace
}  // namespace fssim::cli
