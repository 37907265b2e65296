// Base-drift propagator: closed-form single link on a free base, sampled (Hermite) input,
// non-zero momentum against forward dynamics, the frozen-attitude variant; its external-wrench
// term (constant force, pure couple, drag: closed forms) and internal momentum (wheel spin-up).
#include "fssim/dynamics/drift.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/drift_terms.hpp"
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
  return FunctionTrajectory(
      n, [=](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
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

// Joints held at `q0` (a frozen arm).
FunctionTrajectory heldJoints(int n, double q0) {
  return FunctionTrajectory(
      n, [q0](double, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        q.setConstant(q0);
        qd.setZero();
      });
}

// Every joint moving smoothly at its own frequency.
FunctionTrajectory wavingJoints(int n) {
  return FunctionTrajectory(n, [](double t, Eigen::Ref<Eigen::VectorXd> q,
                                  Eigen::Ref<Eigen::VectorXd> qd) {
    for (Eigen::Index i = 0; i < q.size(); ++i) {
      const double w = 0.7 + 0.3 * static_cast<double>(i), a = 0.4 / (1.0 + static_cast<double>(i));
      q[i] = a * std::sin(w * t);
      qd[i] = a * w * std::cos(w * t);
    }
  });
}

double bodyMass(const Model& m, int b) {
  return b == 0 ? m.base_mass : m.links[static_cast<std::size_t>(b - 1)].mass;
}

// The whole system with its joints frozen at their t = 0 values, at pose0: inertia about the
// vertical through its CoM (each body's I_zz plus m |r_b - c|_xy^2) and the CoM.
struct FrozenSystem {
  double Izz = 0.0;
  Eigen::Vector3d c0 = Eigen::Vector3d::Zero();
};
FrozenSystem frozenSystem(const Model& m, const JointTrajectory& traj, const BasePose& pose0) {
  Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  traj.evaluate(0.0, q, qd);
  forwardKinematics(m, pose0, q, ws);
  FrozenSystem sys;
  sys.c0 = systemCom(m, ws);
  for (int b = 0; b <= m.n; ++b) {
    const BodyState& bs = ws.body[static_cast<std::size_t>(b)];
    sys.Izz += bs.I_I(2, 2) + bodyMass(m, b) * (bs.r_I - sys.c0).head<2>().squaredNorm();
  }
  return sys;
}

// A force f(t) = f0 + f1 t at the base CoM and a couple n0 on body `couple_body` (a thruster).
class TestThruster final : public ExternalWrenches {
 public:
  Eigen::Vector3d f0 = Eigen::Vector3d::Zero(), f1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d n0 = Eigen::Vector3d::Zero();
  int couple_body = 0;
  void wrenches(double t, const Workspace&, std::span<Vec6> w) override {
    for (Vec6& wb : w) wb.setZero();
    w[0].tail<3>() = f0 + f1 * t;
    w[static_cast<std::size_t>(couple_body)].head<3>() += n0;
  }
};

// Linear drag f_b = -(m_b / tau) v_b on every body (at its CoM): the total is -P / tau.
class TestDrag final : public ExternalWrenches {
 public:
  TestDrag(const Model& m, double tau) : m_(m), tau_(tau) {}
  void wrenches(double, const Workspace& ws, std::span<Vec6> w) override {
    for (std::size_t b = 0; b < w.size(); ++b) {
      w[b].head<3>().setZero();
      w[b].tail<3>() = -(bodyMass(m_, static_cast<int>(b)) / tau_) * ws.body[b].v;
    }
  }

 private:
  const Model& m_;
  double tau_;
};

std::vector<double> outputTimes(double T, int k) {
  std::vector<double> t;
  for (int i = 1; i <= k; ++i) t.push_back(T * i / k);
  return t;
}

TEST(DriftWrenches, ForceOnAFrozenArmMovesTheCentreOfMassAsAPointMass) {
  // P = P0 + f0 t + f1 t^2 / 2, c = c0 + v0 t + f0 t^2 / (2 M) + f1 t^3 / (6 M), whatever the
  // rotation the force at the base (off the system CoM) causes. Random 3-D tree, 6-DOF, and the
  // nominal testbed in the plane.
  const Testbed random = test::randomTestbed(43, 5);
  const Testbed nominal = loadTestbed(test::testbedPath("fss_marsman_nominal"));
  for (const BaseDof dof : {BaseDof::Full, BaseDof::Planar}) {
    const Testbed& tb = dof == BaseDof::Full ? random : nominal;
    const Model m(tb, Eigen::Vector3d::Zero());
    const auto traj = heldJoints(m.n, 0.3);
    TestThruster thr;
    thr.f0 = Eigen::Vector3d(0.4, -0.3, dof == BaseDof::Full ? 0.2 : 0.0);
    const double T = 4.0;
    for (const double ramp : {0.0, 0.05}) {
      thr.f1 = ramp * Eigen::Vector3d(-1.0, 2.0, 0.0);
      DriftOptions opt;
      opt.dof = dof;
      DriftPropagator prop(m, traj, opt, DriftTerms{{&thr}, nullptr});
      ASSERT_TRUE(prop.integratesMomentum());
      const BasePose pose0 = planarPose(0.1, -0.2, 0.3, tb.base.com_height);
      Vec6 t0 = Vec6::Zero();
      t0[3] = 0.02;
      t0[4] = -0.01;
      const Vec6 h0 = prop.momentum(0.0, pose0, t0);
      const Eigen::Vector3d v0 = h0.tail<3>() / m.total_mass;
      const Eigen::Vector3d c0 = frozenSystem(m, traj, pose0).c0;
      Workspace ws(m);
      Eigen::VectorXd q(m.n), qd(m.n);
      traj.evaluate(0.0, q, qd);
      for (const DriftSample& s : prop.run(0.0, pose0, 0.3, h0, outputTimes(T, 4))) {
        const double t = s.t;
        const Eigen::Vector3d P = h0.tail<3>() + thr.f0 * t + thr.f1 * (t * t / 2);
        const Eigen::Vector3d c = c0 + v0 * t + thr.f0 * (t * t / (2 * m.total_mass)) +
                                  thr.f1 * (t * t * t / (6 * m.total_mass));
        forwardKinematics(m, s.pose, q, ws);
        const int rows = dof == BaseDof::Full ? 3 : 2;
        EXPECT_LT((s.h_O.tail<3>() - P).head(rows).norm(), kDriftTol) << "t = " << t;
        EXPECT_LT((systemCom(m, ws) - c).head(rows).norm(), kDriftTol) << "t = " << t;
      }
      // The force did move the centre of mass well beyond the tolerance.
      EXPECT_GT(thr.f0.norm() * T * T / (2 * m.total_mass), 1e6 * kDriftTol);
    }
  }
}

// The single-link system (z a principal axis), arm frozen at 0.7 rad, from rest at yaw 0.3,
// under `terms` that spin it up at a constant rate: for 5 s in both base models the yaw rate
// is spin(t) / Izz and yaw = 0.3 + int spin / Izz, with spin(t) = spin_rate t the angular
// momentum the terms hand the rigid bodies, about the CoM, which stays put. `check(prop, s)`
// adds checks per sample.
template <class Check>
void expectFrozenSpinUp(const DriftTerms& terms, double spin_rate, Check check) {
  const Testbed tb = singleLink(12, 0.22, 2.88, 0.04, 0.2, 0.195);
  const Model m(tb, Eigen::Vector3d::Zero());
  const auto traj = heldJoints(1, 0.7);
  for (const BaseDof dof : {BaseDof::Full, BaseDof::Planar}) {
    DriftOptions opt;
    opt.dof = dof;
    DriftPropagator prop(m, traj, opt, terms);
    const BasePose pose0 = planarPose(0.1, -0.2, 0.3, 0.25);
    const FrozenSystem sys = frozenSystem(m, traj, pose0);
    Workspace ws(m);
    Eigen::VectorXd q(1), qd(1);
    traj.evaluate(0.0, q, qd);
    const double T = 5.0;
    for (const DriftSample& s : prop.run(0.0, pose0, 0.3, Vec6::Zero(), outputTimes(T, 5))) {
      EXPECT_NEAR(s.t0[2], spin_rate * s.t / sys.Izz, kDriftTol) << "t = " << s.t;
      EXPECT_NEAR(s.yaw, 0.3 + spin_rate * s.t * s.t / (2 * sys.Izz), kDriftTol) << "t = " << s.t;
      forwardKinematics(m, s.pose, q, ws);
      EXPECT_LT((systemCom(m, ws) - sys.c0).norm(), kDriftTol) << "t = " << s.t;
      check(prop, s);
    }
    EXPECT_GT(std::abs(spin_rate) * T * T / (2 * sys.Izz), 0.1);  // it did turn, by radians
  }
}

TEST(DriftWrenches, PureCoupleOnAFrozenArmGrowsLzAndTurnsAboutTheCentreOfMass) {
  // A couple n about z on the link: L_z = n t, yaw = 0.3 + n t^2 / (2 Izz).
  TestThruster thr;
  thr.n0 = Eigen::Vector3d(0, 0, 0.03);
  thr.couple_body = 1;
  expectFrozenSpinUp(DriftTerms{{&thr}, nullptr}, thr.n0.z(),
                     [&](DriftPropagator&, const DriftSample& s) {
                       EXPECT_NEAR(s.h_O[2], thr.n0.z() * s.t, kDriftTol) << "t = " << s.t;
                     });
}

TEST(DriftWrenches, UniformDragDecaysTheMomentumOfAMovingArmExponentially) {
  // f_b = -(m_b / tau) v_b sums to -P / tau whatever the joints do: P = P0 exp(-t / tau) and
  // c = c0 + P0 tau (1 - exp(-t / tau)) / M. The wrench source sees the body twists.
  const Testbed tb = test::randomTestbed(44, 6);
  const Model m(tb, Eigen::Vector3d::Zero());
  const auto traj = wavingJoints(m.n);
  const double tau = 3.0;
  TestDrag drag(m, tau);
  DriftOptions opt;
  DriftPropagator prop(m, traj, opt, DriftTerms{{&drag}, nullptr});
  BasePose pose0;
  pose0.R_IB = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix();
  const Vec6 t0 = (Vec6() << 0.05, -0.02, 0.03, 0.04, -0.03, 0.02).finished();
  const Vec6 h0 = prop.momentum(0.0, pose0, t0);
  const Eigen::Vector3d c0 = frozenSystem(m, traj, pose0).c0;  // the CoM at t = 0
  Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  for (const DriftSample& s : prop.run(0.0, pose0, 0.0, h0, outputTimes(6.0, 6))) {
    const double decay = std::exp(-s.t / tau);
    EXPECT_LT((s.h_O.tail<3>() - h0.tail<3>() * decay).norm(), kDriftTol) << "t = " << s.t;
    traj.evaluate(s.t, q, qd);
    forwardKinematics(m, s.pose, q, ws);
    const Eigen::Vector3d c = c0 + h0.tail<3>() * tau * (1 - decay) / m.total_mass;
    EXPECT_LT((systemCom(m, ws) - c).norm(), kDriftTol) << "t = " << s.t;
    // The integrated momentum is the momentum of the integrated state.
    EXPECT_LT((prop.momentum(s.t, s.pose, s.t0) - s.h_O).norm(), kDriftTol) << "t = " << s.t;
  }
  EXPECT_GT(h0.tail<3>().norm(), 1e-2);
}

TEST(DriftWrenches, WithoutAnyWrenchTheIntegratedMomentumMatchesTheConservedOne) {
  const Testbed tb = test::randomTestbed(45, 5);
  const Model m(tb, Eigen::Vector3d::Zero());
  const auto traj = wavingJoints(m.n);
  TestThruster none;  // all zero
  for (const BaseDof dof : {BaseDof::Full, BaseDof::Planar}) {
    DriftOptions opt;
    opt.dof = dof;
    DriftPropagator conserved(m, traj, opt), integrated(m, traj, opt, DriftTerms{{&none}, nullptr});
    const BasePose pose0 = planarPose(0.1, -0.2, 0.3, tb.base.com_height);
    const Vec6 t0 = (Vec6() << 0, 0, 0.05, 0.01, 0, 0).finished();
    const Vec6 h = conserved.momentum(0.0, pose0, t0);
    const auto a = conserved.run(0.0, pose0, 0.3, h, outputTimes(4.0, 8));
    const auto b = integrated.run(0.0, pose0, 0.3, h, outputTimes(4.0, 8));
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_LT((a[k].pose.p_I_B - b[k].pose.p_I_B).norm(), kDriftTol);
      EXPECT_LT((a[k].pose.R_IB - b[k].pose.R_IB).norm(), kDriftTol);
      EXPECT_EQ(a[k].h_O, h);
      if (dof == BaseDof::Full) {
        EXPECT_EQ(b[k].h_O, h);  // zero rate: exactly constant
      }
    }
    EXPECT_GT((a.back().pose.p_I_B - pose0.p_I_B).norm(), 1e-3);  // the base did move
  }
}

TEST(DriftWrenches, RefusesTheFrozenAttitudeAndNullSources) {
  const Testbed tb = singleLink(12, 0.22, 2.88, 0.04, 0.2, 0.195);
  const Model m(tb, Eigen::Vector3d::Zero());
  const auto traj = heldJoints(1, 0.0);
  TestThruster thr;
  DriftOptions frozen;
  frozen.attitude = AttitudeMode::Frozen;
  EXPECT_THROW(DriftPropagator(m, traj, frozen, DriftTerms{{&thr}, nullptr}),
               std::invalid_argument);
  EXPECT_THROW(DriftPropagator(m, traj, DriftOptions{}, DriftTerms{{nullptr}, nullptr}),
               std::invalid_argument);
  const auto two = heldJoints(2, 0.0);
  EXPECT_THROW(DriftPropagator(m, two, DriftOptions{}), std::invalid_argument);
}

TEST(DriftWheel, SpinUpTurnsTheBaseAgainstTheWheel) {
  // A base wheel spun up to h_w(t) = hdot t: the total angular momentum stays zero, so the
  // system turns about its fixed CoM at yaw rate -h_w / Izz_total.
  const double hdot = 0.02;  // [N m]
  const BaseWheel wheel([hdot](double t) { return hdot * t; });
  expectFrozenSpinUp(DriftTerms{{}, &wheel}, -hdot, [](DriftPropagator& p, const DriftSample& s) {
    // The momentum of the state, wheel included, is still zero.
    EXPECT_LT(p.momentum(s.t, s.pose, s.t0).norm(), kDriftTol) << "t = " << s.t;
  });
}

}  // namespace
}  // namespace fssim::dyn
