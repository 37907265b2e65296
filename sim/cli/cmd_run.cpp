// `fssim run [SCENARIO.yaml] [-o DIR]`: runs a scenario (default: scenarios/default.yaml) and
// writes its outputs and renders.
#include <cstdio>

#include "cli/command.hpp"
#include "cli/run_outputs.hpp"
#include "fssim/simulation/output_estimate.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/util/progress.hpp"

namespace fssim::cli {
namespace {

struct RunArgs {
  std::string scenario;
  std::string out_dir;
  double max_duration = 0.0;
  bool no_render = false;
  bool allow_large = false;
};

std::function<int()> setupRun(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  app.add_option("scenario", a->scenario,
                 "scenario file (scenarios/*.yaml; default: scenarios/default.yaml)");
  app.add_option("-o,--output", a->out_dir, "output folder (default: out/<scenario name>)");
  app.add_option("--max-duration", a->max_duration,
                 "stop after this much simulated time [s] (shortened runs)")
      ->check(positiveNumber());
  app.add_flag("--no-render", a->no_render, "skip the scenario's render requests");
  app.add_flag("--allow-large-output", a->allow_large,
               "run even when the expected output files exceed 500 MB");
  return [a] {
    if (!a->out_dir.empty()) checkOutputFolder(a->out_dir, "-o");
    // Everything is validated, and the model compiled once, before anything runs or is written.
    const auto sim = Simulation::open(a->scenario.empty() ? defaultScenarioPath()
                                                          : std::filesystem::path(a->scenario));
    const Scenario& s = sim->scenario();
    for (const std::string& w : s.warnings)
      std::fprintf(stderr, "fssim run: warning: %s\n", w.c_str());
    RunOptions opt;
    opt.max_duration = a->max_duration;
    const OutputEstimate est = estimateOutputs(*sim, opt);
    std::fprintf(stderr, "fssim run: expected outputs: %s\n", describe(est).c_str());
    checkOutputSize(s, est, a->allow_large);
    RunResult r = runSimulation(*sim, opt);
    const std::filesystem::path dir =
        a->out_dir.empty() ? s.outputs.dir : std::filesystem::path(a->out_dir);
    writeRunAndRenders(*sim, r, dir, a->no_render ? std::vector<RenderRequest>{} : s.render,
                       stderrIsTerminal());
    const std::string text = formatSummary(s, r);
    std::fwrite(text.data(), 1, text.size(), stdout);
    if (!r.complete) {
      std::fprintf(stderr, "fssim run: error: %s (outputs kept, marked incomplete)\n",
                   r.error.c_str());
      return kFailure;
    }
    return kOk;
  };
}

const Registrar reg({"run", "run a scenario (default: scenarios/default.yaml)", 20, setupRun});

}  // namespace
}  // namespace fssim::cli
