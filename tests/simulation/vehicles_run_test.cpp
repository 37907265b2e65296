// A passive vehicle (a drifting, spinning target) beside the moving arm, on ideal bearings: the
// total momentum of arm, base and target is conserved, the target drifts as the closed form
// says, the recorder gives its columns and summary, and a scenario that starts the base on it is
// refused. A run without vehicles has no vehicle columns or summary object.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/simulation/runner.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Momentum of arm, base and target: conserved to 1e-9 relative (the bound; RK4 at 1 ms
// keeps the servicer's part to ~1e-11 absolute on smooth motions).
constexpr double kMomentumRelTol = 1e-9;
// The target's free drift vs x0 + v t: only rounding (RK4 on a body with no force), ~1e-13 m
// after 6000 steps.
constexpr double kDriftTol = 1e-10;  // [m, rad]
constexpr double kRunSeconds = 6.0;  // joints A and B move out: the base moves and turns

const Eigen::Vector3d kPose0(0.9, -0.9, 30 * kDeg);
const Eigen::Vector3d kTwist0(0.01, -0.02, 2 * kDeg);

std::filesystem::path scenarioPath(const std::string& name) {
  return test::sourceDir() / "scenarios" / (name + ".yaml");
}

YAML::Node targetNode() {
  return YAML::Load(
      "{name: target, mass: 6.0, inertia: [0.1, 0.1, 0.12], footprint: [0.3, 0.2, 0.3], "
      "com_height: 0.15, pose: {x: 0.9, y: -0.9, yaw_deg: 30}, "
      "twist: {vx: 0.01, vy: -0.02, yaw_rate_deg_s: 2}}");
}

// The default scenario (every joint moves, RK4, ideal bearings) with the target added.
YAML::Node scenarioWithTarget() {
  YAML::Node doc = YAML::Clone(loadYamlFile(scenarioPath("default").string()));
  const std::string file = doc["testbed"].as<std::string>();
  YAML::Node tb;
  tb["file"] = file;
  tb["overrides"]["vehicles"].push_back(targetNode());
  doc["testbed"] = tb;
  return doc;
}

RunResult runInMemory(const Scenario& s, double max_duration) {
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  o.max_duration = max_duration;
  return runScenario(s, o);
}

double maxRelChange(const StateSamples& st, const std::string& col, double scale) {
  const auto v = st.series(col);
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x - v.front()) / scale);
  return m;
}

TEST(VehicleRun, MomentumOfArmBaseAndTargetIsConservedAndTheTargetDriftsFree) {
  test::MujocoWarningGuard guard;
  const Scenario s = parseScenario(scenarioWithTarget(), scenarioPath("default"));
  ASSERT_EQ(s.bearing, BearingModel::Ideal);
  ASSERT_EQ(s.testbed.vehicles.size(), 1u);
  const RunResult r = runInMemory(s, kRunSeconds);
  ASSERT_TRUE(r.complete) << r.error;
  const StateSamples& st = r.state;
  // Conserved: P_x, P_y and L_z (the table carries the rest), nonzero here (the target).
  const double P0 = std::hypot(st.at(0, st.column("P_x")), st.at(0, st.column("P_y")));
  EXPECT_NEAR(P0, 6.0 * std::hypot(kTwist0.x(), kTwist0.y()), 1e-12);
  for (const char* c : {"P_x", "P_y"}) EXPECT_LE(maxRelChange(st, c, P0), kMomentumRelTol) << c;
  const double L0 = std::abs(st.at(0, st.column("L_z")));
  ASSERT_GT(L0, 1e-3);
  EXPECT_LE(maxRelChange(st, "L_z", L0), kMomentumRelTol);
  // ... while the servicer really moved (its own momentum exchange is not trivial).
  EXPECT_GT(std::abs(st.series("base_yaw").back()), 1e-3);
  // The target's free drift: x0 + v t, yaw0 + w t, at every row.
  const auto t = st.series("t");
  const auto x = st.series("target_x"), y = st.series("target_y"), yaw = st.series("target_yaw");
  for (std::size_t k = 0; k < t.size(); ++k) {
    EXPECT_NEAR(x[k], kPose0.x() + kTwist0.x() * t[k], kDriftTol) << t[k];
    EXPECT_NEAR(y[k], kPose0.y() + kTwist0.y() * t[k], kDriftTol) << t[k];
    EXPECT_NEAR(yaw[k], kPose0.z() + kTwist0.z() * t[k], kDriftTol) << t[k];
  }
  for (double v : st.series("target_vx")) EXPECT_NEAR(v, kTwist0.x(), 1e-12);
  for (double w : st.series("target_wz")) EXPECT_NEAR(w, kTwist0.z(), 1e-12);
  // Summary: start and end pose.
  ASSERT_EQ(r.vehicles.size(), 1u);
  EXPECT_NEAR(r.vehicles[0].end.x(), kPose0.x() + kTwist0.x() * r.t_end, kDriftTol);
  const nlohmann::json j = nlohmann::json::parse(summaryJson(s, r));
  EXPECT_EQ(j["vehicles"][0]["vehicle"], "target");
  EXPECT_EQ(j["vehicles"][0]["vicon"], "target");
  EXPECT_NEAR(j["vehicles"][0]["drift"]["yaw"].get<double>(), kTwist0.z() * r.t_end, kDriftTol);
  EXPECT_EQ(j["units"]["vehicles[].*.yaw"], "rad");
}

TEST(VehicleRun, WithoutVehiclesNoColumnsNoSummaryObject) {
  const Scenario s = loadScenario(scenarioPath("default"));
  const RunResult r = runInMemory(s, 0.01);
  for (const std::string& c : r.state.columns) EXPECT_EQ(c.find("target"), std::string::npos);
  const nlohmann::json j = nlohmann::json::parse(summaryJson(s, r));
  EXPECT_FALSE(j.contains("vehicles"));
  EXPECT_FALSE(j["units"].contains("vehicles[].*.x"));
}

TEST(VehicleRun, ScenarioThatStartsTheBaseOnTheTargetIsRefused) {
  YAML::Node doc = scenarioWithTarget();
  doc["initial"]["base"]["x"] = 0.75;
  doc["initial"]["base"]["y"] = -0.75;
  try {
    parseScenario(doc, scenarioPath("default"));
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "initial");
    EXPECT_NE(std::string(e.what()).find("overlaps the base's footprint"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace fssim
