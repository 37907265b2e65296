// Reactionless maneuvers run as scenarios through MuJoCo, the firmware and the servo emulation:
// the base stays put with ideal servos while the naive move of the same end configuration moves
// it; with the emulated servos the remaining motion is reported and bounded; unreachable goals
// and bad `reactionless:` maps are refused with file, line, key and reason.

#include "fssim/reactionless/maneuver.hpp"

#include <gtest/gtest.h>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "reactionless/maneuver_yaml.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::reactionless {
namespace {

using test::withManeuver;

// A scenario file read with every part's sections, then both of its runs.
ManeuverScenario loadManeuverScenario(const std::filesystem::path& file) {
  return maneuverScenario(loadScenario(file));
}

// Issue 9 acceptance figures.
constexpr double kIdealBaseShift = 1e-4;     // [m]
constexpr double kIdealBaseRotation = 1e-4;  // [rad]
constexpr double kMinEeTravel = 0.2;         // [m]
constexpr double kNaiveFactor = 100.0;
// Emulated servos: each joint's velocity loop lags its command by its own load (acceleration
// limits, P-I loop), so the joint path leaves the reaction null space between ticks. Bound
// measured with margin (docs/REACTIONLESS.md gives the figures): a tenth of the naive move's.
constexpr double kEmulatedFractionOfNaive = 0.1;
// End-effector error at the end with ideal servos: the planner's tolerance plus the servo's
// one-step transients [m].
constexpr double kIdealEeError = 1e-3;

struct Runs {
  ManeuverScenario ms;
  MoveMetrics rl, naive;
};

Runs runBoth(const std::filesystem::path& file) {
  Runs out{loadManeuverScenario(file), {}, {}};
  RunOptions ro;
  ro.write_files = false;
  ro.progress = false;
  const RunResult r = runScenario(out.ms.scenario, ro);
  EXPECT_TRUE(r.complete) << r.error;
  out.rl = measureRun(out.ms.scenario, r.state, out.ms.plan);
  const RunResult rn = runScenario(out.ms.naive, ro);
  EXPECT_TRUE(rn.complete) << rn.error;
  out.naive = measureRun(out.ms.naive, rn.state, out.ms.naive_plan);
  return out;
}

TEST(ReactionlessManeuver, IdealServosKeepTheBaseWhileTheNaiveMoveDoesNot) {
  test::MujocoWarningGuard guard;
  const Runs x = runBoth(test::sourceDir() / "scenarios" / "reactionless_travel.yaml");
  std::printf("%s", formatManeuverSummary(x.ms, x.rl, &x.naive).c_str());
  EXPECT_LE(x.rl.base_shift_max, kIdealBaseShift);
  EXPECT_LE(x.rl.base_rotation_max, kIdealBaseRotation);
  EXPECT_GE(x.rl.ee_travel, kMinEeTravel);
  EXPECT_LE(x.rl.ee_error, kIdealEeError);
  EXPECT_GE(x.naive.base_shift_max, kNaiveFactor * x.rl.base_shift_max);
  EXPECT_GE(x.naive.base_rotation_max, kNaiveFactor * x.rl.base_rotation_max);
  // Both runs end in the same joint configuration, hence (base aside) the same place.
  EXPECT_LT((x.naive.ee_end - x.rl.ee_end).head<2>().norm(),
            x.naive.base_shift_end + x.naive.base_rotation_end + kIdealEeError);
}

TEST(ReactionlessManeuver, EmulatedServosLeaveABoundedReportedBaseMotion) {
  test::MujocoWarningGuard guard;
  const Runs x = runBoth(test::sourceDir() / "scenarios" / "reactionless_emulated.yaml");
  const std::string summary = formatManeuverSummary(x.ms, x.rl, &x.naive);
  std::printf("%s", summary.c_str());
  EXPECT_NE(summary.find("servo emulated"), std::string::npos);
  EXPECT_NE(summary.find("base shift max [m]"), std::string::npos);
  EXPECT_GT(x.rl.base_shift_max, 0.0);  // the emulation does leave something
  EXPECT_LE(x.rl.base_shift_max, kEmulatedFractionOfNaive * x.naive.base_shift_max);
  EXPECT_LE(x.rl.base_rotation_max, kEmulatedFractionOfNaive * x.naive.base_rotation_max);
  EXPECT_GE(x.rl.ee_travel, kMinEeTravel);
  const std::string json = maneuverJson(x.ms, x.rl, &x.naive);
  EXPECT_NE(json.find("\"base_rotation_max_rad\""), std::string::npos);
}

std::string refusal(const std::string& rl_yaml) {
  try {
    maneuverScenario(parseScenario(withManeuver(rl_yaml), "test.yaml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ReactionlessManeuver, UnreachableGoalIsRefusedWithItsReason) {
  const std::string far = refusal("{goal: {position: [2.5, 0.0]}}");
  EXPECT_NE(far.find("reactionless.goal"), std::string::npos) << far;
  EXPECT_NE(far.find("off_reactionless_curve"), std::string::npos) << far;
  EXPECT_NE(far.find("single curve"), std::string::npos) << far;
  const std::string orient = refusal("{goal: {position: [1.0, 0.3], theta_deg: 30}}");
  EXPECT_NE(orient.find("orientation_not_allowed"), std::string::npos) << orient;
  const std::string limit = refusal("{goal: {travel: 3.0}}");
  EXPECT_NE(limit.find("joint_limit"), std::string::npos) << limit;
  const std::string shortd = refusal("{goal: {travel: 0.3}, duration: 1.0}");
  EXPECT_NE(shortd.find("duration_too_short"), std::string::npos) << shortd;
}

TEST(ReactionlessManeuver, BadMapsNameTheKey) {
  EXPECT_NE(refusal("{goal: {travel: 0.3}, max_sped: 1}").find("did you mean"),
            std::string::npos);
  EXPECT_NE(refusal("{goal: {travel: 0.3, position: [1, 0]}}").find("not both"),
            std::string::npos);
  EXPECT_NE(refusal("{goal: {travel: 0.3}, end_effector: B}").find("not a leaf"),
            std::string::npos);
  EXPECT_NE(refusal("{goal: {travel: 0.3}, start: 0.55}").find("whole number"),
            std::string::npos);
  YAML::Node root = withManeuver("{goal: {travel: 0.3}}");
  root["commands"] = YAML::Load("[{type: step, link: A, t: 0.1, v: 0.1}]");
  try {
    maneuverScenario(parseScenario(root, "test.yaml"));
    ADD_FAILURE() << "commands with reactionless accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not both"), std::string::npos) << e.what();
  }
}

TEST(ReactionlessManeuver, PlanBecomesTickAlignedCommands) {
  const ManeuverScenario ms = loadManeuverScenario(test::sourceDir() / "scenarios" /
                                                   "reactionless_travel.yaml");
  const CommandPlan& plan = ms.scenario.plan;
  const double h = ms.plan.tick;
  // The ground station's mean over each tick is the planned rate of that tick.
  for (int i = 0; i < plan.numLinks(); ++i)
    for (int k = 0; k < ms.plan.qdot.cols(); ++k) {
      const double t = ms.spec.start + k * h;
      EXPECT_NEAR(plan.meanVelocity(i, t, t + h), ms.plan.qdot(i, k), 1e-12);
    }
  EXPECT_GE(ms.scenario.duration, ms.spec.start + ms.plan.duration + ms.spec.settle - 1e-9);
  EXPECT_EQ(ms.naive.name, ms.scenario.name + "_naive");
}

}  // namespace
}  // namespace fssim::reactionless
