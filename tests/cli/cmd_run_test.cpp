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

}  // namespace
}  // namespace fssim
