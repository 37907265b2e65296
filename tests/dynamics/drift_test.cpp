// Base-drift propagator: closed-form single link on a free base, sampled (Hermite) input,
// non-zero momentum against forward dynamics, and the frozen-attitude variant.
#include "fssim/dynamics/drift.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/kinematics.hpp"

namespace fssim::dyn {
namespace {

// The propagator's accuracy target on smooth inputs.
constexpr double kDriftTol = 1e-10;

// One revolute link (axis z) on a base: joint at (a, 0, 0) from the base CoM, link CoM at
// (b, 0, 0) from the joint; diagonal inertias, so the motion stays in the plane.
Testbed singleLink(double m0, double I0, double m1, double I1, double a, double b) {
  Testbed tb;
  tb.name = "single_link";
  tb.base.mass = m0;
  tb.base.inertia = Eigen::Vector3d(I0, I0, I0).asDiagonal();
  tb.base.footprint = Eigen::Vector3d(0.3, 0.3, 0.3);
  tb.base.com_height = 0.25;
  Link L;
  L.name = "A";
  L.arm = 0;
  L.mass = m1;
  L.inertia = Eigen::Vector3d(I1, I1, I1).asDiagonal();
  L.length = 2 * b;
  L.com = Eigen::Vector3d(b, 0, 0);
  L.lower = -M_PI / 2;
  L.upper = M_PI / 2;
  L.T_parent_joint.p = Eigen::Vector3d(a, 0, 0);
  tb.links.push_back(L);
  Arm arm;
  arm.name = "arm";
  arm.T_base_joint1 = L.T_parent_joint;
  arm.links = {0};
  tb.arms.push_back(arm);
  validateTestbed(tb);
  return tb;
}

// Smooth rest-to-rest joint motion from 0 to `amp` over [0, T].
FunctionTrajectory restToRest(int n, int joint, double amp, double T) {
  return FunctionTrajectory(n, [=](double t, Eigen::Ref<Eigen::VectorXd> q,
                                   Eigen::Ref<Eigen::VectorXd> qd) {
    q.setZero();
    qd.setZero();
    const double s = std::clamp(t / T, 0.0, 1.0);
    q[joint] = amp * 0.5 * (1 - std::cos(M_PI * s));
    qd[joint] = (t < 0 || t > T) ? 0.0 : amp * 0.5 * M_PI / T * std::sin(M_PI * s);
  });
}

TEST(Drift, SingleLinkOnAFreeBaseMatchesTheClosedForm) {
  const double m0 = 12, I0 = 0.22, m1 = 2.88, I1 = 0.04, a = 0.2, b = 0.195;
  const Testbed tb = singleLink(m0, I0, m1, I1, a, b);
  const Model m(tb, Eigen::Vector3d::Zero());
  const double T = 5.0, theta1 = 1.2;
  const auto traj = restToRest(1, 0, theta1, T);
  for (const BaseDof dof : {BaseDof::Full, BaseDof::Planar}) {
    DriftOptions opt;
    opt.dof = dof;
    DriftPropagator prop(m, traj, opt);
    const double psi0 = 0.3;
    const BasePose pose0 = planarPose(0.1, -0.2, psi0, 0.25);
    const auto out = prop.run(0.0, pose0, psi0, Vec6::Zero(), {T});
    // Zero angular momentum about the CoM, mu = m0 m1 / (m0 + m1):
    // dpsi/dtheta = -(P + Q cos) / (R + 2 Q cos), P = I1 + mu b^2, Q = mu a b,
    // R = I0 + I1 + mu (a^2 + b^2); integral via the tan(theta/2) substitution.
    const double mu = m0 * m1 / (m0 + m1);
    const double P = I1 + mu * b * b, Q = mu * a * b, R = I0 + I1 + mu * (a * a + b * b);
    auto F = [&](double th) {
      return 2 / std::sqrt(R * R - 4 * Q * Q) *
             std::atan(std::sqrt((R - 2 * Q) / (R + 2 * Q)) * std::tan(th / 2));
    };
    auto G = [&](double th) { return -(th / 2 + (P - R / 2) * F(th)); };
    const double psi1 = psi0 + G(theta1) - G(0.0);
    EXPECT_NEAR(out[0].yaw, psi1, kDriftTol) << (dof == BaseDof::Full ? "full" : "planar");
    // The system CoM stays put: r_0 = r_c - m1 / M d, d = a R(psi) e_x + b R(psi + theta) e_x.
    auto dvec = [&](double psi, double th) {
      return Eigen::Vector3d(a * std::cos(psi) + b * std::cos(psi + th),
                             a * std::sin(psi) + b * std::sin(psi + th), 0);
    };
    const Eigen::Vector3d rc = pose0.p_I_B + m1 / (m0 + m1) * dvec(psi0, 0.0);
    const Eigen::Vector3d r1 = rc - m1 / (m0 + m1) * dvec(psi1, theta1);
    EXPECT_LT((out[0].pose.p_I_B - r1).norm(), kDriftTol);
    // And the motion is planar: no tilt.
    EXPECT_NEAR(out[0].pose.R_IB(2, 2), 1.0, kDriftTol);
  }
}

TEST(Drift, SampledTrajectoryMatchesTheFunction) {
  const Testbed tb = test::randomTestbed(41, 6);
  const Model m(tb, Eigen::Vector3d::Zero());
  const double T = 2.0;
  const auto fn = restToRest(m.n, 2, 0.8, T);
  // Samples every 1 ms, as a run records them.
  const int K = 2001;
  std::vector<double> t(K);
  Eigen::MatrixXd Q(m.n, K), Qd(m.n, K);
  for (int k = 0; k < K; ++k) {
    t[static_cast<std::size_t>(k)] = T * k / (K - 1);
    Eigen::VectorXd q(m.n), qd(m.n);
    fn.evaluate(t[static_cast<std::size_t>(k)], q, qd);
    Q.col(k) = q;
    Qd.col(k) = qd;
  }
  const HermiteTrajectory sampled(t, Q, Qd);
  DriftOptions opt;
  DriftPropagator pf(m, fn, opt), ps(m, sampled, opt);
  BasePose pose0;
  pose0.p_I_B = Eigen::Vector3d(0.1, 0.2, 0.3);
  const Vec6 h = pf.momentum(0.0, pose0, (Vec6() << 0.1, -0.2, 0.3, 0.01, 0.02, -0.03).finished());
  const auto a = pf.run(0.0, pose0, 0.0, h, {T});
  const auto b = ps.run(0.0, pose0, 0.0, h, {T});
  // Hermite error ~ dt^4 q'''' / 384 ~ 1e-15 rad: the two agree to the integrator tolerance.
  EXPECT_LT((a[0].pose.p_I_B - b[0].pose.p_I_B).norm(), kDriftTol);
  EXPECT_LT((a[0].pose.R_IB - b[0].pose.R_IB).norm(), kDriftTol);
}

TEST(Drift, NonZeroMomentumIsConservedAlongTheRun) {
  const Testbed tb = test::randomTestbed(42, 7);
  const Model m(tb, Eigen::Vector3d::Zero());
  const double T = 3.0;
  const auto traj = restToRest(m.n, 4, -0.9, T);
  DriftOptions opt;
  DriftPropagator prop(m, traj, opt);
  BasePose pose0;
  pose0.R_IB = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Vec6 t0;
  t0 << 0.2, -0.1, 0.3, 0.05, -0.02, 0.01;
  const Vec6 h = prop.momentum(0.0, pose0, t0);
  const auto out = prop.run(0.0, pose0, 0.0, h, {1.0, 2.0, T});
  Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  for (const DriftSample& s : out) {
    traj.evaluate(s.t, q, qd);
    forwardKinematics(m, s.pose, q, ws);
    twists(m, s.t0, qd, ws);
    EXPECT_LT((momentumAbout(m, ws, Eigen::Vector3d::Zero()) - h).norm(), 1e-12 * h.norm());
  }
  // With momentum the base keeps moving after the joints stop: linear drift at P / M.
  const auto late = prop.run(0.0, pose0, 0.0, h, {T, T + 1.0});
  const Eigen::Vector3d com_v = h.tail<3>() / m.total_mass;
  traj.evaluate(T, q, qd);
  forwardKinematics(m, late[0].pose, q, ws);
  const Eigen::Vector3d c0 = systemCom(m, ws);
  forwardKinematics(m, late[1].pose, q, ws);
  const Eigen::Vector3d c1 = systemCom(m, ws);
  EXPECT_LT((c1 - c0 - com_v).norm(), kDriftTol);
}

TEST(Drift, FrozenAttitudeKeepsThePlanarYawButMisplacesTheBase) {
  const Testbed tb = singleLink(12, 0.22, 2.88, 0.04, 0.2, 0.195);
  const Model m(tb, Eigen::Vector3d::Zero());
  DriftOptions prop_opt, frozen_opt;
  prop_opt.dof = frozen_opt.dof = BaseDof::Planar;
  frozen_opt.attitude = AttitudeMode::Frozen;
  const BasePose pose0 = planarPose(0, 0, 0, 0.25);
  // The frozen variant ignores how the base's own rotation turns the arm in I.
  {
    const auto traj = restToRest(1, 0, 1.2, 5.0);
    DriftPropagator a(m, traj, prop_opt), b(m, traj, frozen_opt);
    const auto pa = a.run(0, pose0, 0, Vec6::Zero(), {5.0});
    const auto pb = b.run(0, pose0, 0, Vec6::Zero(), {5.0});
    // Yaw is the same: for a single planar joint H is independent of the base yaw, so only the
    // translation differs (the frozen variant keeps the arm's direction fixed in I).
    EXPECT_NEAR(pa[0].yaw, pb[0].yaw, kDriftTol);
    EXPECT_GT((pa[0].pose.p_I_B - pb[0].pose.p_I_B).norm(), 1e-4);
  }
}

}  // namespace
}  // namespace fssim::dyn
