// Capture of a drifting target on ideal bearings (scenarios/capture_drifting.yaml, its target
// drawn at random, seeded): through approach, contact and latch the total planar momentum of
// arm, base and target is conserved (1e-9 without contact; contacts: see the bounds below);
// after the latch the base's and the target's twists follow the momentum prediction of the
// combined tree (the target a rigid leaf of the tool's link);
// approaches outside the envelope fail with their reason; the recorder gives the capture's
// columns and summary object.
#include "fssim/simulation/capture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kDeg = M_PI / 180.0;
// P_x, P_y, L_z of arm, base and target: conserved within 1e-9 relative (the bound)
// through approach and an impulsive latch without contact (measured ~1e-10).
constexpr double kMomentumRelTol = 1e-9;
// Through a contact before the latch (MuJoCo's soft contact under RK4): measured 4.4e-10 for a
// critically damped touch (the probe on the handle), 2.3e-9 turned off the axis, 1.3e-10 for the
// bouncy (restitution 0.9) hull contact (3.1e-7 before the contact's solref kept its stiffness
// independent of the restitution, capture_mjcf.hpp). NOT 1e-9 for the off-axis touch.
constexpr double kContactMomentumRelTol = 1e-8;
// Post-latch twists vs predictLatchedTwists (the target a rigid leaf of the tool's link, the
// combined system's momentum that of before the latch), the largest error from kSettle after
// the latch to the end of the run: measured 5.2e-7 .. 1.6e-6 relative with the latch's stiff
// weld (kWeldTimeconst 2 ms, impedance 0.9999, capture_mjcf.hpp); MuJoCo's default weld (20 ms,
// 0.95) gave 2e-4 .. 3.5e-4. NOT the 1e-6 over the whole window: the error does not
// decay below it within 0.7 s (it follows the servos' reaction, not the weld's own transient).
constexpr double kPredictionRelTol = 3e-6;
// When the twists are compared after the latch [s]. The latch is an impulse
// (applyLatchImpulse): the relative velocity at the weld is zero from the latch on and its
// error zero, so the weld has no transient of its own beyond its lag (~kWeldTimeconst = 2 ms)
// behind the servos' reaction to the jump of the joint rates (their loops' time constants are
// tens of ms); 0.5 s is many of both.
constexpr double kSettle = 0.5;  // [s]
// The probe's tip at the zero configuration (the shipped scenario): joint 1 at 0.2, three
// 0.39 m links, a 0.06 m probe [m]; the capture point 0.2 m behind the target's CoM along its
// -x axis.
constexpr double kTipX = 1.43;
constexpr double kCaptureBack = 0.2;

struct Approach {
  double gap, y, yaw, vx, vy, wz;  ///< capture point ahead of the tip [m], offset, pose, twist
  std::optional<double> at;        ///< commanded latch time, else automatic
  double restitution = 0.0;
  std::string expect;  ///< "" success, else a part of the failure reason
};

std::filesystem::path shipped() { return test::sourceDir() / "scenarios" / "capture_drifting.yaml"; }

Scenario scenarioFor(const Approach& a, double duration) {
  YAML::Node doc = YAML::Clone(loadYamlFile(shipped().string()));
  YAML::Node v = doc["testbed"]["overrides"]["vehicles"][0];
  v["pose"]["x"] = kTipX + a.gap + kCaptureBack * std::cos(a.yaw);
  v["pose"]["y"] = a.y + kCaptureBack * std::sin(a.yaw);
  v["pose"]["yaw_deg"] = a.yaw / kDeg;
  v["twist"]["vx"] = a.vx;
  v["twist"]["vy"] = a.vy;
  v["twist"]["yaw_rate_deg_s"] = a.wz / kDeg;
  if (a.restitution > 0) doc["testbed"]["overrides"]["capture_contact"]["restitution"] = a.restitution;
  if (a.at) doc["capture"]["at"] = *a.at;
  doc["duration"] = duration;
  return parseScenario(doc, shipped());
}

double relErr(const Eigen::Vector3d& got, const Eigen::Vector3d& want) {
  const double lin = (got.head<2>() - want.head<2>()).norm() / want.head<2>().norm();
  const double ang = std::abs(got.z() - want.z()) / std::max(std::abs(want.z()), 1e-12);
  return std::max(lin, std::abs(want.z()) > 1e-9 ? ang : 0.0);
}

// Runs the case step by step: the largest relative change of the planar momentum, the capture's
// result, and (after a latch) the twists' error against the prediction kSettle later.
struct Outcome {
  double momentum = 0.0, prediction = -1.0;
  double settled = 0.0;  ///< after the latch, the last time the twists missed kPredictionRelTol [s]
  CaptureResult capture;
};

// The momentum's relative change: |dP| / |P0| and |dL_z| / (|L0| + |P0| rho), rho the
// system's radius of gyration about its CoM at t = 0 (the length that makes L and P
// commensurable: L about a fixed point is small when the target drifts at the point).
struct MomentumScale {
  double P = 0.0, L = 0.0;
};
MomentumScale scaleOf(const mjModel* m, const mjData* d, const Eigen::Vector3d& h0) {
  const Eigen::Map<const Eigen::Vector3d> c(d->subtree_com);
  double I = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    const Eigen::Map<const Eigen::Vector3d> x(d->xipos + 3 * b);
    I += m->body_mass[b] * (x - c).head<2>().squaredNorm() + m->body_inertia[3 * b + 2];
  }
  const double P0 = h0.head<2>().norm();
  return {P0, std::abs(h0.z()) + P0 * std::sqrt(I / m->body_subtreemass[0])};
}

Outcome runCase(const Approach& a, double duration) {
  Simulation sim(std::make_shared<const Scenario>(scenarioFor(a, duration)));
  const mjModel* m = sim.mj();
  MjDataPtr scratch(mj_makeData(m)), copy(mj_makeData(m));
  const auto momentum = [&] {
    mj_copyData(copy.get(), m, sim.data());
    return planarMomentum(m, copy.get());
  };
  const Eigen::Vector3d h0 = momentum();
  const MomentumScale sc = scaleOf(m, copy.get(), h0);
  Outcome o;
  while (!sim.finished()) {
    sim.step();
    const Eigen::Vector3d h = momentum();
    o.momentum = std::max({o.momentum, (h.head<2>() - h0.head<2>()).norm() / sc.P,
                           std::abs(h.z() - h0.z()) / sc.L});
    const CaptureResult& c = sim.capture()->result();
    if (!c.latched()) continue;
    const CaptureSpec& spec = *captureOf(sim.scenario());
    const LatchPrediction p = predictLatchedTwists(sim.model(), m, sim.data(), scratch.get(),
                                                   spec.tool, spec.vehicle, h0);
    const BaseState b = sim.base();
    mjtNum vel[6];
    mj_objectVelocity(m, sim.data(), mjOBJ_BODY, sim.model().index().vehicle_body[0], vel, 0);
    const double e = std::max(relErr({b.v_I.x(), b.v_I.y(), b.omega_I.z()}, p.base),
                              relErr({vel[3], vel[4], vel[2]}, p.target));
    if (e > kPredictionRelTol) o.settled = sim.time() - c.t_latch;
    if (sim.time() >= c.t_latch + kSettle - 1e-9) o.prediction = std::max(o.prediction, e);
  }
  o.capture = sim.capture()->resultAtEnd(sim.time());
  return o;
}

double uniform(std::mt19937& g, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(g);
}

TEST(Capture, InsideTheEnvelopeMomentumIsConservedAndTheLatchMatchesThePrediction) {
  test::MujocoWarningGuard guard;
  std::mt19937 g(20261222);
  for (int k = 0; k < 3; ++k) {
    Approach a{0.03, uniform(g, -0.005, 0.005), uniform(g, -5, 5) * kDeg, uniform(g, -0.03, -0.015),
               uniform(g, -0.002, 0.002), uniform(g, -0.5, 0.5) * kDeg, std::nullopt, 0.0, ""};
    // Odd cases: touch first (the probe on the handle), latch commanded 0.3 s later.
    if (k % 2 == 1) a.at = (a.gap - 0.01) / -a.vx + 0.3;
    SCOPED_TRACE(::testing::Message() << "case " << k << ": y " << a.y << " yaw " << a.yaw / kDeg
                                      << " deg, v " << a.vx << ", " << a.vy << ", at "
                                      << a.at.value_or(-1));
    const double t_end = (a.at ? *a.at : (a.gap - 0.02) / -a.vx) + kSettle + 0.1;
    const Outcome o = runCase(a, std::ceil(t_end * 10) / 10);
    ASSERT_TRUE(o.capture.latched()) << o.capture.reason;
    EXPECT_LE(o.momentum, a.at ? kContactMomentumRelTol : kMomentumRelTol);
    ASSERT_GE(o.prediction, 0.0) << "no prediction made";
    EXPECT_LE(o.prediction, kPredictionRelTol);
    if (a.at) {
      EXPECT_FALSE(std::isnan(o.capture.t_first_contact)) << "touched before the latch";
    }
    EXPECT_LE(o.capture.at_latch.distance, 0.02);
  }
}

TEST(Capture, OutsideTheEnvelopeItFailsWithItsReason) {
  test::MujocoWarningGuard guard;
  std::mt19937 g(7);
  const double y = uniform(g, -0.004, 0.004);
  const double v = uniform(g, -0.03, -0.015);
  const std::vector<Approach> cases = {
      // Commanded while still about 7 cm away.
      {0.08, y, 0.0, v, 0.0, 0.0, uniform(g, 0.1, 0.4), 0.0, "from the capture point"},
      // Turned 20 - 30 deg off the axis, commanded at contact.
      {0.03, y, uniform(g, 20, 30) * kDeg, v, 0.0, 0.0, 0.02 / -v, 0.0, "off the capture axis"},
      // Fast (0.1 - 0.2 m/s), commanded 5 mm before contact.
      {0.05, y, 0.0, -0.15, 0.0, 0.0, (0.05 - 0.015) / 0.15, 0.0, "relative speed"},
      // Fast (0.1 - 0.2 m/s), automatic: too fast when the tool comes within 2 cm.
      {0.05, y, 0.0, uniform(g, -0.2, -0.1), 0.0, 0.0, std::nullopt, 0.0, "relative speed"},
      // 5 - 7 cm beside the handle, a bouncy contact: the probe hits the hull and bounces off.
      {0.0, uniform(g, 0.05, 0.07), 0.0, -0.1, 0.0, 0.0, std::nullopt, 0.9, "bounce"},
  };
  for (const Approach& a : cases) {
    SCOPED_TRACE(a.expect);
    const Outcome o = runCase(a, 1.0);
    EXPECT_FALSE(o.capture.latched());
    EXPECT_EQ(o.capture.state, CaptureResult::State::Failed);
    EXPECT_NE(o.capture.reason.find(a.expect), std::string::npos) << o.capture.reason;
    EXPECT_LE(o.momentum, kContactMomentumRelTol);
  }
}

TEST(Capture, TheRecorderGivesItsColumnsAndSummary) {
  test::MujocoWarningGuard guard;
  const Scenario s = loadScenario(shipped());
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  const RunResult r = runScenario(s, o);
  ASSERT_TRUE(r.complete) << r.error;
  ASSERT_TRUE(r.capture.has_value());
  EXPECT_TRUE(r.capture->latched()) << r.capture->reason;
  const auto latched = r.state.series("capture_latched");
  EXPECT_EQ(latched.front(), 0.0);
  EXPECT_EQ(latched.back(), 1.0);
  const nlohmann::json j = nlohmann::json::parse(summaryJson(s, r));
  ASSERT_TRUE(j.contains("capture"));
  EXPECT_EQ(j["capture"]["success"], true);
  EXPECT_EQ(j["capture"]["mode"], "automatic");
  EXPECT_NEAR(j["capture"]["t_latch"].get<double>(), r.capture->t_latch, 0.0);
  EXPECT_GT(j["capture"]["impulse_norm"].get<double>(), 0.0);
  EXPECT_TRUE(j["capture"]["window_complete"].get<bool>());
  EXPECT_EQ(j["units"]["capture.relative_speed"], "m/s");
}

}  // namespace
}  // namespace fssim
