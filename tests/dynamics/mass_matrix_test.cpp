// Generalized inertia: symmetric positive definite, equal to inverse-dynamics responses to unit
// accelerations, to the kinetic energy and momentum it implies; dH/dt = C + C^T.
#include "fssim/dynamics/mass_matrix.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace fssim::dyn {
namespace {

constexpr double kAlgebraTol = 1e-12;  // relative, O(100) flops on O(1)-O(10) numbers
constexpr double kFdStep = 1e-6;
constexpr double kFdTol = 1e-7;        // relative, central differences

std::vector<Testbed> cases() {
  std::vector<Testbed> v;
  for (unsigned seed : {1u, 2u, 3u, 4u}) v.push_back(test::randomTestbed(seed, 8));
  v.push_back(loadTestbed(test::testbedPath("fss_marsman_branching")));
  return v;
}

TEST(MassMatrix, SymmetricPositiveDefinite) {
  for (const Testbed& tb : cases()) {
    const Model m(tb, Eigen::Vector3d::Zero());
    Workspace ws(m);
    std::mt19937 g(3);
    const auto s = test::randomState(g, m, false);
    forwardKinematics(m, s.pose, s.qm, ws);
    massMatrix(m, ws);
    EXPECT_LT(test::relDiff(ws.H, ws.H.transpose()), kAlgebraTol) << tb.name;
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(ws.H).eigenvalues();
    EXPECT_GT(ev.minCoeff(), 0.0) << tb.name;
    // H0 carries the total mass and the system CoM: H0 = [[., [h]x], [.., M 1]].
    EXPECT_NEAR(ws.H(3, 3), m.total_mass, kAlgebraTol * m.total_mass);
    const Eigen::Vector3d h(ws.H(2, 4), ws.H(0, 5), ws.H(1, 3));
    EXPECT_LT((h / m.total_mass - (systemCom(m, ws) - s.pose.p_I_B)).norm(), kAlgebraTol);
  }
}

TEST(MassMatrix, ColumnsAreInverseDynamicsOfUnitAccelerations) {
  for (const Testbed& tb : cases()) {
    const Model m(tb, Eigen::Vector3d::Zero());  // no gravity, zero velocity: ID = H udot
    Workspace ws(m);
    std::mt19937 g(4);
    const auto s = test::randomState(g, m, false);
    forwardKinematics(m, s.pose, s.qm, ws);
    massMatrix(m, ws);
    twists(m, Vec6::Zero(), Eigen::VectorXd::Zero(m.n), ws);
    Eigen::VectorXd tau(m.nv), qdd(m.n);
    for (int k = 0; k < m.nv; ++k) {
      Vec6 a0 = Vec6::Zero();
      qdd.setZero();
      if (k < 6) a0[k] = 1.0; else qdd[k - 6] = 1.0;
      inverseDynamics(m, ws, a0, qdd, nullptr, tau);
      EXPECT_LT(test::relDiff(tau, ws.H.col(k)), kAlgebraTol) << tb.name << " column " << k;
    }
  }
}

TEST(MassMatrix, KineticEnergyAndMomentum) {
  for (const Testbed& tb : cases()) {
    const Model m(tb, Eigen::Vector3d::Zero());
    Workspace ws(m);
    std::mt19937 g(5);
    const auto s = test::randomState(g, m, false);
    forwardKinematics(m, s.pose, s.qm, ws);
    massMatrix(m, ws);
    twists(m, s.t0, s.qmdot, ws);
    Eigen::VectorXd u(m.nv);
    u << s.t0, s.qmdot;
    const double T = 0.5 * u.dot(ws.H * u);
    EXPECT_NEAR(kineticEnergy(m, ws), T, kAlgebraTol * T);
    // Momentum about the base CoM = H0 t0 + H0m qmdot (armature excluded, docs/NOTATION.md).
    const Vec6 h0 = H0(ws) * s.t0 + H0m(ws) * s.qmdot;
    EXPECT_LT(test::relDiff(momentumAbout(m, ws, s.pose.p_I_B), h0), kAlgebraTol);
    // Momentum conservation solve reproduces t0 from that momentum.
    EXPECT_LT(test::relDiff(baseTwistFromMomentum(ws, s.qmdot, h0), s.t0), 1e-10);
  }
}

TEST(MassMatrix, TimeDerivativeIsCPlusCTranspose) {
  for (const Testbed& tb : cases()) {
    const Model m(tb, Eigen::Vector3d::Zero());
    Workspace ws(m);
    std::mt19937 g(6);
    const auto s = test::randomState(g, m, false);
    const Eigen::Vector3d w = s.t0.head<3>();
    auto Hat = [&](double eps) {
      BasePose p;
      p.R_IB = Eigen::AngleAxisd(eps * w.norm(), w.normalized()).toRotationMatrix() * s.pose.R_IB;
      p.p_I_B = s.pose.p_I_B + eps * s.t0.tail<3>();
      const Eigen::VectorXd q = s.qm + eps * s.qmdot;
      forwardKinematics(m, p, q, ws);
      massMatrix(m, ws);
      return Eigen::MatrixXd(ws.H);
    };
    const Eigen::MatrixXd Hdot = (Hat(kFdStep) - Hat(-kFdStep)) / (2 * kFdStep);
    forwardKinematics(m, s.pose, s.qm, ws);
    twists(m, s.t0, s.qmdot, ws);
    coriolisMatrix(m, ws);
    EXPECT_LT(test::relDiff(ws.C + ws.C.transpose(), Hdot), kFdTol) << tb.name;
    // C u is the velocity part of the bias forces (no gravity here).
    Eigen::VectorXd c(m.nv), u(m.nv);
    u << s.t0, s.qmdot;
    biasForces(m, ws, nullptr, c);
    EXPECT_LT(test::relDiff(ws.C * u, c), kAlgebraTol) << tb.name;
  }
}

TEST(MassMatrix, GeneralizedJacobianGivesTheEndEffectorTwistUnderZeroMomentum) {
  const Testbed tb = loadTestbed(test::testbedPath("fss_marsman_branching"));
  const Model m(tb, Eigen::Vector3d::Zero());
  Workspace ws(m);
  std::mt19937 g(8);
  const auto s = test::randomState(g, m, false);
  forwardKinematics(m, s.pose, s.qm, ws);
  massMatrix(m, ws);
  const int ee = m.linkIndex("D") + 1;
  const Eigen::Vector3d p_L(m.links[static_cast<std::size_t>(ee - 1)].length, 0, 0);
  Eigen::MatrixXd Js(6, m.n), J(6, m.nv);
  generalizedJacobian(m, ws, ee, p_L, Js);
  pointJacobian(m, ws, ee, p_L, J);
  const Vec6 t0 = baseTwistFromMomentum(ws, s.qmdot, Vec6::Zero());
  Eigen::VectorXd u(m.nv);
  u << t0, s.qmdot;
  EXPECT_LT(test::relDiff(Js * s.qmdot, J * u), 1e-10);
}

}  // namespace
}  // namespace fssim::dyn
