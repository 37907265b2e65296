// Inverse and forward dynamics: FD(ID(udot)) = udot, external wrenches enter as J^T w, and a
// free-floating tree integrated without torques conserves momentum and energy.
#include "fssim/dynamics/inverse_dynamics.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/forward_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::dyn {
namespace {

constexpr double kSolveTol = 1e-10;  // relative, after a Cholesky solve of a (6+n) system

TEST(InverseDynamics, ForwardOfInverseIsIdentity) {
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u}) {
    const Testbed tb = test::randomTestbed(seed, 8);
    const Model m(tb, Eigen::Vector3d(0.3, -0.2, -9.81));
    Workspace ws(m);
    std::mt19937 g(seed);
    const auto s = test::randomState(g, m, false);
    forwardKinematics(m, s.pose, s.qm, ws);
    twists(m, s.t0, s.qmdot, ws);
    Wrenches w = Wrenches::Zero(6, m.n + 1);
    for (int b = 0; b <= m.n; ++b)
      for (int k = 0; k < 6; ++k) w(k, b) = test::uniform(g, -2, 2);
    Eigen::VectorXd tau(m.nv), udot(m.nv), udot_ref(m.nv);
    udot_ref << s.t0dot, s.qmddot;
    inverseDynamics(m, ws, s.t0dot, s.qmddot, &w, tau);
    forwardDynamics(m, ws, tau, &w, udot);
    EXPECT_LT(test::relDiff(udot, udot_ref), kSolveTol) << "seed " << seed;
    // ID = H udot + c with c the bias forces.
    Eigen::VectorXd c(m.nv);
    biasForces(m, ws, &w, c);
    EXPECT_LT(test::relDiff(ws.H * udot_ref + c, tau), 1e-12) << "seed " << seed;
  }
}

TEST(InverseDynamics, ExternalWrenchEntersThroughThePointJacobian) {
  const Testbed tb = test::randomTestbed(9, 7);
  const Model m(tb, Eigen::Vector3d::Zero());
  Workspace ws(m);
  std::mt19937 g(9);
  const auto s = test::randomState(g, m, false);
  forwardKinematics(m, s.pose, s.qm, ws);
  twists(m, s.t0, s.qmdot, ws);
  Eigen::VectorXd c0(m.nv), c1(m.nv);
  biasForces(m, ws, nullptr, c0);
  const int body = 5;
  Wrenches w = Wrenches::Zero(6, m.n + 1);
  w.col(body) << 0.4, -1.0, 0.3, 2.0, 1.5, -0.7;
  biasForces(m, ws, &w, c1);
  Eigen::MatrixXd J(6, m.nv);
  pointJacobian(m, ws, body, m.links[body - 1].com_L, J);
  EXPECT_LT(test::relDiff(c0 - c1, J.transpose() * w.col(body)), 1e-13);
}

// State of the free-floating tree and its time derivative from forward dynamics.
struct FreeState {
  Eigen::Vector3d p;
  Eigen::Quaterniond q;
  Eigen::VectorXd qm, u;
};

FreeState deriv(const Model& m, Workspace& ws, const FreeState& x, const Eigen::VectorXd& tau) {
  BasePose pose{x.q.normalized().toRotationMatrix(), x.p};
  forwardKinematics(m, pose, x.qm, ws);
  twists(m, x.u.head<6>(), x.u.tail(m.n), ws);
  FreeState d;
  const Eigen::Vector3d w = x.u.head<3>();
  d.p = x.u.segment<3>(3);
  d.q.w() = -0.5 * w.dot(x.q.vec());
  d.q.vec() = 0.5 * (x.q.w() * w + w.cross(x.q.vec()));
  d.qm = x.u.tail(m.n);
  d.u.resize(m.nv);
  forwardDynamics(m, ws, tau, nullptr, d.u);
  return d;
}

FreeState axpy(const FreeState& x, double h, const FreeState& d) {
  FreeState y;
  y.p = x.p + h * d.p;
  y.q.coeffs() = x.q.coeffs() + h * d.q.coeffs();
  y.qm = x.qm + h * d.qm;
  y.u = x.u + h * d.u;
  return y;
}

TEST(ForwardDynamics, TorqueFreeMotionConservesMomentumAndEnergy) {
  // RK4 at 1 ms over 1 s: local error ~ h^5, so invariants hold to ~1e-12 of their size.
  constexpr double kH = 1e-3;
  constexpr int kSteps = 1000;
  constexpr double kInvariantTol = 1e-9;  // relative, integration over 1000 RK4 steps
  for (const bool gravity : {false, true}) {
    const Testbed tb = test::randomTestbed(31, 6);
    const Eigen::Vector3d g_I = gravity ? Eigen::Vector3d(0, 0, -9.81) : Eigen::Vector3d::Zero();
    const Model m(tb, g_I);
    Workspace ws(m);
    std::mt19937 g(31);
    const auto s = test::randomState(g, m, false);
    FreeState x{s.pose.p_I_B, Eigen::Quaterniond(s.pose.R_IB), s.qm, Eigen::VectorXd(m.nv)};
    x.u << s.t0, s.qmdot;
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(m.nv);
    auto invariants = [&](const FreeState& y, Vec6& h, double& E, Eigen::Vector3d& P) {
      forwardKinematics(m, BasePose{y.q.normalized().toRotationMatrix(), y.p}, y.qm, ws);
      twists(m, y.u.head<6>(), y.u.tail(m.n), ws);
      h = momentumAbout(m, ws, Eigen::Vector3d::Zero());
      E = kineticEnergy(m, ws) + potentialEnergy(m, ws);
      P = h.tail<3>();
    };
    Vec6 h_start;
    double E_start;
    Eigen::Vector3d P_start;
    invariants(x, h_start, E_start, P_start);
    for (int k = 0; k < kSteps; ++k) {
      const FreeState k1 = deriv(m, ws, x, tau);
      const FreeState k2 = deriv(m, ws, axpy(x, kH / 2, k1), tau);
      const FreeState k3 = deriv(m, ws, axpy(x, kH / 2, k2), tau);
      const FreeState k4 = deriv(m, ws, axpy(x, kH, k3), tau);
      x = axpy(axpy(axpy(axpy(x, kH / 6, k1), kH / 3, k2), kH / 3, k3), kH / 6, k4);
      x.q.normalize();
    }
    Vec6 h_end;
    double E_end;
    Eigen::Vector3d P_end;
    invariants(x, h_end, E_end, P_end);
    const double T = kH * kSteps;
    EXPECT_NEAR(E_end, E_start, kInvariantTol * std::abs(E_start)) << "gravity " << gravity;
    if (!gravity) {
      EXPECT_LT((h_end - h_start).norm(), kInvariantTol * h_start.norm());
    } else {
      // Under gravity the linear momentum grows by M g T and the angular momentum about the
      // origin by the gravity moment's integral; check the linear part.
      EXPECT_LT((P_end - P_start - m.total_mass * g_I * T).norm(), kInvariantTol * m.total_mass * 9.81 * T);
    }
  }
}

}  // namespace
}  // namespace fssim::dyn
