// `fssim replay LOG -o OUT`: a log of a twin float (tests/replay/twin_log.hpp) replays (exit 0,
// the residual files and summary.json with provenance); a log the replay refuses (a host clock
// that jumps back, a missing folder) is exit 2 naming the file and record, and nothing is
// written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "replay/twin_log.hpp"
#include "support/paths.hpp"

namespace fssim::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(CmdReplay, ReplaysALogAndRefusesABadOneWritingNothing) {
  TempDir tmp("cmd_replay");
  TwinLogSpec spec;
  spec.duration = 1.0;
  lab::LabLog log = makeTwinLog(spec);
  lab::writeLabLog(tmp / "log", log);
  CliResult r = runFssim("replay " + (tmp / "log").string() + " -o " + (tmp / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("1.000 s replayed"));
  for (const char* f : {"residuals_vicon.csv", "residuals_joints.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(tmp / "out" / f)) << f;
  const auto j = nlohmann::json::parse(readText(tmp / "out/summary.json"));
  for (const char* k : {"fssim_version", "git_revision", "mujoco_version"})
    EXPECT_TRUE(j["provenance"].contains(k)) << k;
  EXPECT_EQ(j["residuals"]["q_B"]["all"]["max_abs"].get<double>(), 0.0);

  // The host clock steps back one second at record 100 (of about 160).
  ASSERT_GT(log.records.size(), 150u);
  for (std::size_t i = 100; i < log.records.size(); ++i) log.records[i].t_ns -= 1'000'000'000;
  lab::writeLabLog(tmp / "back", log);
  const std::pair<fs::path, std::string> bad[] = {
      {tmp / "back", "datagrams.csv:102: key 'record 100'"}, {tmp / "missing", "missing"}};
  for (const auto& [dir, message] : bad) {
    r = runFssim("replay " + dir.string() + " -o " + (tmp / "refused").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(message));
    EXPECT_FALSE(fs::exists(tmp / "refused")) << dir;
  }
}

}  // namespace
}  // namespace fssim::test
