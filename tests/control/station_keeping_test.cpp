// Base station keeping (fssim/control/station_keeping.hpp) run through MuJoCo, the firmware,
// the servo emulation and the streamed motion capture: the shipped maneuver (each joint 20 deg
// out and back at 3 deg/s peak) keeps the true base within the 5 mm and 0.5 deg while
// the same maneuver without the loop moves it far more; the default maneuver, which the
// actuators cannot absorb, reports its saturations; the loop's own divergence check stops a
// run it cannot hold, and bad `station_keeping:` maps are InputErrors at their key.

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

// Issue 17 acceptance bounds for station keeping.
constexpr double kMaxBaseShift = 5e-3;              // [m]
constexpr double kMaxBaseYaw = 0.5 * M_PI / 180.0;  // [rad]
// Without the loop the same maneuver moves the base at least this many times as far.
constexpr double kFreeFactor = 10.0;

struct Excursion {
  double shift = 0.0, yaw = 0.0;  // max over the rows of |p - p(0)| [m], |yaw - yaw(0)| [rad]
};

Excursion excursion(const StateSamples& st) {
  const auto x = st.series("base_x"), y = st.series("base_y"), a = st.series("base_yaw");
  Excursion e;
  for (std::size_t k = 0; k < x.size(); ++k) {
    e.shift = std::max(e.shift, std::hypot(x[k] - x[0], y[k] - y[0]));
    e.yaw = std::max(e.yaw, std::abs(std::remainder(a[k] - a[0], 2 * M_PI)));
  }
  return e;
}

TEST(StationKeeping, HoldsTheBaseWithinTheBoundWhileEachJointMoves) {
  test::MujocoWarningGuard guard;
  const Scenario s = editedScenario("station_keeping");
  const RunResult on = runInMemory(s);
  ASSERT_TRUE(on.complete) << on.error;
  const ControllerReport& sk = loopReport(on, "station_keeping");
  const Excursion e = excursion(on.state);
  std::printf(
      "station keeping: base shift max %.3g m, yaw max %.3g deg (true state, every "
      "step: %.3g m, %.3g deg); propellant %.4g kg; wheel peak %.4g rad/s\n",
      e.shift, e.yaw * 180 / M_PI, figure(sk, "position_error_true_max_m"),
      figure(sk, "yaw_error_true_max_rad") * 180 / M_PI, on.control.propellant_used,
      on.control.wheel_stats.peak_speed);
  EXPECT_LT(figure(sk, "position_error_true_max_m"), kMaxBaseShift);
  EXPECT_LT(figure(sk, "yaw_error_true_max_rad"), kMaxBaseYaw);
  EXPECT_LT(e.shift, kMaxBaseShift);
  EXPECT_LT(e.yaw, kMaxBaseYaw);
  // Within the actuators' reach: no saturation, no gated feedback, gas left.
  EXPECT_EQ(figure(sk, "allocation_saturated_ticks"), 0.0);
  EXPECT_EQ(figure(sk, "feedback_gated_ticks"), 0.0);
  EXPECT_LT(on.control.wheel_stats.peak_speed, on.control.wheel_params.speed_limit);
  EXPECT_GT(on.control.propellant_used, 0.0);
  EXPECT_LT(on.control.propellant_used, on.control.thruster_params.propellant);
  EXPECT_LT(on.control.exhausted_at, 0.0);

  // The same maneuver, loop off (thrusters closed, wheel idle).
  const RunResult off =
      runInMemory(editedScenario("station_keeping", [](YAML::Node& r) { r.remove("control"); }));
  ASSERT_TRUE(off.complete) << off.error;
  const Excursion f = excursion(off.state);
  std::printf("same maneuver free: base shift max %.3g m, yaw max %.3g deg\n", f.shift,
              f.yaw * 180 / M_PI);
  EXPECT_GT(f.shift, kFreeFactor * e.shift);
  EXPECT_GT(f.yaw, kFreeFactor * e.yaw);
  EXPECT_EQ(off.control.propellant_used, 0.0);
}

TEST(StationKeeping, TheDefaultManeuverSaturatesTheActuatorsAndSaysSo) {
  test::MujocoWarningGuard guard;
  const RunResult r = runInMemory(editedScenario("station_keeping_default"));
  ASSERT_TRUE(r.complete) << r.error;
  const ControllerReport& sk = loopReport(r, "station_keeping");
  EXPECT_GT(figure(sk, "allocation_saturated_ticks"), 0.0);
  EXPECT_GT(figure(sk, "feedback_gated_ticks"), 0.0);
  EXPECT_EQ(sk.notes.size(), 2u);
  // The authority that bounds it: two 0.15 N thrusters per direction; 4 x 0.16 m x 0.15 N
  // of thruster torque plus the wheel's 0.1 N m.
  EXPECT_NEAR(figure(sk, "force_authority_N"), 0.3, 1e-6);
  EXPECT_NEAR(figure(sk, "torque_authority_Nm"), 0.096 + 0.1, 1e-6);
  nlohmann::json j;
  addToSummary(r.control, j);
  EXPECT_TRUE(j.contains("control")) << j.dump();
  EXPECT_TRUE(j.contains("base_actuators")) << j.dump();
  EXPECT_NE(summaryText(r.control).find("could not give"), std::string::npos);
}

TEST(StationKeeping, ALoopThatCannotHoldStopsTheRunMarkedIncomplete) {
  test::MujocoWarningGuard guard;
  // The default maneuver moves the base ~0.1 m: an abort bound of 1 cm is crossed.
  const RunResult r = runInMemory(editedScenario("station_keeping_default", [](YAML::Node& n) {
    n["control"]["station_keeping"]["abort_error"] = 0.01;
  }));
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.error.find("diverged"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("station keeping"), std::string::npos) << r.error;
  EXPECT_LT(r.t_end, 40.0);
}

std::string refusal(const std::function<void(YAML::Node&)>& edit,
                    const std::string& name = "station_keeping") {
  try {
    const Scenario s = editedScenario(name, edit);
    runInMemory(s, 0.01);  // loops built when the simulation opens
  } catch (const InputError& e) {
    return std::string(e.key()) + " | " + e.what();
  }
  return "";
}

TEST(StationKeeping, BadMapsAreInputErrorsAtTheirKey) {
  // Gains the sampled loop cannot take.
  std::string e = refusal([](YAML::Node& n) { n["control"]["station_keeping"]["bandwidth"] = 20; });
  EXPECT_NE(e.find("control.station_keeping.bandwidth"), std::string::npos) << e;
  EXPECT_NE(e.find("unstable"), std::string::npos) << e;
  // A sensor that is not fitted: no motion capture stream, or one without the base marker.
  e = refusal([](YAML::Node& n) { n["control"].remove("mocap"); });
  EXPECT_NE(e.find("no motion-capture stream is fitted"), std::string::npos) << e;
  e = refusal([](YAML::Node& n) { n["control"]["mocap"]["markers"] = YAML::Load("[D]"); });
  EXPECT_NE(e.find("does not track 'base'"), std::string::npos) << e;
  // An actuator that is not fitted.
  e = refusal([](YAML::Node& n) { n["testbed"] = "models/fss_marsman_nominal.yaml"; });
  EXPECT_NE(e.find("fits none"), std::string::npos) << e;
  // A typo, a rate that is no whole number of steps.
  e = refusal([](YAML::Node& n) { n["control"]["station_keeping"]["bandwith"] = 1; });
  EXPECT_NE(e.find("did you mean"), std::string::npos) << e;
  e = refusal([](YAML::Node& n) { n["control"]["station_keeping"]["rate_hz"] = 7.3; });
  EXPECT_NE(e.find("whole number"), std::string::npos) << e;
}

}  // namespace
}  // namespace fssim::control
