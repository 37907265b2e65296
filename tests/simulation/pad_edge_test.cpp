// The contact bearing model's table is an infinite plane: a run whose base pad or link pad
// floats past the granite's 4 m x 4 m edge is flagged (summary physics_flags, stdout ** FLAGGED).
// Nominal geometry: base pad 0 at x_B + 0.10 m; joint 1 at x_B + 0.20 m, links 0.39 m long with
// their pad at mid-link, so with the arm straight along +x the pad of link D sits at
// x_B + 0.20 + 3 * 0.39 + 0.195 = x_B + 1.565 m.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::SizeIs;

RunResult runAt(const std::string& bearing, double x_B) {
  test::TempDir dir("pad_edge");
  const auto file = dir / "edge.yaml";
  test::writeText(file, "testbed: " + test::modelPath("fss_marsman_nominal.yaml").string() +
                            "\nbearing: " + bearing + "\nduration: 0.1\ninitial: {base: {x: " +
                            std::to_string(x_B) + "}}\n");
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  return runScenario(loadScenario(file), o);
}

TEST(PadEdgeWatch, ABasePadPastTheEdgeIsFlagged) {
  test::MujocoWarningGuard guard;
  const RunResult r = runAt("contact", 1.92);  // base pad 0 at x = 2.02 m
  ASSERT_TRUE(r.complete) << r.error;
  ASSERT_THAT(r.physics_flags, SizeIs(1));
  EXPECT_THAT(r.physics_flags[0], HasSubstr("base pad 0 left the 4 m x 4 m table at t = 0 s"));
  EXPECT_THAT(r.physics_flags[0], HasSubstr("centre at x 2.0200 m, y 0.0000 m"));
}

TEST(PadEdgeWatch, ALinkPadPastTheEdgeIsFlagged) {
  test::MujocoWarningGuard guard;
  const RunResult r = runAt("contact", 0.5);  // every base pad inside; link D's pad at 2.065 m
  ASSERT_TRUE(r.complete) << r.error;
  ASSERT_THAT(r.physics_flags, SizeIs(1));
  EXPECT_THAT(r.physics_flags[0], HasSubstr("the pad of link 'D' left the 4 m x 4 m table"));
  EXPECT_THAT(r.physics_flags[0], HasSubstr("centre at x 2.0650 m"));
}

TEST(PadEdgeWatch, PadsOnTheTableOrIdealBearingsAreNotFlagged) {
  test::MujocoWarningGuard guard;
  EXPECT_THAT(runAt("contact", 0.4).physics_flags, IsEmpty());  // link D's pad at 1.965 m
  EXPECT_THAT(runAt("ideal", 1.92).physics_flags, IsEmpty());   // no contact model to leave
}

}  // namespace
}  // namespace fssim
