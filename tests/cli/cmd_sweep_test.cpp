// `fssim sweep`: bad paths refused before anything runs; the same table byte for byte with 1
// and 2 local workers and on Slurm; an interrupted sweep resumes with only the missing cases;
// `rerun --case N` reproduces a case; a failing case is marked and the command exits 1.
// Tests named *Slurm* need a cluster (scripts/test.sh starts one: scripts/slurm-ci.sh) and
// skip without one.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <thread>

#include "support/paths.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

// Six cases: base mass x per-case seeds, with summary, compare, derived and ratio metrics.
const char* kSweep = R"(name: cli
case_seed: per_case
parameters:
  - {name: base_mass, path: testbed.base.mass, grid: {from: 6, to: 60, count: 3, scale: log}}
  - {name: izz, path: 'testbed.base.inertia[2]', values: [0.22, 0.3]}
metrics:
  - {name: mass_ratio, derived: mass_ratio}
  - {name: drift_yaw, summary: base.drift.yaw, abs: true}
  - {name: analytic_err, compare: predictions.analytic.max_pos}
  - {name: error, derived: fixed_base_error}
  - {name: error_per_ratio, ratio: [error, mass_ratio]}
figures:
  - {name: error, x: mass_ratio, y: error, series: izz, log: [x, y]}
thresholds:
  - {name: small, metric: error, along: base_mass, report: mass_ratio, levels: [0.1]}
)";

// `fssim sweep ARGS...`, each argument quoted for the shell.
test::CliResult sweep(const std::vector<std::string>& args) {
  std::string cmd = "sweep";
  for (const auto& a : args) {
    cmd += " '";
    cmd += a;
    cmd += "'";
  }
  return test::runFssim(cmd);
}

long records(const fs::path& dir) {
  long n = 0;
  if (!fs::exists(dir / "cases")) return 0;
  for (const auto& e : fs::recursive_directory_iterator(dir / "cases"))
    if (e.path().extension() == ".json") ++n;
  return n;
}

bool slurmUp() {
  FILE* p = popen("sinfo -h -o %t 2>/dev/null", "r");
  if (!p) return false;
  char buf[256] = {};
  const std::size_t n = fread(buf, 1, sizeof buf - 1, p);
  pclose(p);
  const std::string s(buf, n);
  return s.find("idle") != std::string::npos || s.find("mix") != std::string::npos ||
         s.find("alloc") != std::string::npos;
}

// Without a cluster the Slurm tests skip, saying how to get one; when scripts/test.sh started
// one (FSSIM_SLURM_REQUIRED=1, scripts/slurm-ci.sh) a cluster that does not answer is a failure.
#define SKIP_WITHOUT_SLURM()                                                                 \
  if (!slurmUp()) {                                                                          \
    if (std::getenv("FSSIM_SLURM_REQUIRED"))                                                 \
      FAIL() << "FSSIM_SLURM_REQUIRED is set (scripts/test.sh started a cluster) but sinfo " \
                "shows no usable node";                                                      \
    GTEST_SKIP() << "SLURM TEST SKIPPED: no Slurm cluster answers sinfo; scripts/test.sh "   \
                    "starts one as root (scripts/slurm-ci.sh), or run scripts/slurm-up.sh "  \
                    "and export SLURM_CONF=/tmp/fssim-slurm/slurm.conf";                     \
  }

TEST(FssimSweep, UnknownPathIsRefusedBeforeAnythingRuns) {
  const sweep::test::SweepFiles f("cli_sweep_path");
  fssim::test::writeText(f.file(),
                         "scenario: scenario.yaml\nparameters:\n"
                         "  - {name: m, path: testbed.base.mass, values: [12, 13]}\n"
                         "  - name: tilt\n    path: scenario.devices.table_tlt.angle_urad\n"
                         "    values: [0.01]\n");
  const fs::path out = f.dir() / "out";
  const auto r = sweep({f.file(), "-o", out});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sweep.yaml:5: key 'parameters[1].path': unknown parameter path "
                                  "'scenario.devices.table_tlt.angle_urad'"));
  EXPECT_THAT(r.output, HasSubstr("did you mean 'table_tilt'"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(FssimSweep, OneAndTwoWorkersGiveTheSameTableAndRerunReproducesACase) {
  const sweep::test::SweepFiles f("cli_sweep_workers");
  fssim::test::writeText(f.file(), std::string("scenario: scenario.yaml\n") + kSweep);
  const fs::path a = f.dir() / "a", b = f.dir() / "b";
  const auto r1 = sweep({f.file(), "--workers", "1", "-o", a});
  ASSERT_EQ(r1.exit_code, 0) << r1.output;
  EXPECT_THAT(r1.output, HasSubstr("6 case(s): 6 ok"));
  EXPECT_THAT(r1.output, HasSubstr("threshold small: error = 0.1 along base_mass: mass_ratio"));
  const auto r2 = sweep({f.file(), "--workers", "2", "-o", b});
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_THAT(r2.output, HasSubstr("local engine, 2 worker(s): ran 6 case(s)"));
  for (const char* t : {"results.csv", "results.jsonl", "thresholds.csv"})
    EXPECT_EQ(test::readText(a / t), test::readText(b / t)) << t;
  EXPECT_TRUE(fs::exists(a / "figures" / "error.png"));
  // Every metric was had: no empty cell in the table.
  EXPECT_THAT(test::readText(a / "results.csv"), Not(HasSubstr(",,")));

  const fs::path rr = f.dir() / "rerun";
  const auto r3 = sweep({"rerun", f.file(), "--case", "4", "-d", a, "-o", rr});
  EXPECT_EQ(r3.exit_code, 0) << r3.output;
  EXPECT_THAT(r3.output, HasSubstr("identical to the record"));
  EXPECT_EQ(test::readText(rr / "case.json"), test::readText(a / "cases/000/000004.json"));
  EXPECT_TRUE(fs::exists(rr / "summary.json"));
  EXPECT_TRUE(fs::exists(rr / "compare" / "compare.json"));
  // Records and the manifest say which fssim made them; a record of another build with the same
  // numbers is still reproduced (provenance is not part of the comparison).
  EXPECT_THAT(test::readText(a / "sweep.json"), HasSubstr("\"git_revision\""));
  // (Another build writes its own, valid checksum: FNV-1a 64 over the compact JSON of every
  // other key, as docs/SWEEPS.md states; recomputed here from that statement.)
  const fs::path record = a / "cases/000/000004.json";
  auto other = nlohmann::ordered_json::parse(test::readText(record));
  ASSERT_TRUE(other.contains("provenance"));
  other["provenance"]["git_revision"] = "another-build";
  other.erase("checksum");
  uint64_t h = 14695981039346656037ull;
  for (const unsigned char ch : other.dump()) h = (h ^ ch) * 1099511628211ull;
  other["checksum"] = fmt::format("fnv1a64:{:016x}", h);
  fssim::test::writeText(record, other.dump(2) + "\n");
  const auto r4 = sweep({"rerun", f.file(), "--case", "4", "-d", a, "-o", f.dir() / "rerun2"});
  EXPECT_EQ(r4.exit_code, 0) << r4.output;
  EXPECT_THAT(r4.output, HasSubstr("identical to the record"));
}

TEST(FssimSweep, FailingCaseIsMarkedAndTheSweepExitsOne) {
  const sweep::test::SweepFiles f("cli_sweep_fail");
  fssim::test::writeText(f.file(),
                         "scenario: scenario.yaml\nparameters:\n"
                         "  - {name: m, path: testbed.base.mass, values: [12, -1, 13]}\n"
                         "metrics:\n  - {name: r, derived: mass_ratio}\n");
  const fs::path out = f.dir() / "out";
  const auto r = sweep({f.file(), "-o", out});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("3 case(s): 2 ok, 1 failed"));
  EXPECT_THAT(r.output, HasSubstr("1 of 3 case(s) not ok"));
  const std::string csv = test::readText(out / "results.csv");
  EXPECT_THAT(csv, HasSubstr("\n1,failed,3,-1,,\"m = -1 (testbed.base.mass): must be "
                             "positive, got -1\"\n"));
  EXPECT_THAT(csv, HasSubstr("\n2,ok,3,13,"));
}

TEST(FssimSweep, DivergingCaseIsMarkedWithItsReason) {
  // Nearly massless links driven hard, free base, Euler: stable at 1 ms, not at 50 ms.
  const sweep::test::SweepFiles f("cli_sweep_diverge", R"(testbed:
  file: models/fss_marsman_nominal.yaml
  overrides:
    link_types: {marsman: {mass: 0.001, inertia: [1.0e-9, 1.0e-9, 1.0e-9], armature: 0}}
bearing: free
integrator: Euler
duration: 2
devices: {servo: ideal}
commands:
  - {type: step, link: A, start: 0, duration: 1.5, velocity_deg_s: 80}
)");
  fssim::test::writeText(f.file(),
                         "scenario: scenario.yaml\nparameters:\n"
                         "  - {name: dt, path: scenario.timestep, values: [0.001, 0.05]}\n"
                         "metrics:\n  - {name: t, summary: t_end}\n");
  const fs::path out = f.dir() / "out";
  const auto r = sweep({f.file(), "-o", out});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("2 case(s): 1 ok, 1 diverged"));
  const std::string csv = fssim::test::readText(out / "results.csv");
  EXPECT_THAT(csv, HasSubstr("\n0,ok,0,0.001,2,\n"));
  EXPECT_THAT(csv, HasSubstr("\n1,diverged,0,0.05,"));
  EXPECT_THAT(csv, HasSubstr("MuJoCo warning"));
}

// Starts `fssim ARGS` in its own process group, returns its pid.
pid_t startFssim(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    setpgid(0, 0);
    if (chdir(test::sourceDir().c_str()) != 0) _exit(127);
    freopen("/dev/null", "w", stdout);
    freopen("/dev/null", "w", stderr);
    std::vector<char*> argv = {const_cast<char*>(FSSIM_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(FSSIM_BINARY, argv.data());
    _exit(127);
  }
  setpgid(pid, pid);
  return pid;
}

TEST(FssimSweep, InterruptedSweepResumesWithOnlyTheMissingCases) {
  // 24 cases of a 3 s full-device run (tens of ms each): long enough to stop mid-way.
  std::string scenario = sweep::test::kShortScenario;
  scenario.replace(scenario.find("duration: 0.5"), 13, "duration: 3.0");
  scenario.replace(scenario.find("devices: {servo: ideal}"), 23, "devices: {servo: emulated}");
  const sweep::test::SweepFiles f("cli_sweep_resume", scenario);
  fssim::test::writeText(f.file(),
                         "scenario: scenario.yaml\ncase_seed: per_case\nparameters:\n"
                         "  - {name: m, path: testbed.base.mass, grid: {from: 10, to: 33, "
                         "count: 24}}\nmetrics:\n  - {name: yaw, summary: base.drift.yaw}\n");
  const fs::path out = f.dir() / "out";
  const pid_t pid = startFssim({"sweep", f.file().string(), "--workers", "1", "-o", out.string()});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (records(out) < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  kill(-pid, SIGKILL);  // the driver and its worker, as a dying node would
  int status = 0;
  waitpid(pid, &status, 0);
  const long before = records(out);
  ASSERT_GE(before, 3);
  ASSERT_LT(before, 24) << "the sweep finished before it could be stopped";
  std::map<fs::path, fs::file_time_type> stamps;
  for (const auto& e : fs::recursive_directory_iterator(out / "cases"))
    if (e.path().extension() == ".json") stamps[e.path()] = fs::last_write_time(e.path());

  const auto r = sweep({f.file(), "--workers", "2", "-o", out});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(fmt::format("ran {} case(s)", 24 - before)));
  EXPECT_THAT(r.output, HasSubstr(fmt::format("{} had records", before)));
  for (const auto& [p, t] : stamps) EXPECT_EQ(fs::last_write_time(p), t) << p << " was redone";
  // The same table as an uninterrupted sweep.
  const fs::path whole = f.dir() / "whole";
  ASSERT_EQ(sweep({f.file(), "-o", whole}).exit_code, 0);
  EXPECT_EQ(test::readText(out / "results.csv"), test::readText(whole / "results.csv"));
}

TEST(FssimSweepSlurm, SlurmGivesTheSameTableAsLocal) {
  SKIP_WITHOUT_SLURM();
  const sweep::test::SweepFiles f("cli_sweep_slurm");
  fssim::test::writeText(f.file(), std::string("scenario: scenario.yaml\n") + kSweep);
  const fs::path local = f.dir() / "local", slurm = f.dir() / "slurm";
  ASSERT_EQ(sweep({f.file(), "-o", local}).exit_code, 0);
  const auto r = sweep({f.file(), "--engine", "slurm", "-o", slurm});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("submitted job"));
  for (const char* t : {"results.csv", "results.jsonl", "thresholds.csv"})
    EXPECT_EQ(test::readText(local / t), test::readText(slurm / t)) << t;

  // --no-wait returns the job id; collect --wait gathers the same table.
  const fs::path later = f.dir() / "later";
  const auto s =
      sweep({f.file(), "--engine", "slurm", "--no-wait", "--cases-per-task", "2", "-o", later});
  ASSERT_EQ(s.exit_code, 0) << s.output;
  EXPECT_THAT(s.output, HasSubstr("3 task(s) of up to 2 case(s)"));
  EXPECT_THAT(s.output, HasSubstr("collect with: fssim sweep collect"));
  const auto c = sweep({"collect", later, "--wait"});
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_EQ(test::readText(local / "results.csv"), test::readText(later / "results.csv"));
}

}  // namespace
}  // namespace fssim
