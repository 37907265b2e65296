// Derived metrics: the testbed ratios in closed form, the fixed-base end-effector figures
// against the geometry and MuJoCo's own end-effector site, and the scaling symmetry of the
// base's reaction (only mass and inertia ratios matter).
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/sweep/derived.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/compare/comparison.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::sweep {
namespace {

constexpr double kDeg = M_PI / 180.0;
// Ratios of sums of a few products: a few ulps.
constexpr double kAlgebraTol = 1e-14;
// Same quantities from two kinematic computations (MuJoCo site vs analytic model).
constexpr double kKinematicsTol = 1e-12;
// The ideal servo tracks its command within 1e-5 rad/s (docs/DEVICES.md): scaled systems
// follow the same joint path to about that share of the motion.
constexpr double kServoShareTol = 1e-4;

// Joint D of the nominal arm moved by 30 deg in 3 s (all other joints held at zero), ideal
// servos: gentle enough that no servo reaches its torque limit.
Scenario jointD(const std::string& overrides = "") {
  const std::string text = fmt::format(R"(testbed:
  file: models/fss_marsman_nominal.yaml
  overrides: {{{}}}
duration: 3.5
devices: {{servo: ideal}}
commands:
  - {{type: move, link: D, start: 0.1, to_deg: 30, duration: 3, profile: cosine}}
)",
                                       overrides);
  return parseScenario(YAML::Load(text), fssim::test::sourceDir() / "scenarios" / "x.yaml");
}

// The nominal arm's end effector in the base frame: joint 1 at (0.2, 0), four 0.39 m links,
// joint angles q (row `k` of the state), planar chain.
Eigen::Vector2d planarEndEffector(const RunResult& r, int k) {
  Eigen::Vector2d p(0.2, 0.0);
  double phi = 0.0;
  for (const char* link : {"q_A", "q_B", "q_C", "q_D"}) {
    phi += r.state.at(k, r.state.column(link));
    p += 0.39 * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  }
  return p;
}

TEST(DerivedRatios, NominalTestbedInClosedForm) {
  const Testbed tb = loadTestbed(fssim::test::modelPath("fss_marsman_nominal.yaml").string());
  EXPECT_NEAR(massRatio(tb), 12.0 / (4 * 2.88), kAlgebraTol);
  // Arm straight along +x: joint 1 at 0.2 m from the base CoM, link CoMs at 0.195 m along.
  double I_m = 0.0;
  for (int i = 0; i < 4; ++i) {
    const double d = 0.2 + 0.39 * i + 0.195;
    I_m += 0.04 + 2.88 * d * d;
  }
  EXPECT_NEAR(inertiaRatio(tb), 0.22 / I_m, kAlgebraTol * (0.22 / I_m));
}

TEST(DerivedManeuvers, FixedBaseFiguresAgreeWithGeometryAndMuJoCo) {
  const test::MujocoWarningGuard guard;
  const Scenario s = jointD();
  const RunResult r = compare::runForComparison(s);
  ASSERT_TRUE(r.complete) << r.error;
  for (const auto& L : r.links) EXPECT_LT(L.peak_torque, 13.0) << L.name;  // no saturation
  const auto m = maneuverFigures(s, r);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].t0, 0.1);
  EXPECT_EQ(m[0].t1, r.t_end);
  const int k0 = 100, k1 = r.state.rows() - 1;
  EXPECT_NEAR(r.state.at(k1, r.state.column("q_D")), 30 * kDeg, 1e-2);
  // Fixed base, at the origin where the base starts: the chain's own displacement.
  const Eigen::Vector2d p0 = planarEndEffector(r, k0), p_fix = planarEndEffector(r, k1);
  EXPECT_NEAR(m[0].ee_travel, (p_fix - p0).norm(), kKinematicsTol);
  // ... against MuJoCo's end-effector site where the base really went.
  ASSERT_EQ(r.ee_end.size(), 1u);
  EXPECT_NEAR(m[0].ee_error, (p_fix - Eigen::Vector2d(r.ee_end[0].x, r.ee_end[0].y)).norm(),
              kKinematicsTol);
  EXPECT_NEAR(m[0].fixed_base_error, m[0].ee_error / m[0].ee_travel, kAlgebraTol);
  // The base reacts: it turns and moves.
  EXPECT_NEAR(m[0].base_rotation, std::abs(r.state.series("base_yaw").back()), kAlgebraTol);
  EXPECT_GT(m[0].base_rotation, 1e-3);
  EXPECT_GT(m[0].base_shift, 1e-4);
  EXPECT_EQ(derivedValue("fixed_base_error", -1, s, m), m[0].fixed_base_error);
  EXPECT_THROW(derivedValue("base_shift", 1, s, m), std::out_of_range);
}

TEST(DerivedManeuvers, OnlyTheRatiosMatter) {
  const test::MujocoWarningGuard guard;
  // Every mass and inertia halved: the same base motion (momentum conservation is linear in
  // the masses), hence the same fixed-base error.
  const Scenario a = jointD();
  const Scenario b = jointD(
      "base: {mass: 6, inertia: [0.11, 0.11, 0.11]}, link_types: {marsman: {mass: 1.44, "
      "inertia: [0.02, 0.02, 0.02]}}");
  EXPECT_NEAR(massRatio(a.testbed), massRatio(b.testbed), kAlgebraTol);
  EXPECT_NEAR(inertiaRatio(a.testbed), inertiaRatio(b.testbed), kAlgebraTol);
  const auto ma = maneuverFigures(a, compare::runForComparison(a));
  const auto mb = maneuverFigures(b, compare::runForComparison(b));
  EXPECT_NEAR(mb[0].fixed_base_error, ma[0].fixed_base_error,
              kServoShareTol * ma[0].fixed_base_error);
  EXPECT_NEAR(mb[0].base_rotation, ma[0].base_rotation, kServoShareTol * ma[0].base_rotation);
  // Bases 10^4 and 10^5 times heavier and stiffer (ratios about 10^4 / 164 and ten times
  // that): the base's reaction, hence the error, falls as 1 / ratio once the ratios are large.
  const Scenario c = jointD("base: {mass: 120000, inertia: [2200, 2200, 2200]}");
  const Scenario d = jointD("base: {mass: 1200000, inertia: [22000, 22000, 22000]}");
  const auto mc = maneuverFigures(c, compare::runForComparison(c));
  const auto md = maneuverFigures(d, compare::runForComparison(d));
  EXPECT_LT(mc[0].fixed_base_error, 0.01 * ma[0].fixed_base_error);
  EXPECT_NEAR(mc[0].fixed_base_error / md[0].fixed_base_error, 10.0, 0.2);
}

TEST(DerivedManeuvers, NeedOneRowPerStep) {
  Scenario s = jointD();
  s.outputs.state_every = 10;
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  const RunResult r = runScenario(s, o);
  EXPECT_THROW(maneuverFigures(s, r), std::invalid_argument);
}

}  // namespace
}  // namespace fssim::sweep
