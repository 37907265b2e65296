// The contact bearing model's table is an infinite plane: a run whose base pad or link pad
// floats past the granite's 4 m x 4 m edge is flagged (summary physics_flags, stdout ** FLAGGED).
// Nominal geometry: base pad 0 at x_B + 0.10 m, pads 1 and 2 at x_B - 0.05 m; joint 1 at x_B + 0.20 m, links 0.39 m long with
// their pad at mid-link, so with the arm straight along +x the pad of link D sits at
// x_B + 0.20 + 3 * 0.39 + 0.195 = x_B + 1.565 m.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;
using ::testing::SizeIs;

RunResult runYaml(const std::string& body) {
  test::TempDir dir("pad_edge");
  const auto file = dir / "edge.yaml";
  test::writeText(file,
                  "testbed: " + test::modelPath("fss_marsman_nominal.yaml").string() + "\n" + body);
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  return runScenario(loadScenario(file), o);
}

RunResult runAt(const std::string& bearing, double x_B) {
  return runYaml("bearing: " + bearing + "\nduration: 0.1\ninitial: {base: {x: " +
                 std::to_string(x_B) + "}}\n");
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

// Mid-run: the base turned round (yaw 180 deg, the arm towards -x) at x = 1.85 m on a table
// tilted by 2 mrad towards +x slides downhill at a = g sin(tilt) from rest; base pads 1 and 2,
// now at x = 1.90 m, reach the edge after d = 0.10 m, at t* = sqrt(2 d / a) = 3.19 s. The flag
// gives that time (rows every step; the tilt's acceleration is tested to 1 % elsewhere).
TEST(PadEdgeWatch, APadThatSlidesOffMidRunIsFlaggedWhenItCrosses) {
  test::MujocoWarningGuard guard;
  const RunResult r = runYaml(
      "bearing: contact\nduration: 5\ninitial: {base: {x: 1.85, yaw_deg: 180}}\n"
      "devices: {table_tilt: {angle_urad: 2000, direction_deg: 0}}\n");
  ASSERT_TRUE(r.complete) << r.error;
  ASSERT_THAT(r.physics_flags, SizeIs(1));
  EXPECT_THAT(r.physics_flags[0], HasSubstr("base pad 1 left the 4 m x 4 m table at t = "));
  const std::size_t at = r.physics_flags[0].find("at t = ");
  ASSERT_NE(at, std::string::npos);
  const double t = std::stod(r.physics_flags[0].substr(at + 7));
  const double g = 9.80665, tilt = 2e-3, d = 0.10;  // [m/s^2] (the testbed's), [rad], [m]
  const double t_star = std::sqrt(2.0 * d / (g * std::sin(tilt)));
  constexpr double kRelTol = 0.01;  // the tilt's acceleration is modelled to 1 %
  EXPECT_NEAR(t, t_star, kRelTol * t_star);
}

TEST(PadEdgeWatch, PadsOnTheTableOrIdealBearingsAreNotFlagged) {
  test::MujocoWarningGuard guard;
  EXPECT_THAT(runAt("contact", 0.4).physics_flags, IsEmpty());  // link D's pad at 1.965 m
  EXPECT_THAT(runAt("ideal", 1.92).physics_flags, IsEmpty());   // no contact model to leave
}

}  // namespace
}  // namespace fssim
