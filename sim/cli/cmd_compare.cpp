// `fssim compare SCENARIO.yaml [-o DIR] [--baseline FILE] [--write-baseline FILE]`: analytic vs
// simulated base drift (docs/COMPARE.md).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "cli/command.hpp"
#include "fssim/compare/baseline.hpp"
#include "fssim/compare/comparison.hpp"
#include "fssim/compare/ghost_video.hpp"
#include "fssim/compare/report.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::cli {
namespace {

struct CompareArgs {
  std::string scenario;
  std::string out_dir;
  std::string baseline;
  std::string write_baseline;
  double max_duration = 0.0;
  bool no_plots = false;
  bool video = false;
  std::string ghost = "analytic";
};

std::function<int()> setupCompare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  app.add_option("scenario", a->scenario, "scenario file (scenarios/*.yaml)")->required();
  app.add_option("-o,--output", a->out_dir,
                 "folder for compare.json, compare.csv and the plots (default: the scenario's "
                 "outputs.dir/compare)");
  app.add_option("--baseline", a->baseline,
                 "regression mode: check against this baseline file; exit 1 when a quantity "
                 "regressed");
  app.add_option("--write-baseline", a->write_baseline, "write the baseline of this run to FILE");
  app.add_option("--max-duration", a->max_duration,
                 "stop the run after this much simulated time [s] (shortened runs)")
      ->check(CLI::PositiveNumber);
  app.add_flag("--no-plots", a->no_plots, "do not run gnuplot");
  app.add_flag("--video", a->video,
               "also render compare_ghost.mp4: the run with the predicted base as a ghost");
  app.add_option("--ghost", a->ghost, "prediction drawn as the ghost (with --video)")
      ->check(CLI::IsMember({"analytic", "frozen", "informed"}));
  return [a] {
    // The scenario checked against its compiled model before anything runs.
    Simulation sim(std::make_shared<const Scenario>(loadScenario(a->scenario)));
    const Scenario& s = sim.scenario();
    // A bad baseline file is bad input: found before anything runs.
    std::optional<compare::Baseline> base;
    if (!a->baseline.empty()) {
      base = compare::readBaseline(a->baseline);
      // The check runs the run the baseline was made from.
      if (a->max_duration > 0 && base->max_duration != a->max_duration)
        throw InputError(
            a->baseline, 0, "max_duration",
            fmt::format("the baseline is for a run of {} (0: full), not --max-duration {}",
                        base->max_duration, a->max_duration));
      if (a->max_duration == 0) a->max_duration = base->max_duration;
    }

    if (a->video && a->ghost == "informed" && !s.devices.hasDisturbances())
      throw InputError(a->scenario, 0, "devices",
                       "--ghost informed needs bearing/table disturbances in the scenario");
    const RunResult r = compare::runForComparison(sim, a->max_duration, isatty(STDERR_FILENO) != 0);
    const compare::Comparison c = compare::compareRun(s, r);
    const std::filesystem::path dir =
        a->out_dir.empty() ? s.outputs.dir / "compare" : std::filesystem::path(a->out_dir);
    const compare::WrittenOutputs w = compare::writeComparison(c, dir, !a->no_plots);
    if (a->video) {
      compare::GhostVideoOptions vo;
      vo.prediction = a->ghost;
      vo.progress = isatty(STDERR_FILENO) != 0;
      const RenderResult rr = compare::renderGhostVideo(sim.model(), s, r, c, dir, vo);
      if (!rr.notice.empty()) std::fprintf(stderr, "fssim compare: %s\n", rr.notice.c_str());
    }
    std::fputs(compare::formatTable(c).c_str(), stdout);
    for (const auto& n : w.notices) std::fprintf(stderr, "fssim compare: %s\n", n.c_str());
    std::fprintf(stdout, "  wrote %s\n", dir.string().c_str());
    int rc = kOk;
    if (!r.complete) {
      std::fprintf(stderr, "fssim compare: the run stopped early: %s\n", r.error.c_str());
      rc = kFailure;
    }
    if (!a->write_baseline.empty()) {
      compare::writeBaseline(c, a->write_baseline, a->max_duration);
      std::fprintf(stdout, "  wrote baseline %s (%zu quantities)\n", a->write_baseline.c_str(),
                   compare::quantities(c).size());
    }
    if (base) {
      const compare::BaselineCheck chk = compare::checkBaseline(c, base->quantities);
      if (chk.ok()) {
        std::fprintf(stdout, "  baseline %s: %d quantities within tolerance\n", a->baseline.c_str(),
                     chk.checked);
      } else {
        std::fprintf(stdout, "  baseline %s: %zu regression(s):\n", a->baseline.c_str(),
                     chk.regressions.size());
        for (const auto& reg : chk.regressions)
          std::fprintf(stdout, "    REGRESSED %s\n", reg.message.c_str());
        rc = kFailure;
      }
    }
    return rc;
  };
}

const Registrar reg({"compare", "compare the analytic base drift with the simulated one", 40,
                     setupCompare});

}  // namespace
}  // namespace fssim::cli
