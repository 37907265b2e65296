// The tracking loops run through MuJoCo and the device emulation: end-effector tracking of a
// 0.2 m straight line in 20 s with the base free (resolved rate through the planar generalized
// Jacobian, closed on the streamed motion capture), its error by the true state and by the
// motion capture with the base's motion beside it; joint tracking of the default maneuver on
// the 10 Hz telemetry with the emulated servos, within a bound and beside the open-loop run of
// the same plan; the reactionless planner's output under station keeping; bad maps refused.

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

// Issue 17 acceptance bounds for end-effector tracking [m].
constexpr double kEeMax = 2e-3;
constexpr double kEeRms = 1e-3;
// The motion-capture measure of the error carries the capture noise (0.5 mm per axis in the
// scenario): its maximum over the 2200 frames of the window is about 4 sigma of the noise
// alone, so it is held to the bound plus that noise allowance.
constexpr double kEeMocapMax = kEeMax + 1e-3;

TEST(EndEffectorTracking, FollowsTheLineWithTheBaseFree) {
  test::MujocoWarningGuard guard;
  const RunResult r = runInMemory(editedScenario("ee_tracking"));
  ASSERT_TRUE(r.complete) << r.error;
  const ControllerReport& ee = loopReport(r, "end_effector");
  std::printf(
      "ee tracking: true max %.3g m rms %.3g m; mocap max %.3g m rms %.3g m; base "
      "shift %.3g m, rotation %.3g deg\n",
      figure(ee, "error_true_max_m"), figure(ee, "error_true_rms_m"),
      figure(ee, "error_mocap_max_m"), figure(ee, "error_mocap_rms_m"),
      figure(ee, "base_shift_max_m"), figure(ee, "base_rotation_max_rad") * 180 / M_PI);
  EXPECT_NEAR(figure(ee, "line_length_m"), 0.2, 1e-15);
  EXPECT_EQ(figure(ee, "line_duration_s"), 20.0);
  EXPECT_LT(figure(ee, "error_true_max_m"), kEeMax);
  EXPECT_LT(figure(ee, "error_true_rms_m"), kEeRms);
  EXPECT_LT(figure(ee, "error_mocap_rms_m"), kEeRms);
  EXPECT_LT(figure(ee, "error_mocap_max_m"), kEeMocapMax);
  EXPECT_EQ(figure(ee, "speed_limited_ticks"), 0.0);
  // The base is free: it moves (momentum conservation), and by more than the error.
  EXPECT_GT(figure(ee, "base_shift_max_m"), 10 * kEeMax);
  EXPECT_GT(r.momentum_max_abs.head<3>().norm(), 0.0);
  // The end effector did travel the line: its true end point is the line's end.
  const auto ex = r.state.series("ee_ref_x"), ey = r.state.series("ee_ref_y");
  EXPECT_NEAR(std::hypot(ex.back() - ex.front(), ey.back() - ey.front()), 0.2, 1e-9);
}

// Joint tracking bounds (measured 0.070 deg max over the state rows, 0.668 deg for the
// open-loop plan: the drivers' lead, driver_feedforward.hpp, removes the Copley velocity
// loop's lag during the 30 deg/s moves; before it, 0.751 deg closed loop).
constexpr double kJointErrorMax = 0.15 * M_PI / 180.0;  // [rad], during the moves
constexpr double kJointErrorVsOpenLoop = 0.2;           // at most this x open loop
constexpr double kJointErrorEnd = 0.02 * M_PI / 180.0;  // [rad], at the end

TEST(JointTracking, ClosedOnTelemetryItTracksTheTrajectoryAsTightlyAsTheVelocityLoopAllows) {
  test::MujocoWarningGuard guard;
  const Scenario s = editedScenario("joint_tracking");
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  const Scenario open =
      editedScenario("joint_tracking", [](YAML::Node& n) { n.remove("control"); });
  const RunResult ro = runInMemory(open);
  ASSERT_TRUE(ro.complete) << ro.error;
  const double closed_err = test::jointErrorMax(s, r.state),
               open_err = test::jointErrorMax(open, ro.state);
  const ControllerReport& jt = loopReport(r, "joint_tracking");
  std::printf(
      "joint tracking: max error %.3g deg closed (loop's own figure %.3g deg), %.3g deg "
      "open loop\n",
      closed_err * 180 / M_PI, figure(jt, "error_true_max_rad") * 180 / M_PI,
      open_err * 180 / M_PI);
  EXPECT_LT(closed_err, kJointErrorMax);
  EXPECT_LT(closed_err, kJointErrorVsOpenLoop * open_err);
  EXPECT_LE(figure(jt, "error_true_max_rad"), closed_err + 1e-12);  // ticks are among the rows
  // What the loop saw on telemetry is what happened (a tick old, float32, encoder counts: the
  // telemetry is compared with the trajectory at its own, older time stamp).
  EXPECT_NEAR(figure(jt, "error_telemetry_max_rad"), figure(jt, "error_true_max_rad"),
              0.5 * figure(jt, "error_true_max_rad"));
  // At the end the trajectory is held.
  for (int i = 0; i < s.testbed.numJoints(); ++i) {
    const auto q = r.state.series("q_" + s.testbed.links[i].name);
    EXPECT_LT(std::abs(q.back() - s.q_initial[i] - s.plan.displacement(i, r.t_end)), kJointErrorEnd)
        << s.testbed.links[i].name;
  }
}

TEST(ReactionlessStationKeeping, ThePlannersManeuverUnderStationKeepingKeepsTheBaseStill) {
  test::MujocoWarningGuard guard;
  const RunResult r = runInMemory(editedScenario("reactionless_station_keeping"));
  ASSERT_TRUE(r.complete) << r.error;
  const ControllerReport& sk = loopReport(r, "station_keeping");
  EXPECT_LT(figure(sk, "position_error_true_max_m"), 1e-3);
  EXPECT_LT(figure(sk, "yaw_error_true_max_rad"), 1e-3);
  EXPECT_EQ(figure(sk, "allocation_saturated_ticks"), 0.0);
}

std::string refusal(const std::string& name, const std::function<void(YAML::Node&)>& edit) {
  try {
    runInMemory(editedScenario(name, edit), 0.01);
  } catch (const InputError& e) {
    return std::string(e.key()) + " | " + e.what();
  }
  return "";
}

TEST(Tracking, BadMapsAreInputErrorsAtTheirKey) {
  // The end effector's marker is not tracked by the motion capture.
  std::string e = refusal("ee_tracking", [](YAML::Node& n) {
    n["control"]["mocap"]["markers"] = YAML::Load("[base]");
  });
  EXPECT_NE(e.find("control.end_effector.sensor"), std::string::npos) << e;
  EXPECT_NE(e.find("does not track it"), std::string::npos) << e;
  // Gains that make the sampled loops unstable.
  e = refusal("ee_tracking", [](YAML::Node& n) { n["control"]["end_effector"]["gain"] = 12; });
  EXPECT_NE(e.find("unstable"), std::string::npos) << e;
  e = refusal("joint_tracking", [](YAML::Node& n) { n["control"]["joint_tracking"]["gain"] = 10; });
  EXPECT_NE(e.find("control.joint_tracking.gain"), std::string::npos) << e;
  // Not a leaf, a link commanded twice.
  e = refusal("ee_tracking", [](YAML::Node& n) { n["control"]["end_effector"]["link"] = "B"; });
  EXPECT_NE(e.find("not a leaf"), std::string::npos) << e;
  e = refusal("ee_tracking", [](YAML::Node& n) {
    n["commands"] = YAML::Load("[{type: move, link: A, start: 0.5, to_deg: 30, speed_deg_s: 30}]");
  });
  EXPECT_NE(e.find("commanded by the end-effector loop"), std::string::npos) << e;
  // A position target on a link joint tracking follows (the loop would override it unseen).
  e = refusal("joint_tracking", [](YAML::Node& n) {
    n["commands"].push_back(YAML::Load("{type: target, start: 15, position_deg: {A: 10}}"));
  });
  EXPECT_NE(e.find("commands | "), std::string::npos) << e;
  EXPECT_NE(e.find("tracked by control.joint_tracking"), std::string::npos) << e;
  // A speed limit below the plan's (30 deg/s moves): the clamped loop could only fall behind.
  e = refusal("joint_tracking", [](YAML::Node& n) {
    n["control"]["joint_tracking"]["max_speed_deg_s"] = 5;
  });
  EXPECT_NE(e.find("control.joint_tracking.max_speed_deg_s | "), std::string::npos) << e;
  EXPECT_NE(e.find("at up to 30 deg/s"), std::string::npos) << e;
  // A hold point the base starts beyond abort_error from: the loop would abort at once.
  e = refusal("station_keeping", [](YAML::Node& n) {
    n["control"]["station_keeping"]["hold"] = YAML::Load("{x: 5.0, y: 0}");
  });
  EXPECT_NE(e.find("control.station_keeping.hold | "), std::string::npos) << e;
  EXPECT_NE(e.find("abort at its first tick"), std::string::npos) << e;
  // The free-floating model has no planar base to control.
  e = refusal("ee_tracking", [](YAML::Node& n) { n["bearing"] = "free"; });
  EXPECT_NE(e.find("planar"), std::string::npos) << e;
}

}  // namespace
}  // namespace fssim::control
