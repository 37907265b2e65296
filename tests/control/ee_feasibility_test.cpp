// The end-effector law and its feasibility before the run (issue 27): the law's null-space
// part does not move the end effector and descends the null-space cost, the damping adapts to
// the smallest singular value, the planar base Jacobian is the momentum base rate, and lines
// that cannot be tracked are refused at load with the reason and the progress s where they
// fail (reach, the 85 deg firmware rule, the speed limit), while the issue's lines that ran
// into the 5 cm abort are now either refused at load or tracked.

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>

#include "control/control_test_util.hpp"
#include "fssim/control/ee_plan.hpp"
#include "fssim/control/resolved_rate.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::control {
namespace {

using test::editedScenario;
using test::figure;
using test::loopReport;
using test::runInMemory;

constexpr double kDeg = M_PI / 180.0;
constexpr double kEeMax = 2e-3;  // [m]

const EeTrackingSpec& eeOf(const Scenario& s) { return *controlOf(s)->end_effector; }

struct Evaluated {
  dyn::Model m;
  dyn::Workspace ws;
  explicit Evaluated(const Scenario& s)
      : m(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal)), ws(m) {}
  void at(const Eigen::VectorXd& q) {
    dyn::forwardKinematics(m, dyn::planarPose(0.1, -0.2, 0.3, m.base_com_height), q, ws);
    dyn::massMatrix(m, ws);
  }
};

TEST(ResolvedRateLaw, TheNullSpacePartLeavesTheEndEffectorAndDescendsTheCost) {
  const Scenario s = editedScenario("ee_tracking");
  Evaluated ev(s);
  ResolvedRate law(ev.m, s.testbed, eeOf(s), s.q_initial);
  Eigen::VectorXd q = s.q_initial;
  q[0] += 0.3;  // away from the preferred (start) posture
  ev.at(q);
  law.step(ev.ws, q, Eigen::Vector3d::Zero());
  const Eigen::VectorXd qd = law.qdot();
  Eigen::MatrixXd J(3, ev.m.n);
  const double len = ev.m.links[3].length;
  dyn::planarGeneralizedJacobian(ev.m, ev.ws, 4, Eigen::Vector3d(len, 0, 0), J);
  // No task velocity: what moves is the null space, the end effector stays (to the damping).
  EXPECT_GT(qd.norm(), 1e-3);
  EXPECT_LT((J.topRows(2) * qd).norm(), 1e-4 * qd.norm());
  EXPECT_LT(qd.dot(law.gradient()), 0.0);
}

TEST(ResolvedRateLaw, TheTaskRateIsMetAwayFromSingularitiesAndDampedNearThem) {
  const Scenario s = editedScenario("ee_tracking");
  Evaluated ev(s);
  EeTrackingSpec e = eeOf(s);
  e.null_gain = 0.0;
  ResolvedRate law(ev.m, s.testbed, e, s.q_initial);
  ev.at(s.q_initial);
  const Eigen::Vector3d v(0.01, -0.02, 0.0);
  const RateStep& r = law.step(ev.ws, s.q_initial, v);
  Eigen::MatrixXd J(3, ev.m.n);
  dyn::planarGeneralizedJacobian(ev.m, ev.ws, 4, Eigen::Vector3d(ev.m.links[3].length, 0, 0), J);
  EXPECT_GT(r.sigma_min, e.damping_threshold);
  EXPECT_NEAR(r.lambda, 1e-3, 1e-12);
  EXPECT_LT((J.topRows(2) * law.qdot() - v.head<2>()).norm(), 1e-3 * v.norm());  // lambda_0^2 / sigma^2
  // The arm stretched out: singular, so the full damping acts and the rate stays bounded.
  const Eigen::VectorXd q0 = Eigen::VectorXd::Zero(ev.m.n);
  ev.at(q0);
  const RateStep& rs = law.step(ev.ws, q0, v);
  EXPECT_LT(rs.sigma_min, 1e-6);
  EXPECT_NEAR(rs.lambda, std::hypot(1e-3, e.damping_max), 1e-6);
  EXPECT_LE(law.qdot().cwiseAbs().maxCoeff(), e.max_speed + 1e-12);
}

TEST(PlanarBaseJacobian, IsTheMomentumBaseRateColumnByColumn) {
  const Scenario s = editedScenario("ee_tracking");
  Evaluated ev(s);
  ev.at(s.q_initial);
  Eigen::MatrixXd Jb(3, ev.m.n);
  dyn::planarBaseJacobian(ev.ws, Jb);
  for (int j = 0; j < ev.m.n; ++j) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(ev.m.n, j);
    const Eigen::Vector3d b = dyn::planarBaseRateFromMomentum(ev.ws, e, dyn::Vec6::Zero());
    EXPECT_LT((Jb.col(j) - b).norm(), 1e-12 * (1 + b.norm())) << j;
  }
}

// The refusal's message for the shipped line edited by `edit`, or "" when accepted.
std::string refusal(const std::function<void(YAML::Node&)>& edit) {
  try {
    editedScenario("ee_tracking", edit);
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "control.end_effector.line") << e.what();
    return e.what();
  }
  return "";
}

TEST(EeFeasibility, LinesThatCannotBeTrackedAreRefusedAtLoadWithTheirReason) {
  // Out of reach: 0.25 m outward from an almost stretched arm.
  std::string e = refusal([](YAML::Node& n) {
    n["initial"]["q_deg"] = YAML::Load("{A: 0, B: 5, C: 5, D: 5}");
    n["control"]["end_effector"]["line"] = YAML::Load("{length: 0.25, direction_deg: 0}");
  });
  EXPECT_NE(e.find("leaves the reachable workspace at s = "), std::string::npos) << e;
  // Into the firmware's 85 deg rule.
  e = refusal([](YAML::Node& n) {
    n["initial"]["q_deg"] = YAML::Load("{A: 0, B: 80, C: 82, D: 82}");
    n["control"]["end_effector"]["null_space"] = YAML::Load("{gain: 0}");
  });
  EXPECT_NE(e.find("firmware limit"), std::string::npos) << e;
  // Too fast for max_speed_deg_s.
  e = refusal([](YAML::Node& n) {
    n["control"]["end_effector"]["line"] =
        YAML::Load("{start: 1, duration: 1.0, length: 0.2, direction_deg: -90}");
  });
  EXPECT_NE(e.find("lengthen the line's duration"), std::string::npos) << e;
  // The shipped line is accepted, and the check can be switched off.
  EXPECT_EQ(refusal({}), "");
  EXPECT_EQ(refusal([](YAML::Node& n) {
              n["control"]["end_effector"]["line"]["duration"] = 1.0;
              n["control"]["end_effector"]["feasibility"] = YAML::Load("{check: false}");
            }),
            "");
}

// A short fast line that main's check accepted and the loop then tracked at 3.19 mm (line 123
// of the property test's draw): the plan alone is within 0.07 mm of it, the drivers' lag is
// what the loop misses. It is refused for the predicted error, naming s; the same line with
// the servo ideal (no driver lag) is accepted. The singular_min refusal stays well below the
// damping's onset.
TEST(EeFeasibility, TheDriversLagIsPredictedAndALineTheLoopWouldMissIsRefused) {
  auto edit = [](const char* servo) {
    return [servo](YAML::Node& n) {
      n["initial"]["q_deg"] = YAML::Load("{A: -35.7, B: -23.0, C: -42.7, D: -36.5}");
      n["control"]["end_effector"]["line"] =
          YAML::Load("{start: 0.5, duration: 2.5, length: 0.038, direction_deg: 157.5}");
      n["control"]["end_effector"]["settle"] = 0.5;
      n["devices"]["servo"] = servo;
    };
  };
  const std::string why = refusal(edit("emulated"));
  EXPECT_NE(why.find("predicted to fall"), std::string::npos) << why;
  EXPECT_NE(why.find("at s = "), std::string::npos) << why;
  EXPECT_NE(why.find("drivers' lag"), std::string::npos) << why;
  // Without the drivers' lag in the scenario the prediction has nothing to add.
  const Scenario ideal = editedScenario("ee_tracking", edit("ideal"));
  const EePlan p = planEeLine(eeOf(ideal), ideal);
  EXPECT_TRUE(p.feasible()) << p.reason;
  const Scenario shipped = editedScenario("ee_tracking");
  const EeTrackingSpec& e = eeOf(shipped);
  EXPECT_LE(e.singular_min, 0.5 * e.damping_threshold);
}

// Issue 27's table: 0.15 m lines from three start poses that ran into the 5 cm abort on main
// (start pose, direction). Each is now refused at load or tracked within 2 mm.
TEST(EeFeasibility, TheIssuesDivergingLinesAreRefusedOrTracked) {
  test::MujocoWarningGuard guard;
  struct Case {
    const char* pose;
    double dir;
  };
  const Case cases[] = {{"{A: 20, B: 40, C: 50, D: 30}", 90},
                        {"{A: -15, B: 45, C: 30, D: 40}", 30},
                        {"{A: 0, B: 30, C: 30, D: 30}", 60}};
  for (const Case& c : cases) {
    auto edit = [&](YAML::Node& n) {
      n["initial"]["q_deg"] = YAML::Load(c.pose);
      n["control"]["end_effector"]["line"] = YAML::Load(
          fmt::format("{{start: 0.5, duration: 8, length: 0.15, direction_deg: {}}}", c.dir));
      n["control"]["end_effector"]["settle"] = 0.5;
    };
    const std::string why = refusal(edit);
    if (!why.empty()) {
      std::printf("refused: %s\n", why.c_str());
      continue;
    }
    const RunResult r = runInMemory(editedScenario("ee_tracking", edit));
    ASSERT_TRUE(r.complete) << c.pose << " " << c.dir << ": " << r.error;
    const double err = figure(loopReport(r, "end_effector"), "error_true_max_m");
    std::printf("%s at %g deg: tracked, max error %.3g mm\n", c.pose, c.dir, err * 1e3);
    EXPECT_LT(err, kEeMax) << c.pose << " " << c.dir;
  }
}

}  // namespace
}  // namespace fssim::control
