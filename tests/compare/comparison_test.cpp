// Expected agreement between the analytic drift propagator and MuJoCo (issue "Regression
// comparison"): ideal bearings to 1e-6 on single-joint maneuvers and 1e-5 over a calibration
// campaign, contact bearings to 1 mm / 1 mrad, the frozen-attitude shortcut orders of
// magnitude worse where the base turns, and the disturbance gap closed by the informed model.
// RK4 at 1 ms throughout (the integrator note of the issue): the scenarios state it.
#include "fssim/compare/comparison.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "fssim/compare/report.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::compare {
namespace {

// Tolerances of the issue; never loosened to fit an integrator.
constexpr double kSingleJointTol = 1e-6;  // [m] and [rad]
constexpr double kCampaignTol = 1e-5;     // [m] and [rad]
constexpr double kContactPosTol = 1e-3;   // [m]
constexpr double kContactYawTol = 1e-3;   // [rad]
// "Orders of magnitude": the shortcut's error at least 100 times the correct model's.
constexpr double kShortcutFactor = 100.0;
// The informed model against MuJoCo with the disturbances on: both integrate them as part of the
// ODE (MuJoCo in every RK4 stage through the passive-force hook, the propagator with Dopri5), so
// they agree to integration accuracy, as the undisturbed comparison does (measured 6e-14 m).
constexpr double kInformedTol = 1e-9;  // [m] and [rad]
// A maneuver "rotates the base noticeably" above this yaw drift [rad] (about 3 deg).
constexpr double kNoticeableYaw = 0.05;

Scenario scenario(const std::string& yaml) {
  return parseScenario(YAML::Load(yaml),
                       std::string(FSSIM_SOURCE_DIR) + "/tests/compare/inline_scenario.yaml");
}

// One move of each joint to +30 deg and back, 2.5 s each, rests between: the thesis's
// single-joint maneuvers.
std::string singleJointYaml(const std::string& bearing) {
  return R"(
name: cmp_single_joint
testbed: models/fss_marsman_nominal.yaml
bearing: )" +
         bearing + R"(
integrator: RK4
timestep: 0.001
duration: 8.5
commands:
  - {type: move, link: A, to_deg: 30, duration: 2.5, profile: cosine, start: 0.2, capture: true}
  - {type: move, link: B, to_deg: -40, duration: 2.0, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: D, to_deg: 45, duration: 2.0, profile: trapezoid, accel_deg_s2: 60, delay: 0.6}
captures: {times: [0.0, 8.5]}
)";
}

// A calibration campaign: twelve single-joint maneuvers, every joint in both directions.
std::string campaignYaml(const std::string& bearing) {
  return R"(
name: cmp_campaign
testbed: models/fss_marsman_nominal.yaml
bearing: )" +
         bearing + R"(
integrator: RK4
timestep: 0.001
duration: 26.4
commands:
  - {type: move, link: A, to_deg: 35, duration: 1.6, profile: cosine, start: 0.2, capture: true}
  - {type: move, link: B, to_deg: -30, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: C, to_deg: 40, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: D, to_deg: -45, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: A, to_deg: -20, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: B, to_deg: 25, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: C, to_deg: -35, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: D, to_deg: 30, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: A, to_deg: 10, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: C, to_deg: 0, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: B, to_deg: 0, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
  - {type: move, link: D, to_deg: 0, duration: 1.6, profile: cosine, delay: 0.6, capture: true}
)";
}

// Two maneuvers on a tilted table with drag, misaligned pads and tubing.
const char* kDisturbedYaml = R"(
name: cmp_disturbed
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: 7.0
devices:
  bearings:
    drag_time_constant: 60
    pads:
      base_pad0: {misalignment: [0.004, -0.002]}
      C_pad: {drag: 0.1, misalignment: [0.0, 0.001]}
    tubing_damping: 0.002
  table_tilt: {angle_urad: 80, direction_deg: 30}
commands:
  - {type: move, link: A, to_deg: 30, duration: 2.5, profile: cosine, start: 0.5}
  - {type: move, link: C, to_deg: -30, duration: 2.5, profile: cosine, delay: 0.5}
)";

// Runs are shared between the tests that look at them.
const Comparison& compared(const std::string& key, const std::string& yaml) {
  static std::map<std::string, Comparison> cache;
  auto it = cache.find(key);
  if (it == cache.end()) {
    test::MujocoWarningGuard guard;
    const Scenario s = scenario(yaml);
    const RunResult r = runForComparison(s);
    EXPECT_TRUE(r.complete) << r.error;
    it = cache.emplace(key, compareRun(s, r)).first;
    std::printf("%s", formatTable(it->second).c_str());  // the figures behind the checks
  }
  return it->second;
}

const Track& track(const Comparison& c, const std::string& name) {
  const int k = c.track(name);
  EXPECT_GE(k, 0) << name;
  return c.tracks[static_cast<std::size_t>(std::max(k, 0))];
}

TEST(CompareAgreement, IdealSingleJointManeuversAgreeTo1e6) {
  const Comparison& c = compared("single_ideal", singleJointYaml("ideal"));
  ASSERT_EQ(c.maneuvers.size(), 3u);
  const int a = c.track("analytic");
  for (const Maneuver& m : c.maneuvers) {
    const ErrorStats& e = m.predictions[static_cast<std::size_t>(a)].error;
    EXPECT_LE(e.final_pos, kSingleJointTol) << m.label;
    EXPECT_LE(std::abs(e.final_yaw), kSingleJointTol) << m.label;
    // The maneuver moved the base by far more than the tolerance.
    EXPECT_GT(std::hypot(m.sim_drift.x(), m.sim_drift.y()), 1e3 * kSingleJointTol) << m.label;
  }
  const ErrorStats& w = track(c, "analytic").error;
  EXPECT_LE(w.final_pos, kSingleJointTol);
  EXPECT_LE(std::abs(w.final_yaw), kSingleJointTol);
  EXPECT_FALSE(c.disturbances);
  EXPECT_EQ(c.track("informed"), -1);
}

TEST(CompareAgreement, IdealCalibrationCampaignAgreesTo1e5) {
  const Comparison& c = compared("campaign_ideal", campaignYaml("ideal"));
  ASSERT_EQ(c.maneuvers.size(), 12u);
  const ErrorStats& w = track(c, "analytic").error;
  EXPECT_LE(w.max_pos, kCampaignTol);
  EXPECT_LE(w.max_yaw, kCampaignTol);
  EXPECT_LE(w.final_pos, kCampaignTol);
  EXPECT_LE(std::abs(w.final_yaw), kCampaignTol);
  // Every capture is compared.
  EXPECT_EQ(c.captures.size(), 12u);
  for (const CaptureComparison& cc : c.captures)
    EXPECT_LE(cc.error[static_cast<std::size_t>(c.track("analytic"))].head<2>().norm(),
              kCampaignTol)
        << cc.label;
}

TEST(CompareAgreement, ContactBearingsCampaignWithin1mmAnd1mrad) {
  const Comparison& c = compared("campaign_contact", campaignYaml("contact"));
  ASSERT_EQ(c.maneuvers.size(), 12u);
  const ErrorStats& w = track(c, "analytic").error;
  EXPECT_LE(w.max_pos, kContactPosTol);
  EXPECT_LE(w.max_yaw, kContactYawTol);
  EXPECT_EQ(c.bearing, "contact");
}

TEST(CompareAgreement, FrozenAttitudeShortcutIsOrdersOfMagnitudeWorseWhereTheBaseTurns) {
  const Comparison& c = compared("campaign_ideal", campaignYaml("ideal"));
  const int a = c.track("analytic"), f = c.track("frozen");
  ASSERT_GE(f, 0);
  int turning = 0;
  for (const Maneuver& m : c.maneuvers) {
    if (std::abs(m.sim_drift.z()) < kNoticeableYaw) continue;
    ++turning;
    const ErrorStats& ea = m.predictions[static_cast<std::size_t>(a)].error;
    const ErrorStats& ef = m.predictions[static_cast<std::size_t>(f)].error;
    EXPECT_GT(ef.final_pos, kShortcutFactor * std::max(ea.final_pos, 1e-12)) << m.label;
    EXPECT_GT(ef.max_pos, kShortcutFactor * std::max(ea.max_pos, 1e-12)) << m.label;
  }
  EXPECT_GE(turning, 2) << "the campaign should contain maneuvers that turn the base";
  EXPECT_GT(track(c, "frozen").error.max_pos, kShortcutFactor * track(c, "analytic").error.max_pos);
}

TEST(CompareAgreement, DisturbanceGapClosesWhenTheModelIsToldAboutTheDisturbances) {
  const Comparison& c = compared("disturbed", kDisturbedYaml);
  ASSERT_TRUE(c.disturbances);
  const ErrorStats& ideal = track(c, "analytic").error;
  const ErrorStats& told = track(c, "informed").error;
  const double drift = std::hypot(c.sim_drift.x(), c.sim_drift.y());
  // The ideal model misses a visible share of the drift ...
  EXPECT_GT(ideal.final_pos, 0.01 * drift);
  // ... the informed one agrees as well as the undisturbed comparison does.
  EXPECT_LE(told.max_pos, kInformedTol);
  EXPECT_LE(told.max_yaw, kInformedTol);
  EXPECT_LT(told.max_pos, 1e-2 * ideal.max_pos);
}

TEST(CompareOutputs, SameScenarioGivesTheSameBytes) {
  test::MujocoWarningGuard guard;
  const Scenario s = scenario(R"(
name: cmp_repeat
testbed: models/fss_marsman_nominal.yaml
integrator: RK4
duration: 1.0
seed: 7
devices:
  table_tilt: {angle_urad: 40, direction_deg: 10}
  bearings: {drag_time_constant: 30}
commands:
  - {type: move, link: B, to_deg: 15, duration: 0.8, profile: cosine, start: 0.1}
)");
  const Comparison a = compareRun(s, runForComparison(s));
  const Comparison b = compareRun(s, runForComparison(s));
  EXPECT_EQ(reportJson(a).dump(2), reportJson(b).dump(2));
  EXPECT_EQ(trajectoryCsv(a, 1), trajectoryCsv(b, 1));
  EXPECT_EQ(a.tracks.size(), 3u);  // analytic, frozen, informed
}

TEST(CompareWindows, OverlappingCommandsFormOneManeuverAndWindowsReachTheNextStart) {
  const Scenario s = scenario(R"(
name: cmp_windows
testbed: models/fss_marsman_nominal.yaml
duration: 10
commands:
  - {type: step, link: A, start: 1.0, duration: 2.0, velocity_deg_s: 5}
  - {type: step, link: B, start: 1.5, duration: 2.0, velocity_deg_s: -5}
  - {type: move, link: C, to_deg: 20, duration: 2.0, start: 6.0}
)");
  const std::vector<Maneuver> w = maneuverWindows(s, 10.0);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_EQ(w[0].commands, (std::vector<int>{0, 1}));
  EXPECT_DOUBLE_EQ(w[0].t0, 1.0);
  EXPECT_DOUBLE_EQ(w[0].t1, 6.0);
  EXPECT_EQ(w[0].label, "step A + step B");
  EXPECT_EQ(w[1].label, "move C to 20 deg");
  EXPECT_DOUBLE_EQ(w[1].t1, 10.0);
  // A shortened run drops the maneuvers it never reached.
  EXPECT_EQ(maneuverWindows(s, 5.0).size(), 1u);
}

TEST(CompareWindows, RefusesARunRecordedBelowThePhysicsRate) {
  Scenario s = scenario(R"(
name: cmp_sparse
testbed: models/fss_marsman_nominal.yaml
duration: 0.1
outputs: {state_every: 10, telemetry: false}
)");
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  const RunResult r = runScenario(s, ro);
  EXPECT_THROW(compareRun(s, r), std::invalid_argument);
}

}  // namespace
}  // namespace fssim::compare
