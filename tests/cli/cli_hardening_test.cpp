// Bad input on the command line and in scenarios that once crashed, exited 1, or wrote files
// before exiting 2; and a run's outputs replaced as a whole.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "fssim/util/atomic_file.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

int fileCount(const fs::path& dir) {
  if (!fs::exists(dir)) return 0;
  int n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file() ? 1 : 0;
  (void)dir;
  return n;
}

// timestep 1e-9 asked std::vector to reserve rows for 2e10 steps (std::bad_alloc, exit 1).
TEST(CliHardening, ATinyTimestepIsRefusedAtLoad) {
  test::TempDir dir("h_dt");
  const auto file = dir / "dt.yaml";
  test::writeText(file, "testbed: models/fss_marsman_nominal.yaml\ntimestep: 1e-9\nduration: 20\n");
  const test::CliResult r =
      test::runFssim("run '" + file.string() + "' -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dt.yaml:3: key 'duration'"));
  EXPECT_THAT(r.output, HasSubstr("more than the 100000000 a run may take"));
  EXPECT_THAT(r.output, Not(HasSubstr("bad_alloc")));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A run recording more rows than a run may keep names outputs.state_every.
TEST(CliHardening, TooManyStateRowsNameStateEvery) {
  test::TempDir dir("h_rows");
  const auto file = dir / "rows.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\ntimestep: 1e-5\nduration: 100\n"
                  "outputs: {state_every: 1}\n");
  const test::CliResult r =
      test::runFssim("run '" + file.string() + "' -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("rows.yaml:4: key 'outputs.state_every'"));
  EXPECT_THAT(r.output, HasSubstr("raise outputs.state_every to at least 6"));
}

// NaN and inf were accepted and gave JSON full of nulls; errors read "command line:0: key".
TEST(CliHardening, DynamicsRefusesNonFiniteAndNamesTheFlag) {
  for (const char* v : {"nan,0,0,0", "0,inf,0,0", "0,0,-inf,0", "1;2"}) {
    const test::CliResult r =
        test::runFssim(std::string("dynamics models/fss_marsman_nominal.yaml --q '") + v + "'");
    EXPECT_EQ(r.exit_code, 2) << v << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("error: --q: '")) << v;
    EXPECT_THAT(r.output, Not(HasSubstr("command line"))) << v;
    EXPECT_THAT(r.output, Not(HasSubstr("null"))) << v;
  }
  // Finite but beyond any state: the report was all nulls (inf - inf), exit 0.
  for (const char* flags : {"--q 1e308,0,0,0", "--qdot 0,0,-1e300,0", "--base 1e200,0,0"}) {
    const test::CliResult big =
        test::runFssim(std::string("dynamics models/fss_marsman_nominal.yaml ") + flags);
    EXPECT_EQ(big.exit_code, 2) << flags << ": " << big.output;
    EXPECT_THAT(big.output, HasSubstr("beyond +-1e+06")) << flags;
    EXPECT_THAT(big.output, Not(HasSubstr("null"))) << flags;
  }
  const test::CliResult r = test::runFssim("dynamics models/fss_marsman_nominal.yaml --qdot '1;2'");
  EXPECT_THAT(r.output, HasSubstr("error: --qdot: '1;2' is not a number"));
}

// -o naming an existing file: the run simulated, then failed creating the folder (exit 1).
TEST(CliHardening, OutputThatIsAFileIsRefusedBeforeTheRun) {
  test::TempDir dir("h_ofile");
  const auto file = dir / "taken";
  test::writeText(file, "keep\n");
  for (const std::string cmd : {"run scenarios/joint_B.yaml --max-duration 0.1 --no-render",
                                "compare scenarios/joint_B.yaml --max-duration 0.1 --no-plots",
                                "render scenarios/joint_B.yaml --still 0.1"}) {
    const test::CliResult r = test::runFssim(cmd + " -o '" + file.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("-o: '" + file.string() + "' is an existing file")) << cmd;
    EXPECT_EQ(test::readText(file), "keep\n");
  }
  const test::CliResult d =
      test::runFssim("dynamics models/fss_marsman_nominal.yaml -o '" + dir.path().string() + "'");
  EXPECT_EQ(d.exit_code, 2) << d.output;
  EXPECT_THAT(d.output, HasSubstr("is an existing folder, not a file"));
}

// -o in a folder that cannot be made (/proc, a virtual file system): the run simulated, then
// failed creating the folder (exit 1). Refused before the run now, and nothing is left behind.
TEST(CliHardening, OutputThatCannotBeMadeIsRefusedBeforeTheRun) {
  const std::string out = "/proc/fssim_cannot_make/run";
  for (const std::string cmd : {"run scenarios/joint_B.yaml --max-duration 0.1 --no-render",
                                "compare scenarios/joint_B.yaml --max-duration 0.1 --no-plots"}) {
    const test::CliResult r = test::runFssim(cmd + " -o " + out);
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr("-o: '/proc/fssim_cannot_make/run' cannot be made ('/proc/fssim_cannot_make': ")) << cmd;
    EXPECT_THAT(r.output, Not(HasSubstr("simulated"))) << cmd;
  }
  // A folder that can be made is not left behind by the check.
  test::TempDir dir("h_omake");
  EXPECT_EQ(outputFolderProblem(dir / "a" / "b"), "");
  EXPECT_FALSE(std::filesystem::exists(dir / "a"));
  // A bare file name's folder (its parent_path() is empty) is the current one.
  EXPECT_EQ(outputFolderProblem(""), "");
  const test::CliResult m = test::runFssim("model models/fss_marsman_nominal.yaml -o '" +
                                           (dir / "m.xml").string() + "'");
  EXPECT_EQ(m.exit_code, 0) << m.output;
}

// A bare file name for -o (no folder part) writes in the current folder: the folder check took
// its parent "" for a folder that is not writable (a new user's finding).
TEST(CliHardening, OutputFileWithoutAFolderIsWrittenInTheCurrentFolder) {
  test::TempDir dir("h_obare");
  const std::string models = std::string(FSSIM_SOURCE_DIR) + "/models/fss_marsman_nominal.yaml";
  const std::string cmd = "cd '" + dir.path().string() + "' && '" + FSSIM_BINARY + "' model '" +
                          models + "' -o nom.xml 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir / "nom.xml"));
}

TEST(CliHardening, AMistypedCommandGetsASuggestion) {
  const test::CliResult r = test::runFssim("rnu scenarios/joint_B.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("unknown command 'rnu' (did you mean 'run'?)"));
  EXPECT_THAT(r.output, HasSubstr("commands: model,"));
}

// `-o,--output` on every command that writes (render and reactionless had --out only).
TEST(CliHardening, EveryWritingCommandTakesOutput) {
  for (const char* cmd : {"run", "compare", "render", "reactionless", "dynamics", "model"}) {
    const test::CliResult r = test::runFssim(std::string(cmd) + " --help");
    EXPECT_THAT(r.output, HasSubstr("--output")) << cmd;
  }
}

// A scenario name with invalid UTF-8 wrote the CSVs, then failed on the JSON (exit 1).
TEST(CliHardening, InvalidUtf8NameIsRefusedAtLoad) {
  test::TempDir dir("h_utf8");
  const auto file = dir / "u.yaml";
  test::writeText(file, "name: bad\xff\ntestbed: models/fss_marsman_nominal.yaml\nduration: 1\n");
  test::writeText(dir / "v.yaml", std::string("name: bad\xc3\x28name\ntestbed: "
                                              "models/fss_marsman_nominal.yaml\nduration: 1\n"));
  for (const char* f : {"u.yaml", "v.yaml"}) {
    const test::CliResult r =
        test::runFssim("run '" + (dir / f).string() + "' -o '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << f << ": " << r.output;
    EXPECT_THAT(r.output, HasSubstr(std::string(f) + ":1: key 'name': a scenario name must be "
                                                     "valid UTF-8"));
    EXPECT_EQ(fileCount(dir / "out"), 0);
  }
}

// In a reused folder the old summary.json (complete: true) and a CSV this run does not write
// stayed beside the new run's files.
TEST(CliHardening, AReusedFolderHoldsOnlyTheNewRunsSet) {
  test::TempDir dir("h_reuse");
  const auto out = dir / "out";
  const test::CliResult first =
      test::runFssim("run scenarios/joint_B.yaml --max-duration 0.2 -o '" + out.string() + "'");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  ASSERT_TRUE(fs::exists(out / "telemetry.csv"));
  const auto file = dir / "nocsv.yaml";
  test::writeText(file,
                  "name: nocsv\ntestbed: models/fss_marsman_nominal.yaml\nduration: 0.1\n"
                  "outputs: {telemetry: false, captures: false}\n");
  const test::CliResult second =
      test::runFssim("run '" + file.string() + "' -o '" + out.string() + "'");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_FALSE(fs::exists(out / "telemetry.csv"));
  EXPECT_FALSE(fs::exists(out / "captures.csv"));
  EXPECT_THAT(test::readText(out / "summary.json"), HasSubstr("\"scenario\": \"nocsv\""));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_THAT(e.path().filename().string(), Not(HasSubstr(".tmp."))) << e.path();
}

// Two stills 0.4 ms apart got one file name: the second overwrote the first, "wrote" twice.
TEST(CliHardening, StillsWithOneFileNameAreRefused) {
  test::TempDir dir("h_still");
  const test::CliResult r = test::runFssim(
      "render scenarios/joint_B.yaml --still 0.1 --still 0.1004 -o '" + dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("give the same still file"));
  EXPECT_EQ(fileCount(dir.path()), 0);
  const auto file = dir / "st.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 1\nrender:\n"
                  "  - {kind: still, times: [0.5, 0.5002], camera: top}\n");
  const test::CliResult s =
      test::runFssim("run '" + file.string() + "' -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_THAT(s.output, HasSubstr("st.yaml:4: key 'times'"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A joint driven at 1e7 deg/s ended past its 90 deg travel with limit_stops 0, unremarked.
TEST(CliHardening, AJointPastItsTravelFlagsTheRun) {
  test::TempDir dir("h_flag");
  const auto file = dir / "fast.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 2\ncommands:\n"
                  "  - {type: step, link: B, start: 0, end: 1.5, velocity_deg_s: 1e7}\n");
  const test::CliResult r =
      test::runFssim("run '" + file.string() + "' --no-render -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("** FLAGGED: link 'B' at q = 90."));
  EXPECT_THAT(r.output, HasSubstr("links[1].limit_stops 0"));
  const std::string json = test::readText(dir / "out" / "summary.json");
  EXPECT_THAT(json, HasSubstr("\"flagged\": true"));
  EXPECT_THAT(json, HasSubstr("past its upper travel 90 deg"));
  EXPECT_THAT(json, HasSubstr("\"mujoco_warnings\": {"));
  EXPECT_THAT(json, HasSubstr("\"git_revision\""));
}

// MuJoCo's own warnings once went to stdout ("WARNING: ...") and into MUJOCO_LOG.TXT in the
// working folder. A 1e8-kg link makes the contact model blow up in a few steps: MuJoCo warns
// (bad QPOS), fssim counts it into summary.json, stops the run as diverged (exit 1, outputs kept
// and marked incomplete) and MuJoCo itself prints and writes nothing.
TEST(CliHardening, AMujocoWarningIsCountedInTheSummaryNotPrinted) {
  test::TempDir dir("h_mjwarn");
  const auto file = dir / "heavy.yaml";
  test::writeText(file,
                  "testbed:\n  file: models/fss_marsman_nominal.yaml\n"
                  "  overrides: {link_types: {marsman: {mass: 1e8}}}\n"
                  "duration: 2\nbearing: contact\ncommands:\n"
                  "  - {type: step, link: B, start: 0, end: 1.5, velocity_deg_s: 80}\n");
  const fs::path log = test::sourceDir() / "MUJOCO_LOG.TXT";
  const bool log_before = fs::exists(log);
  const test::CliResult r =
      test::runFssim("run '" + file.string() + "' --no-render -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("diverged at t = "));
  EXPECT_THAT(r.output, HasSubstr("** FLAGGED: MuJoCo warned 1 time; first: Nan, Inf or huge"));
  EXPECT_THAT(r.output, Not(HasSubstr("WARNING:")));
  if (!log_before) {
    EXPECT_FALSE(fs::exists(log)) << "MuJoCo wrote " << log;
  }
  const auto json = nlohmann::json::parse(test::readText(dir / "out" / "summary.json"));
  EXPECT_EQ(json["mujoco_warnings"]["count"], 1);
  EXPECT_THAT(json["mujoco_warnings"]["first"].get<std::string>(),
              HasSubstr("The simulation is unstable"));
  EXPECT_EQ(json["flagged"], true);
  EXPECT_EQ(json["complete"], false);
}

}  // namespace
}  // namespace fssim
