// `fssim compare` on an actuated base (issue 27, item 5): the analytic propagator is given the
// recorded thrusts and wheel torque, held over each physics step as MuJoCo holds them. Every
// shipped scenario with thrusters or a wheel agrees to 1e-6 m.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fssim/compare/comparison.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/sanitizer.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

// The figure: analytic vs simulated drift on the actuated scenarios.
constexpr double kPosTol = 1e-6;  // [m]
// The yaw of the same comparison: the base turns by up to 0.7 rad on these runs; held to the
// same 1e-6 as the single-joint comparisons (comparison_test.cpp).
constexpr double kYawTol = 1e-6;  // [rad]
// Shipped scenarios are shortened to this span (their thrusters fire from the first valve
// period, the arm moves from 0.5 s or 1 s). Under ASan 1.5 s, still past the first move's start
// and the first firings (checked in Release with the shortened span).
constexpr double kSpan = test::kAddressSanitizer ? 1.5 : 4.0;  // [s]

double columnImpulse(const StateSamples& st, const std::string& prefix, double dt) {
  double sum = 0.0;
  for (int c = 0; c < st.cols(); ++c) {
    if (st.columns[static_cast<std::size_t>(c)].rfind(prefix, 0) != 0) continue;
    for (int k = 0; k + 1 < st.rows(); ++k) sum += std::abs(st.at(k, c)) * dt;
  }
  return sum;
}

TEST(ActuatedCompare, EveryShippedActuatedScenarioAgreesWithin1e6) {
  test::MujocoWarningGuard guard;
  int actuated = 0, fired = 0, spun = 0;
  for (const auto& e : fs::directory_iterator(fs::path(FSSIM_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = loadScenario(e.path().string());
    if (!s.testbed.base.actuators.any()) continue;
    ++actuated;
    const RunResult r = runForComparison(s, kSpan);
    ASSERT_TRUE(r.error.empty()) << e.path() << ": " << r.error;
    const Comparison c = compareRun(s, r);
    const Track& a = c.tracks[static_cast<std::size_t>(c.track("analytic"))];
    const double thrust = s.testbed.base.actuators.thrusters.fitted()
                              ? columnImpulse(r.state, "thrust_", s.timestep)
                              : 0.0;
    const double wheel = s.testbed.base.actuators.wheel.fitted
                             ? columnImpulse(r.state, "wheel_torque", s.timestep)
                             : 0.0;
    std::printf("[actuated compare] %-30s %.1f s: drift %.3g m, thrust impulse %.3g N s, wheel "
                "%.3g N m s; analytic max %.3g m %.3g rad\n",
                s.name.c_str(), c.t_end, std::hypot(c.sim_drift.x(), c.sim_drift.y()), thrust,
                wheel, a.error.max_pos, a.error.max_yaw);
    EXPECT_LE(a.error.final_pos, kPosTol) << s.name;
    EXPECT_LE(a.error.max_pos, kPosTol) << s.name;
    EXPECT_LE(a.error.max_yaw, kYawTol) << s.name;
    for (const Maneuver& m : c.maneuvers) {
      const ManeuverPrediction& p = m.predictions[static_cast<std::size_t>(c.track("analytic"))];
      EXPECT_LE(p.error.max_pos, kPosTol) << s.name << ": " << m.label;
      EXPECT_LE(p.error.max_yaw, kYawTol) << s.name << ": " << m.label;
    }
    fired += thrust > 0.0;
    spun += wheel > 0.0;
  }
  // Not vacuous: several scenarios, and within the span the thrusters fired, the wheel was
  // torqued on some of them.
  EXPECT_GE(actuated, 3);
  EXPECT_GE(fired, 2);
  EXPECT_GE(spun, 2);
}


}  // namespace
}  // namespace fssim::compare
