// `fssim reactionless`: runs the shipped maneuver and prints its summary; an unreachable goal
// exits 2 with the reason.
#include <gtest/gtest.h>

#include <string>

#include "reactionless/maneuver_yaml.hpp"
#include "support/paths.hpp"

namespace fssim::reactionless {
namespace {

using test::withManeuver;

TEST(ReactionlessCli, RunsAndRefuses) {
  const test::CliResult ok =
      test::runFssim("reactionless scenarios/reactionless_travel.yaml --no-files");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("base rotation max [rad]"), std::string::npos) << ok.output;
  test::TempDir tmp("rl_cli");
  YAML::Node root = withManeuver("{goal: {position: [2.5, 0.0]}}");
  test::writeText(tmp / "far.yaml", YAML::Dump(root));
  const test::CliResult bad = test::runFssim("reactionless '" + (tmp / "far.yaml").string() + "'");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_NE(bad.output.find("goal refused"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace fssim::reactionless
