// `fssim run`: bad input exits 2 naming file, line and key, and writes nothing; a run prints
// its summary and writes its files.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

TEST(FssimRun, BadInputExitsWithTwoAndWritesNothing) {
  test::TempDir dir("cli_bad");
  const auto file = dir / "bad.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 2\n"
                  "commands:\n  - {type: step, link: Z, start: 0, end: 1, velocity: 1}\n");
  const auto out = dir / "out";
  const test::CliResult r = test::runFssim("run '" + file.string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("bad.yaml:4: key 'commands[0].link': no link 'Z'"));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(FssimRun, RunsAScenarioAndPrintsTheSummary) {
  test::TempDir dir("cli_ok");
  const test::CliResult r = test::runFssim("run scenarios/joint_B.yaml --max-duration 1 -o '" +
                                           dir.path().string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  for (const char* s :
       {"base drift", "end effector D", "peak torque", "momentum", "wall time", "real-time factor"})
    EXPECT_THAT(r.output, HasSubstr(s));
  for (const char* f : {"state.csv", "telemetry.csv", "captures.csv", "summary.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / f)) << f;
}

// One compiled model per run: the run and its renders (the default scenario renders a still).
TEST(FssimRun, CompilesTheModelOnceForTheRunAndItsRenders) {
  test::TempDir dir("cli_once");
  const test::CliResult r = test::runFssim(
      "run scenarios/default.yaml --max-duration 20 -o '" + dir.path().string() + "'",
      "FSSIM_STATS=1");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "top_t20.000.png")) << r.output;
  EXPECT_THAT(r.output, HasSubstr("fssim: 1 model compilation(s)"));
  // The same for a reactionless scenario, whose section is planned at load.
  const test::CliResult rl = test::runFssim(
      "run scenarios/reactionless_travel.yaml --no-render -o '" + (dir / "rl").string() + "'",
      "FSSIM_STATS=1");
  EXPECT_EQ(rl.exit_code, 0) << rl.output;
  EXPECT_THAT(rl.output, HasSubstr("fssim: 1 model compilation(s)"));
}

// A second run into the same folder drew its stills at other times: the first run's stills
// stayed beside them as if they were of it (a new user's finding). Other files stay.
TEST(FssimRun, ASecondRunIntoAFolderRemovesTheFirstRunsOtherStills) {
  test::TempDir dir("cli_stale");
  const std::string tb = (test::sourceDir() / "models" / "fss_marsman_nominal.yaml").string();
  const auto scenario = [&](const char* times) {
    test::writeText(dir / "s.yaml", "name: s\ntestbed: " + tb +
                                        "\nduration: 0.3\nrender: [{kind: still, name: a, "
                                        "camera: top, width: 64, height: 48, times: " +
                                        times + "}]\n");
  };
  const std::string out = (dir / "out").string();
  scenario("[0.1, 0.2]");
  ASSERT_EQ(test::runFssim("run '" + (dir / "s.yaml").string() + "' -o '" + out + "'").exit_code,
            0);
  test::writeText(dir / "out" / "a_t9.notes.png", "not a still of this run\n");
  scenario("[0.2, 0.3]");
  ASSERT_EQ(test::runFssim("run '" + (dir / "s.yaml").string() + "' -o '" + out + "'").exit_code,
            0);
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "a_t0.100.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "a_t0.200.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "a_t0.300.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "a_t9.notes.png"));
}

// Every output of every shipped scenario is byte for byte what it was before the step API
// (baselines/output_hashes.txt; summary.json without its provenance block).
TEST(FssimRun, ShippedScenarioOutputsAreUnchanged) {
  const std::string cmd = "cd '" + test::sourceDir().string() +
                          "' && scripts/output-hashes.sh --check '" + std::string(FSSIM_BINARY) +
                          "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  EXPECT_EQ(pclose(p), 0) << out;
  EXPECT_THAT(out, HasSubstr("output hashes: all"));
}

}  // namespace
}  // namespace fssim
