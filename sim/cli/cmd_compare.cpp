// `fssim compare SCENARIO.yaml [-o DIR] [--baseline FILE] [--write-baseline FILE]`: analytic vs
// simulated base drift (docs/COMPARE.md).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <optional>

#include "cli/command.hpp"
#include "fssim/compare/baseline.hpp"
#include "fssim/jobs/compare_job.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/capture_spec.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"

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

// The baseline file asked for (read before anything runs: a bad one is bad input); a run
// shortened to the baseline's duration.
std::optional<compare::Baseline> readBaselineArg(CompareArgs& a) {
  if (a.baseline.empty()) return std::nullopt;
  compare::Baseline base = compare::readBaseline(a.baseline);
  // The check runs the run the baseline was made from.
  if (a.max_duration > 0 && base.max_duration != a.max_duration)
    throw InputError(
        a.baseline, 0, "max_duration",
        fmt::format("the baseline is for a run of {} (0: full), not --max-duration {}",
                    base.max_duration, a.max_duration));
  if (a.max_duration == 0) a.max_duration = base.max_duration;
  return base;
}

// Regression mode: the quantities against the baseline; false when one regressed.
bool checkAgainst(const compare::Comparison& c, const compare::Baseline& base,
                  const std::string& file) {
  const compare::BaselineCheck chk = compare::checkBaseline(c, base.quantities);
  if (chk.ok()) {
    std::fprintf(stdout, "  baseline %s: %d quantities within tolerance\n", file.c_str(),
                 chk.checked);
    return true;
  }
  std::fprintf(stdout, "  baseline %s: %zu regression(s):\n", file.c_str(),
               chk.regressions.size());
  for (const auto& reg : chk.regressions)
    std::fprintf(stdout, "    REGRESSED %s\n", reg.message.c_str());
  return false;
}

// Checks, runs and compares (jobs::runCompare); prints the table, writes the baseline asked
// for, checks against the one given.
int runCompare(CompareArgs& a) {
  if (!a.out_dir.empty()) checkOutputFolder(a.out_dir, "-o");
  if (!a.write_baseline.empty()) checkOutputFile(a.write_baseline, "--write-baseline");
  jobs::CompareJob job;
  job.scenario = std::make_shared<const Scenario>(loadScenario(a.scenario));
  const Scenario& s = *job.scenario;
  // The analytic side of a capture is not built (issue 28 item 3): after the latch the target
  // moves with the arm, which the servicer's drift propagator does not include.
  if (captureOf(s))
    throw InputError(s.file, YamlCtx::line(loadYamlFile(s.file)["capture"]), "capture",
                     "fssim compare does not model a capture yet: after the latch the target "
                     "moves with the arm, which the analytic drift leaves out (fssim run "
                     "simulates it)");
  const std::optional<compare::Baseline> base = readBaselineArg(a);
  if (a.video && a.ghost == "informed" && !s.devices.hasDisturbances())
    throw InputError(a.scenario, 0, "devices",
                     "--ghost informed needs bearing/table disturbances in the scenario");
  job.max_duration = a.max_duration;
  job.progress = isatty(STDERR_FILENO) != 0;
  job.dir = a.out_dir.empty() ? s.outputs.dir / "compare" : std::filesystem::path(a.out_dir);
  job.plots = !a.no_plots;
  if (a.video) {
    job.video.emplace();
    job.video->prediction = a.ghost;
    job.video->progress = job.progress;
  }
  const jobs::CompareResult res = jobs::runCompare(job);
  const compare::Comparison& c = res.comparison;
  if (!res.video.notice.empty())
    std::fprintf(stderr, "fssim compare: %s\n", res.video.notice.c_str());
  std::fputs(compare::formatTable(c).c_str(), stdout);
  for (const auto& n : res.written.notices) std::fprintf(stderr, "fssim compare: %s\n", n.c_str());
  std::fprintf(stdout, "  wrote %s\n", job.dir->string().c_str());
  int rc = kOk;
  if (!res.run.complete) {
    std::fprintf(stderr, "fssim compare: the run stopped early: %s\n", res.run.error.c_str());
    rc = kFailure;
  }
  if (!a.write_baseline.empty()) {
    compare::writeBaseline(c, a.write_baseline, a.max_duration);
    std::fprintf(stdout, "  wrote baseline %s (%zu quantities)\n", a.write_baseline.c_str(),
                 compare::quantities(c).size());
  }
  if (base && !checkAgainst(c, *base, a.baseline)) rc = kFailure;
  return rc;
}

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
      ->check(positiveNumber());
  app.add_flag("--no-plots", a->no_plots, "do not run gnuplot");
  app.add_flag("--video", a->video,
               "also render compare_ghost.mp4: the run with the predicted base as a ghost");
  app.add_option("--ghost", a->ghost, "prediction drawn as the ghost (with --video)")
      ->check(CLI::IsMember({"analytic", "frozen", "informed"}));
  return [a] { return runCompare(*a); };
}

const Registrar reg({"compare", "compare the analytic base drift with the simulated one", 40,
                     setupCompare});

}  // namespace
}  // namespace fssim::cli
