// `fssim sweep SWEEP.yaml [-o DIR] [--engine local|slurm] [--workers N] [--no-wait]`,
// `fssim sweep collect DIR`, `fssim sweep rerun SWEEP.yaml --case N`: many variants of one
// scenario (docs/SWEEPS.md). `fssim sweep run-case` (hidden) is the worker / Slurm task side.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>

#include "cli/command.hpp"
#include "cli/run_outputs.hpp"
#include "fssim/compare/comparison.hpp"
#include "fssim/compare/report.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/case_builder.hpp"
#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/engine.hpp"
#include "fssim/sweep/figures.hpp"
#include "fssim/sweep/metrics.hpp"
#include "fssim/sweep/slurm_engine.hpp"
#include "fssim/sweep/spec.hpp"
#include "fssim/sweep/sweep_dir.hpp"
#include "fssim/sweep/table.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/progress.hpp"

namespace fssim::cli {
namespace {

namespace fs = std::filesystem;
using namespace fssim::sweep;

struct SweepArgs {
  std::string sweep, out, engine = "local";
  int workers = 0;
  long cases_per_task = 0;
  bool no_wait = false, no_figures = false, no_render = false;
  std::string dir;  // collect, run-case
  bool wait = false;
  long case_index = -1;     // rerun
  bool from_stdin = false;  // run-case
  std::string cases, task_file;
  long task = -1;
};

fs::path defaultDir(const SweepSpec& s) { return fs::path("out") / "sweeps" / s.name; }

// A sweep file, its scenario and every parameter and metric path, checked before anything runs.
struct Loaded {
  SweepSpec spec;
  std::unique_ptr<CaseBuilder> builder;
};
Loaded load(const fs::path& file) {
  Loaded l{loadSweep(file), nullptr};
  l.builder = std::make_unique<CaseBuilder>(l.spec);
  l.builder->validatePaths();
  // The metric paths against case 0 (its documents have what the cases' have, e.g. the
  // `informed` prediction of a disturbed case), or the base scenario when case 0 is refused.
  Scenario probe;
  try {
    probe = l.builder->caseScenario(0);
  } catch (const InputError&) {  // that case fails when it runs
    probe = l.builder->base();
  }
  validateMetrics(l.spec, probe);
  return l;
}

// The table, thresholds and figures from the records; the summary; exit 1 when a case is not ok.
int finish(const SweepSpec& spec, const SweepDir& dir, bool figures, const std::string& head) {
  const Table t = collectTable(spec, dir);
  const auto crossings = thresholdCrossings(spec, t);
  const auto files = writeTables(spec, t, crossings, dir);
  const FigureOutputs fo = writeFigures(spec, t, dir.figuresDir(), figures);
  std::string o = fmt::format("fssim sweep {}: {}\n", spec.name, head);
  o += resultsSummary(spec, t, crossings);
  o += "  wrote";
  for (const auto& f : files) o += fmt::format(" {}", f.string());
  if (!fo.files.empty())
    o += fmt::format(", {} figure(s) in {}", fo.files.size(), dir.figuresDir().string());
  o += "\n";
  std::fwrite(o.data(), 1, o.size(), stdout);
  for (const auto& n : fo.notices) std::fprintf(stderr, "fssim sweep: %s\n", n.c_str());
  if (t.bad() > 0) {
    std::fprintf(stderr, "fssim sweep: %ld of %zu case(s) not ok (see %s)\n", t.bad(),
                 t.rows.size(), (dir.root() / "results.csv").c_str());
    return kFailure;
  }
  return kOk;
}

int runSweep(const SweepArgs& a) {
  Loaded l = load(a.sweep);
  const SweepSpec& spec = l.spec;
  const SweepDir dir(a.out.empty() ? defaultDir(spec) : fs::path(a.out));
  const DirLock lock(dir.root());
  dir.claim(spec, *l.builder);
  const std::vector<long> pending = dir.pending(spec.cases());
  const long before = spec.cases() - static_cast<long>(pending.size());
  const auto t0 = std::chrono::steady_clock::now();
  const auto seconds = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  std::string head;
  if (a.engine == "local") {
    LocalOptions lo;
    lo.workers = a.workers;
    const EngineRun run = runLocal(spec, *l.builder, dir, pending, lo);
    if (run.interrupted) {
      std::fprintf(stderr,
                   "fssim sweep: interrupted: %ld of %ld case(s) have records; run the same "
                   "command to resume\n",
                   dir.countFinished(pending) + before, spec.cases());
      return kFailure;
    }
    head = fmt::format(
        "local engine, {} worker(s): ran {} case(s) in {:.1f} s{}, {} had records", run.workers,
        run.ran, seconds(),
        run.ran ? fmt::format(" ({:.3g} s/case/worker)", seconds() * run.workers / run.ran) : "",
        before);
  } else {
    for (const std::string& id : slurmJobs(dir))
      if (slurmJobActive(id))
        throw std::runtime_error(fmt::format(
            "job {} of this folder is still queued or running: wait for it (fssim sweep "
            "collect {} --wait) or cancel it (scancel {})",
            id, dir.root().string(), id));
    if (!pending.empty()) {
      SlurmOptions so;
      so.cases_per_task = a.cases_per_task;
      so.max_running = a.workers;
      const SlurmJob job = submitSlurm(spec, dir, pending, so);
      std::printf("fssim sweep %s: submitted job %s: %ld task(s) of up to %ld case(s) (%s)\n",
                  spec.name.c_str(), job.id.c_str(), job.tasks, job.cases_per_task,
                  job.script.c_str());
      if (a.no_wait) {
        std::printf("  collect with: fssim sweep collect %s [--wait]\n", dir.root().c_str());
        std::fflush(stdout);
        return kOk;
      }
      std::fflush(stdout);
      for (const auto& n : followSlurm(spec, dir, job, pending, true))
        std::fprintf(stderr, "fssim sweep: %s\n", n.c_str());
    }
    head = fmt::format(
        "slurm engine: {} case(s) in {:.1f} s (submission to collection), {} had "
        "records",
        pending.size(), seconds(), before);
  }
  return finish(spec, dir, !a.no_figures, head);
}

int collect(const SweepArgs& a) {
  const SweepDir dir(a.dir);
  const Manifest m = dir.manifest();
  Loaded l = load(m.sweep_file);
  dir.checkInputs(l.spec, *l.builder);
  std::vector<long> all(static_cast<std::size_t>(l.spec.cases()));
  for (long i = 0; i < l.spec.cases(); ++i) all[static_cast<std::size_t>(i)] = i;
  std::string head = "collected";
  for (const std::string& id : slurmJobs(dir)) {
    bool active = false;
    try {
      active = slurmJobActive(id);
    } catch (const std::runtime_error& e) {  // no Slurm here: what the folder holds
      std::fprintf(stderr, "fssim sweep: cannot ask Slurm about job %s (%s)\n", id.c_str(),
                   e.what());
    }
    if (!active) continue;
    if (!a.wait) {
      head = fmt::format("job {} still queued or running: {} of {} case(s) have records so far", id,
                         dir.countFinished(all), l.spec.cases());
      continue;
    }
    SlurmJob job;
    job.id = id;
    for (const auto& n : followSlurm(l.spec, dir, job, dir.pending(l.spec.cases()), true))
      std::fprintf(stderr, "fssim sweep: %s\n", n.c_str());
  }
  return finish(l.spec, dir, !a.no_figures, head);
}

int rerun(const SweepArgs& a) {
  Loaded l = load(a.sweep);
  const SweepSpec& spec = l.spec;
  if (a.case_index < 0 || a.case_index >= spec.cases())
    throw InputError("--case", 0, "",
                     fmt::format("case {} does not exist: the sweep has cases 0..{}", a.case_index,
                                 spec.cases() - 1));
  const SweepDir dir(a.dir.empty() ? defaultDir(spec) : fs::path(a.dir));
  const fs::path out =
      a.out.empty() ? dir.root() / "rerun" / fmt::format("{:06d}", a.case_index) : fs::path(a.out);
  CaseOutputs keep;
  const CaseRecord r = runCase(spec, *l.builder, a.case_index, &keep);
  const std::string json = caseJson(spec, r);
  writeFileAtomic(out / "case.json", json);
  if (keep.sim) {  // as `fssim run` writes it, renders on the case's own compiled model
    const Scenario& s = keep.sim->scenario();
    writeRunAndRenders(*keep.sim, keep.run, out,
                       a.no_render ? std::vector<RenderRequest>{} : s.render, stderrIsTerminal());
    if (spec.needsCompare())
      compare::writeComparison(compare::compareRun(s, keep.run), out / "compare", !a.no_figures);
  }
  std::printf("fssim sweep rerun %s case %ld: %s%s\n", spec.name.c_str(), a.case_index,
              r.status.c_str(), r.reason.empty() ? "" : (" (" + r.reason + ")").c_str());
  for (std::size_t k = 0; k < spec.metrics.size(); ++k)
    std::printf("  %-24s %s\n", spec.metrics[k].name.c_str(),
                fmt::format("{}", r.metrics[k]).c_str());
  if (keep.sim)
    for (const std::string& n : keep.run.notices) std::printf("  note: %s\n", n.c_str());
  std::printf("  wrote %s\n", out.c_str());
  int rc = r.ok() ? kOk : kFailure;
  if (dir.finished(a.case_index)) {
    const bool same = sameCase(readFile(dir.caseFile(a.case_index)), json);  // any build
    std::printf("  %s the record %s\n", same ? "identical to" : "DIFFERS from",
                dir.caseFile(a.case_index).c_str());
    if (!same) rc = kFailure;
  }
  return rc;
}

int runCases(const SweepArgs& a) {
  const SweepDir dir(a.dir);
  const Manifest m = dir.manifest();
  const SweepSpec spec = loadSweep(m.sweep_file);
  const CaseBuilder b(spec);
  dir.checkInputs(spec, b);
  if (a.from_stdin) {
    std::printf("ready\n");
    std::fflush(stdout);
    std::string line;
    while (std::getline(std::cin, line)) {
      const long i = std::stol(line);
      runWorkerCases(spec, b, dir, {i}, [](long c, const std::string& status) {
        std::printf("done %ld %s\n", c, status.c_str());
        std::fflush(stdout);
      });
    }
    return kOk;
  }
  const auto done = [](long c, const std::string& status) {
    std::printf("case %ld: %s\n", c, status.c_str());
    std::fflush(stdout);
  };
  if (a.task_file.empty())
    runWorkerCases(spec, b, dir, parseCaseRanges(a.cases), done);
  else
    runSlurmTask(spec, b, dir, a.task_file, a.task, done);
  return kOk;
}

std::function<int()> setupSweep(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  app.require_subcommand(0, 1);
  app.add_option("sweep", a->sweep, "sweep file (docs/SWEEPS.md)");
  app.add_option("-o,--output", a->out, "sweep folder (default: out/sweeps/<name>)");
  app.add_option("--engine", a->engine, "local (worker processes) or slurm (a job array)")
      ->check(CLI::IsMember({"local", "slurm"}));
  app.add_option("--workers", a->workers,
                 "local: worker processes (default: one per CPU); slurm: at most N array tasks "
                 "at once (default: no limit)")
      ->check(positiveNumber());
  app.add_option("--cases-per-task", a->cases_per_task,
                 "slurm: cases per array task (default: automatic, docs/SWEEPS.md)")
      ->check(positiveNumber());
  app.add_flag("--no-wait", a->no_wait,
               "slurm: submit, print the job id and return; `fssim sweep collect` gathers later");
  app.add_flag("--no-figures", a->no_figures, "do not run gnuplot");

  CLI::App* col = app.add_subcommand("collect", "build the table and figures of a sweep folder");
  col->add_option("dir", a->dir, "sweep folder")->required();
  col->add_flag("--wait", a->wait, "wait for the folder's Slurm job to finish first");
  col->add_flag("--no-figures", a->no_figures, "do not run gnuplot");

  CLI::App* re = app.add_subcommand("rerun", "run one case again, writing its run's files");
  re->add_option("sweep", a->sweep, "sweep file")->required();
  re->add_option("--case", a->case_index, "case number (0-based, as in results.csv)")->required();
  re->add_option("-o,--output", a->out, "folder for the run's files (default: DIR/rerun/NNNNNN)");
  re->add_option("-d,--dir", a->dir,
                 "sweep folder whose record is compared (default: out/sweeps/<name>)");
  re->add_flag("--no-figures", a->no_figures, "do not run gnuplot");
  re->add_flag("--no-render", a->no_render, "skip the case scenario's render requests");

  CLI::App* rc = app.add_subcommand("run-case", "worker side: run cases of a sweep folder");
  rc->group("");  // hidden
  rc->add_option("dir", a->dir, "sweep folder")->required();
  rc->add_flag("--stdin", a->from_stdin, "read case numbers from stdin, answer on stdout");
  rc->add_option("--cases", a->cases, "case numbers, e.g. 0-9,12");
  rc->add_option("--task-file", a->task_file, "tasks.txt of a Slurm submission");
  rc->add_option("--task", a->task, "task number in --task-file");

  return [a, col, re, rc] {
    if (col->parsed()) return collect(*a);
    if (re->parsed()) return rerun(*a);
    if (rc->parsed()) {
      if (!a->from_stdin && a->cases.empty() && (a->task_file.empty() || a->task < 0))
        throw InputError("run-case", 0, "", "give --stdin, --cases or --task-file with --task");
      return runCases(*a);
    }
    if (a->sweep.empty()) throw InputError("fssim sweep", 0, "", "give a sweep file");
    if (a->no_wait && a->engine != "slurm")
      throw InputError("--no-wait", 0, "", "--no-wait goes with --engine slurm");
    return runSweep(*a);
  };
}

const Registrar reg({"sweep", "run many variants of a scenario locally or on a Slurm cluster", 70,
                     setupSweep});

}  // namespace
}  // namespace fssim::cli
