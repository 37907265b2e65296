// Station keeping under a constant disturbance (issue 27): on contact bearings with a 50 urad
// table tilt and the arm still, the loop's integral action (integral_bandwidth, default
// 0.2 rad/s) estimates the tilt's force, so no steady offset is left. Under the PD alone the
// offset is F / (M omega^2) = 23.5 kg x 9.81 m/s^2 x 50e-6 / (23.5 kg x 1 /s^2) = 0.49 mm
// (measured 0.52 mm with integral_bandwidth: 0, the behaviour of main); with it 0.014 mm.

#include <gtest/gtest.h>

#include <cmath>

#include "control/control_test_util.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::control {
namespace {

constexpr double kSteadyOffset = 0.2e-3;  // [m] issue 27's bound
constexpr double kDuration = 30.0;        // [s]
constexpr double kSteadyFrom = 20.0;      // [s] the steady window's start

TEST(StationKeepingTilt, AConstantTiltLeavesNoSteadyOffsetOnContactBearings) {
  test::MujocoWarningGuard guard;
  const Scenario s = test::editedScenario("station_keeping", [](YAML::Node& n) {
    n["bearing"] = "contact";
    n["duration"] = kDuration;
    n.remove("commands");
    n.remove("render");
    n["devices"]["table_tilt"] = YAML::Load("{angle_urad: 50, direction_deg: 30}");
  });
  const RunResult r = test::runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  const auto t = r.state.series("t"), x = r.state.series("base_x"), y = r.state.series("base_y");
  double mx = 0.0, my = 0.0;
  int n = 0;
  for (std::size_t k = 0; k < t.size(); ++k) {
    if (t[k] < kSteadyFrom) continue;
    mx += x[k] - x[0];
    my += y[k] - y[0];
    ++n;
  }
  ASSERT_GT(n, 0);
  const double offset = std::hypot(mx / n, my / n);
  std::printf("station keeping, 50 urad tilt, contact bearings: steady offset %.3g mm\n",
              offset * 1e3);
  EXPECT_LT(offset, kSteadyOffset);
}

}  // namespace
}  // namespace fssim::control
