// The drivers' lead's joint torques under a base wrench (driver_feedforward.hpp): given the
// wrench that holds the base still, w = S^T (H0m qddot + c_0) with the base at rest, the base's
// acceleration is zero and the joint torques are the fixed-base inverse dynamics of the motion,
// Hm qddot + c_m at base rate 0 (dyn::inverseDynamics, the recursive Newton-Euler pass: an
// independent evaluation of the same identity). Seeded random q, qdot, qddot (a quadratic
// trajectory, whose central differences are exact) over every shipped scenario's testbed.
// Fails while the lead's Coriolis terms take the free-floating base rate (a spinning base).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "control/control_test_util.hpp"
#include "control/driver_feedforward.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"

namespace fssim::control {
namespace {

constexpr int kCases = 20;         // random motions per testbed
constexpr double kTorqueTol = 1e-9;  // [N m per N m] rounding of the differences (h = 0.01 s)
constexpr double kAccelTol = 1e-9;   // [m/s^2, rad/s^2] the held base's acceleration

TEST(DriverFeedforward, TheWrenchThatHoldsTheBaseGivesTheFixedBaseInverseDynamics) {
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> q_u(-1.5, 1.5), qd_u(-1.0, 1.0), qdd_u(-2.0, 2.0);
  int checked = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = test::editedScenario(e.path().stem().string());
    const dyn::Model m(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal));
    dyn::Workspace ws(m);
    const int n = m.n;
    Eigen::VectorXd q0(n), qd(n), qdd(n), id(6 + n);
    DriverFeedforward ff(s, [&](double t, Eigen::VectorXd& q) {
      q = q0 + qd * t + 0.5 * qdd * t * t;
    });
    const dyn::Mat63 S = dyn::planarSelection();
    for (int k = 0; k < kCases; ++k) {
      for (int i = 0; i < n; ++i) {
        q0[i] = q_u(rng);
        qd[i] = qd_u(rng);
        qdd[i] = qdd_u(rng);
      }
      dyn::forwardKinematics(m, dyn::planarPose(0, 0, 0, m.base_com_height), q0, ws);
      dyn::twists(m, dyn::Vec6::Zero(), qd, ws);
      dyn::inverseDynamics(m, ws, dyn::Vec6::Zero(), qdd, nullptr, id);
      // The base wrench of that motion at rest (about r_0 in I; pose 0: I is B), planar.
      const Eigen::Vector3d w = S.transpose() * id.head<6>();
      const Eigen::VectorXd tau = ff.torques(0.0, &w);
      EXPECT_LT(ff.baseAcceleration().norm(), kAccelTol) << e.path().filename() << " case " << k;
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(tau[i], id[6 + i], kTorqueTol * (1.0 + std::abs(id[6 + i])))
            << e.path().filename() << " case " << k << " link " << i << " qdot " << qd.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

}  // namespace
}  // namespace fssim::control
