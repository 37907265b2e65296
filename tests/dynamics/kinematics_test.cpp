// Kinematics: twist propagation (Eq. 15-18) against the recursive twists, point Jacobians and
// body angular velocities against central differences of the forward kinematics, CoM.
#include "fssim/dynamics/kinematics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace fssim::dyn {
namespace {

// Central differences with step h: truncation ~h^2, round-off ~1e-16/h.
constexpr double kFdStep = 1e-6;
constexpr double kFdTol = 1e-8;
// Pure algebra (a few hundred flops on O(1) numbers).
constexpr double kAlgebraTol = 1e-13;

// Moves the configuration by `eps` along u = [t0; qmdot] (base attitude by the exponential map
// of omega_0 in I).
void advance(const test::RandomState& s, double eps, BasePose& pose, Eigen::VectorXd& qm) {
  const Eigen::Vector3d w = s.t0.head<3>();
  pose.R_IB = Eigen::AngleAxisd(eps * w.norm(), w.normalized()).toRotationMatrix() * s.pose.R_IB;
  pose.p_I_B = s.pose.p_I_B + eps * s.t0.tail<3>();
  qm = s.qm + eps * s.qmdot;
}

Eigen::Vector3d rotationLog(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

TEST(Kinematics, TwistPropagationMatchesEquation15) {
  const Testbed tb = test::randomTestbed(11, 9);
  const Model m(tb, Eigen::Vector3d::Zero());
  Workspace ws(m);
  std::mt19937 g(5);
  const auto s = test::randomState(g, m, false);
  forwardKinematics(m, s.pose, s.qm, ws);
  twists(m, s.t0, s.qmdot, ws);
  for (int i = 0; i < m.n; ++i) {
    const int p = m.links[static_cast<std::size_t>(i)].parent + 1;
    const Mat6 B = twistPropagation(ws.body[static_cast<std::size_t>(i + 1)].r_I,
                                    ws.body[static_cast<std::size_t>(p)].r_I);
    const Vec6 t = B * bodyTwist(ws, p) + jointTwistVector(m, ws, i) * s.qmdot[i];
    EXPECT_LT((t - bodyTwist(ws, i + 1)).norm(), kAlgebraTol) << "link " << i;
    // B_i0 composes along the chain: B_i0 = B_ip B_p0.
    const Mat6 Bi0 = baseTwistPropagation(ws, i + 1);
    EXPECT_LT((Bi0 - B * baseTwistPropagation(ws, p)).norm(), kAlgebraTol);
  }
  // P0 maps [omega_B; rdot] to t0.
  Vec6 tb_body;
  tb_body << s.pose.R_IB.transpose() * s.t0.head<3>(), s.t0.tail<3>();
  EXPECT_LT((velocityTransformation(ws) * tb_body - s.t0).norm(), kAlgebraTol);
}

TEST(Kinematics, PointJacobianMatchesCentralDifferences) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const Testbed tb = test::randomTestbed(seed, 8);
    const Model m(tb, Eigen::Vector3d::Zero());
    Workspace ws(m);
    std::mt19937 g(seed + 100);
    const auto s = test::randomState(g, m, false);
    Eigen::MatrixXd J(6, m.nv);
    Eigen::VectorXd u(m.nv);
    u << s.t0, s.qmdot;
    for (int b = 0; b <= m.n; ++b) {
      const Eigen::Vector3d p_L(0.1, -0.05, 0.07);
      forwardKinematics(m, s.pose, s.qm, ws);
      pointJacobian(m, ws, b, p_L, J);
      twists(m, s.t0, s.qmdot, ws);
      const Vec6 tw = J * u;
      // The CoM column block reproduces the recursive body twist at the CoM.
      Eigen::Vector3d com_L = b == 0 ? Eigen::Vector3d::Zero()
                                     : m.links[static_cast<std::size_t>(b - 1)].com_L;
      Eigen::MatrixXd Jc(6, m.nv);
      pointJacobian(m, ws, b, com_L, Jc);
      EXPECT_LT((Jc * u - bodyTwist(ws, b)).norm(), kAlgebraTol);
      BasePose pp, pm;
      Eigen::VectorXd qp, qmn;
      advance(s, kFdStep, pp, qp);
      advance(s, -kFdStep, pm, qmn);
      forwardKinematics(m, pp, qp, ws);
      const Eigen::Vector3d xp = pointPosition(ws, b, p_L);
      const Eigen::Matrix3d Rp = ws.body[static_cast<std::size_t>(b)].R_IL;
      forwardKinematics(m, pm, qmn, ws);
      const Eigen::Vector3d xm = pointPosition(ws, b, p_L);
      const Eigen::Matrix3d Rm = ws.body[static_cast<std::size_t>(b)].R_IL;
      const Eigen::Vector3d v_fd = (xp - xm) / (2 * kFdStep);
      const Eigen::Vector3d w_fd = rotationLog(Rp * Rm.transpose()) / (2 * kFdStep);
      EXPECT_LT((v_fd - tw.tail<3>()).norm(), kFdTol) << "seed " << seed << " body " << b;
      EXPECT_LT((w_fd - tw.head<3>()).norm(), kFdTol) << "seed " << seed << " body " << b;
    }
  }
}

TEST(Kinematics, SystemComIsMassWeightedAndMomentumIsMassTimesComVelocity) {
  const Testbed tb = test::randomTestbed(21, 7);
  const Model m(tb, Eigen::Vector3d::Zero());
  Workspace ws(m);
  std::mt19937 g(7);
  const auto s = test::randomState(g, m, false);
  forwardKinematics(m, s.pose, s.qm, ws);
  const Eigen::Vector3d c = systemCom(m, ws);
  twists(m, s.t0, s.qmdot, ws);
  const Vec6 h = momentumAbout(m, ws, Eigen::Vector3d::Zero());
  // d/dt of the CoM by central differences equals P / M.
  BasePose pp, pm;
  Eigen::VectorXd qp, qmn;
  advance(s, kFdStep, pp, qp);
  advance(s, -kFdStep, pm, qmn);
  forwardKinematics(m, pp, qp, ws);
  const Eigen::Vector3d cp = systemCom(m, ws);
  forwardKinematics(m, pm, qmn, ws);
  const Eigen::Vector3d cm = systemCom(m, ws);
  EXPECT_LT(((cp - cm) / (2 * kFdStep) - h.tail<3>() / m.total_mass).norm(), kFdTol);
  // Angular momentum about another point: L_A = L_O - A x P.
  forwardKinematics(m, s.pose, s.qm, ws);
  twists(m, s.t0, s.qmdot, ws);
  const Eigen::Vector3d A(0.3, -0.2, 0.5);
  const Vec6 hA = momentumAbout(m, ws, A);
  EXPECT_LT((hA.head<3>() - (h.head<3>() - A.cross(h.tail<3>()))).norm(), kAlgebraTol);
  EXPECT_NEAR(c.norm(), systemCom(m, ws).norm(), kAlgebraTol);
}

TEST(Kinematics, NominalArmIsStraightAtZero) {
  const Testbed tb = loadTestbed(test::testbedPath("fss_marsman_nominal"));
  const Model m(tb, gravityFor(tb, BearingModel::Ideal));
  Workspace ws(m);
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(m.n);
  forwardKinematics(m, planarPose(0, 0, 0, 0.25), q, ws);
  // Joint i at 0.2 + 0.39 i along x, 0.13 m below the base CoM (docs/NOTATION.md).
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Vector3d l = ws.body[static_cast<std::size_t>(i + 1)].l_I;
    EXPECT_NEAR(l.x(), 0.2 + 0.39 * i, kAlgebraTol);
    EXPECT_NEAR(l.y(), 0.0, kAlgebraTol);
    EXPECT_NEAR(l.z(), 0.25 - 0.13, kAlgebraTol);
  }
}

}  // namespace
}  // namespace fssim::dyn
