// The base-attitude task through the arm's redundancy alone (issue 27): with
// control.end_effector.base_yaw the four joints track the end effector's two coordinates and
// hold the base yaw, no thruster or wheel fitted; without it the same line turns the base by
// tens of degrees (momentum conservation).

#include <gtest/gtest.h>

#include <cmath>

#include "control/control_test_util.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::control {
namespace {

using test::editedScenario;
using test::figure;
using test::loopReport;
using test::runInMemory;

constexpr double kYawHeld = 0.1 * M_PI / 180.0;  // [rad] issue 27's bound
constexpr double kEeMax = 2e-3;                   // [m]
constexpr double kFreeYawMin = 5.0 * M_PI / 180;  // [rad] the base turns without the task
constexpr double kLineDuration = 20.0;            // [s] the shipped 0.2 m line

Scenario yawScenario(bool hold) {
  return editedScenario("ee_tracking", [&](YAML::Node& n) {
    YAML::Node e = n["control"]["end_effector"];
    e["line"]["duration"] = kLineDuration;
    e["settle"] = 1.0;
    if (hold) e["base_yaw"] = YAML::Load("{gain: 1.0}");
  });
}

TEST(BaseAttitudeTask, TheArmsRedundancyHoldsTheBaseYawWhileTheEndEffectorTracksALine) {
  test::MujocoWarningGuard guard;
  const Scenario s = yawScenario(true);
  ASSERT_FALSE(s.testbed.base.actuators.thrusters.fitted());
  ASSERT_FALSE(s.testbed.base.actuators.wheel.fitted);
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  const ControllerReport& ee = loopReport(r, "end_effector");
  const RunResult rf = runInMemory(yawScenario(false));
  ASSERT_TRUE(rf.complete) << rf.error;
  const ControllerReport& free = loopReport(rf, "end_effector");
  std::printf("base yaw task: base yaw max %.3g deg (free: %.3g deg); ee error %.3g mm true, "
              "%.3g mm mocap\n",
              figure(ee, "base_rotation_max_rad") * 180 / M_PI,
              figure(free, "base_rotation_max_rad") * 180 / M_PI,
              figure(ee, "error_true_max_m") * 1e3, figure(ee, "error_mocap_max_m") * 1e3);
  EXPECT_NEAR(figure(ee, "line_length_m"), 0.2, 1e-12);
  EXPECT_LT(figure(ee, "base_rotation_max_rad"), kYawHeld);
  EXPECT_LT(figure(ee, "error_true_max_m"), kEeMax);
  EXPECT_GT(figure(free, "base_rotation_max_rad"), kFreeYawMin);
}

}  // namespace
}  // namespace fssim::control
