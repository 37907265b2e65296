// Property test of end-effector tracking across the workspace (issue 27): straight lines drawn
// at random (seeded here) over start poses inside the joint limits, directions and lengths up
// to 0.25 m. Every line the feasibility check (fssim/control/ee_plan.hpp) accepts is tracked in
// MuJoCo with the full device emulation and the motion capture's 0.5 mm / 0.05 deg noise within
// 2 mm (true state) and 3 mm (motion capture); every line it refuses is refused at load, an
// InputError at control.end_effector.line naming the line's progress s, before anything runs.
//
// Measured (2026-12-22, Release): 155 of the 300 lines accepted (52 %), worst 1.11 mm true and
// 2.40 mm motion capture; FSSIM_EE_PROPERTY_VERBOSE=1 prints each line and its prediction.
//
// Cost: each line runs for the shortest time that covers it (0.5 s before, its duration from
// its length at a 2.5 cm/s peak speed, 0.5 s after). The lines are split into kShards tests so
// that ctest runs them in parallel. FSSIM_EE_PROPERTY_LINES sets how many lines are drawn
// (default 300; 30 in a sanitizer build, where everything runs ~8x slower).

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <random>

#include "control/control_test_util.hpp"
#include "fssim/control/ee_plan.hpp"
#include "support/mujoco_guard.hpp"
#include "support/sanitizer.hpp"

namespace fssim::control {
namespace {

using test::editedScenario;
using test::figure;
using test::loopReport;
using test::runInMemory;

// Issue 27's bounds [m].
constexpr double kTrueMax = 2e-3;
constexpr double kMocapMax = 3e-3;
constexpr int kShards = 10;
constexpr std::uint64_t kSeed = 27;
constexpr double kMaxLength = 0.25;    // [m]
constexpr double kMinLength = 0.02;    // [m]
constexpr double kPoseRangeDeg = 80;   // start joints drawn in +-this (firmware limit 85)
constexpr double kPeakSpeed = 0.025;   // [m/s] the line's peak speed (cosine law)
constexpr double kMinDuration = 2.0;   // [s]
constexpr double kLead = 0.5, kSettle = 0.5;  // [s]
// Share of the drawn lines the check must accept to be a meaningful check.
constexpr double kMinAcceptedShare = 0.5;

constexpr int kDefaultLines = test::kAddressSanitizer ? 30 : 300;

int lineCount() {
  const char* e = std::getenv("FSSIM_EE_PROPERTY_LINES");
  return e != nullptr ? std::max(1, std::atoi(e)) : kDefaultLines;
}

struct Line {
  double q_deg[4];
  double direction_deg, length, duration;
};

// The i-th line of the seeded draw (the same whatever the shard).
Line drawLine(int i) {
  std::mt19937_64 rng(kSeed + static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL);
  std::uniform_real_distribution<double> pose(-kPoseRangeDeg, kPoseRangeDeg), dir(-180, 180),
      len(kMinLength, kMaxLength);
  Line l{};
  for (double& q : l.q_deg) q = pose(rng);
  l.direction_deg = dir(rng);
  l.length = len(rng);
  // Whole tenths of a second (the run's duration is a whole number of timesteps).
  l.duration = std::ceil(10.0 * std::max(kMinDuration, M_PI / 2 * l.length / kPeakSpeed)) / 10.0;
  return l;
}

Scenario lineScenario(const Line& l) {
  return editedScenario("ee_tracking", [&](YAML::Node& n) {
    YAML::Node q = n["initial"]["q_deg"];
    const char* names[4] = {"A", "B", "C", "D"};
    for (int j = 0; j < 4; ++j) q[names[j]] = l.q_deg[j];
    YAML::Node e = n["control"]["end_effector"];
    e["line"]["start"] = kLead;
    e["line"]["duration"] = l.duration;
    e["line"]["length"] = l.length;
    e["line"]["direction_deg"] = l.direction_deg;
    e["settle"] = kSettle;
  });
}

// Refused (the InputError's text), or "" when accepted.
std::string refusal(const Line& l, Scenario* out) {
  try {
    *out = lineScenario(l);
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "control.end_effector.line") << e.what();
    EXPECT_NE(e.message().find("at s = "), std::string::npos) << e.what();
    return e.what();
  }
  return "";
}

TEST(EeLineProperty, TheFeasibilityCheckAcceptsAMeaningfulShare) {
  const int n = lineCount();
  int accepted = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    Scenario s;
    const std::string why = refusal(drawLine(i), &s);
    if (why.empty()) ++accepted;
    else if (std::getenv("FSSIM_EE_PROPERTY_VERBOSE") != nullptr) std::printf("%d: %s\n", i, why.c_str());
  }
  const double secs =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("ee lines: %d of %d accepted (%.0f %%); the check took %.3g s in all\n", accepted,
              n, 100.0 * accepted / n, secs);
  EXPECT_GE(accepted, kMinAcceptedShare * n);
}

class EeLineShard : public ::testing::TestWithParam<int> {};

TEST_P(EeLineShard, EveryAcceptedLineIsTrackedWithin2mm) {
  test::MujocoWarningGuard guard;
  const int n = lineCount();
  double worst_true = 0.0, worst_mocap = 0.0;
  int accepted = 0, drawn = 0;
  for (int i = GetParam(); i < n; i += kShards) {
    ++drawn;
    const Line l = drawLine(i);
    Scenario s;
    if (!refusal(l, &s).empty()) continue;
    ++accepted;
    const RunResult r = runInMemory(s);
    ASSERT_TRUE(r.complete) << "line " << i << ": " << r.error;
    const ControllerReport& ee = loopReport(r, "end_effector");
    const double et = figure(ee, "error_true_max_m"), em = figure(ee, "error_mocap_max_m");
    EXPECT_LT(et, kTrueMax) << "line " << i << " (" << l.q_deg[0] << ", " << l.q_deg[1] << ", "
                            << l.q_deg[2] << ", " << l.q_deg[3] << " deg; " << l.direction_deg
                            << " deg, " << l.length << " m)";
    EXPECT_LT(em, kMocapMax) << "line " << i;
    if (std::getenv("FSSIM_EE_PROPERTY_VERBOSE") != nullptr) {
      const EePlan p = planEeLine(*controlOf(s)->end_effector, s);
      std::printf("%d: true %.3g mm mocap %.3g mm; predicted %.3g mm (drivers' lag %.3g mm, "
                  "plan %.3g mm); sigma %.3g speed %.3g deg/s joint %.3g deg; base yaw %.3g deg; "
                  "speed-limited %g null-scaled %g\n",
                  i, et * 1e3, em * 1e3, p.predicted_error_max * 1e3, p.servo_error_max * 1e3,
                  p.error_max * 1e3, p.sigma_min, p.speed_peak * 180 / M_PI,
                  p.joint_peak * 180 / M_PI, figure(ee, "base_rotation_max_rad") * 180 / M_PI,
                  figure(ee, "speed_limited_ticks"), figure(ee, "null_space_scaled_ticks"));
    }
    worst_true = std::max(worst_true, et);
    worst_mocap = std::max(worst_mocap, em);
  }
  std::printf("shard %d: %d of %d lines accepted; worst error %.3g mm true, %.3g mm mocap\n",
              GetParam(), accepted, drawn, worst_true * 1e3, worst_mocap * 1e3);
}

INSTANTIATE_TEST_SUITE_P(Shards, EeLineShard, ::testing::Range(0, kShards));

}  // namespace
}  // namespace fssim::control
