// The drift propagator with the bearing and table disturbances as its external wrenches
// (DisturbanceWrenches): reduces to the conserved-momentum propagator when nothing is on, and
// matches closed forms under a table tilt (uniform CoM acceleration) and uniform pad drag
// (exponential decay of a translation).
#include "fssim/compare/disturbance_wrenches.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fssim/devices/device_config.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace fssim::compare {
namespace {

// Integration tolerance of the checks: the propagators run at rtol 1e-12 over a few seconds.
constexpr double kIntegrationTol = 1e-9;

Testbed nominal() {
  return loadTestbed(std::string(FSSIM_SOURCE_DIR) + "/models/fss_marsman_nominal.yaml");
}

// Smooth motion of all four joints (different frequencies, so the base translates and turns).
dyn::FunctionTrajectory wavingJoints(int n) {
  return dyn::FunctionTrajectory(
      n, [n](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        for (int i = 0; i < n; ++i) {
          const double w = 0.7 + 0.3 * i, a = 0.4 / (1 + i);
          q[i] = a * std::sin(w * t) + 0.1 * i;
          qd[i] = a * w * std::cos(w * t);
        }
      });
}

dyn::FunctionTrajectory heldJoints(int n, double q0) {
  return dyn::FunctionTrajectory(
      n, [n, q0](double, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        q.setConstant(q0);
        qd.setZero();
        (void)n;
      });
}

std::vector<double> times(double T, int k) {
  std::vector<double> t;
  for (int i = 1; i <= k; ++i) t.push_back(T * i / k);
  return t;
}

// The propagator integrating the momentum under `dist`.
dyn::DriftPropagator disturbed(const dyn::Model& m, const dyn::JointTrajectory& traj,
                               DisturbanceWrenches& w, const dyn::DriftOptions& o) {
  return dyn::DriftPropagator(m, traj, o, dyn::DriftTerms{{&w}, nullptr});
}

TEST(DisturbedDrift, WithNothingOnMatchesConservedPropagatorPlanarAndFull) {
  const Testbed tb = nominal();
  const devices::DisturbanceModel off(tb, devices::DeviceConfig{});
  ASSERT_FALSE(off.active());
  for (const BearingModel bm : {BearingModel::Ideal, BearingModel::Free}) {
    const dyn::Model m(tb, dyn::gravityFor(tb, bm));
    const auto traj = wavingJoints(m.n);
    dyn::DriftOptions o;
    o.dof = bm == BearingModel::Free ? dyn::BaseDof::Full : dyn::BaseDof::Planar;
    dyn::DriftPropagator ref(m, traj, o);
    DisturbanceWrenches none(off, m);
    dyn::DriftPropagator dis = disturbed(m, traj, none, o);
    ASSERT_TRUE(dis.integratesMomentum());
    const dyn::BasePose pose0 = dyn::planarPose(0.1, -0.2, 0.3, tb.base.com_height);
    dyn::Vec6 t0 = dyn::Vec6::Zero();
    t0[2] = 0.05;
    t0[3] = 0.01;
    const dyn::Vec6 h = ref.momentum(0.0, pose0, t0);
    const auto T = times(4.0, 8);
    const auto a = ref.run(0.0, pose0, 0.3, h, T);
    const auto b = dis.run(0.0, pose0, 0.3, dis.momentum(0.0, pose0, t0), T);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_LT((a[k].pose.p_I_B - b[k].pose.p_I_B).norm(), kIntegrationTol) << toString(bm);
      EXPECT_LT((a[k].pose.R_IB - b[k].pose.R_IB).norm(), kIntegrationTol) << toString(bm);
    }
    // The base did move: the check is not trivially met.
    EXPECT_GT((a.back().pose.p_I_B - pose0.p_I_B).norm(), 1e-3);
    // Momentum unchanged without wrenches (free model: all six components).
    if (bm == BearingModel::Free) {
      EXPECT_LT((b.back().h_O - h).norm(), 1e-12);
    }
  }
}

TEST(DisturbedDrift, TableTiltAcceleratesTheSystemCentreOfMassUniformly) {
  const Testbed tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  devices::DeviceConfig cfg;
  cfg.tilt.angle = 200e-6;
  cfg.tilt.direction = 30.0 * M_PI / 180.0;
  const devices::DisturbanceModel dist(tb, cfg);
  const auto traj = wavingJoints(m.n);
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  DisturbanceWrenches w(dist, m);
  dyn::DriftPropagator p = disturbed(m, traj, w, o);
  const dyn::BasePose pose0 = dyn::planarPose(0.0, 0.0, 0.0, tb.base.com_height);
  dyn::Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  traj.evaluate(0.0, q, qd);
  // Start at rest: base twist that cancels the joints' momentum.
  const dyn::Vec6 h0 = dyn::Vec6::Zero();
  const double T = 5.0;
  const auto out = p.run(0.0, pose0, 0.0, h0, times(T, 5));
  dyn::forwardKinematics(m, pose0, q, ws);
  const Eigen::Vector3d c0 = dyn::systemCom(m, ws);
  const Eigen::Vector3d a = dist.tiltAcceleration();
  for (const auto& s : out) {
    traj.evaluate(s.t, q, qd);
    dyn::forwardKinematics(m, s.pose, q, ws);
    const Eigen::Vector3d c = dyn::systemCom(m, ws);
    const Eigen::Vector3d expect = c0 + 0.5 * a * s.t * s.t;
    EXPECT_LT((c - expect).head<2>().norm(), kIntegrationTol) << "t = " << s.t;
  }
  // Linear momentum M a T at the end.
  const Eigen::Vector3d P = out.back().h_O.tail<3>();
  EXPECT_NEAR(P.x(), m.total_mass * a.x() * T, 1e-12);
  EXPECT_NEAR(P.y(), m.total_mass * a.y() * T, 1e-12);
  EXPECT_GT(0.5 * a.norm() * T * T, 1e-3);  // the tilt moved the CoM by millimetres
}

TEST(DisturbedDrift, UniformPadDragDecaysATranslationExponentially) {
  // Every body's drag is m_b / tau and its pads' centroid is under its CoM, so the drag of a
  // translating system is -P / tau through the system CoM: v(t) = v0 exp(-t / tau).
  const Testbed tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  devices::DeviceConfig cfg;
  const double tau = 4.0;
  cfg.drag_time_constant = tau;
  const devices::DisturbanceModel dist(tb, cfg);
  const auto traj = heldJoints(m.n, 0.3);
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  DisturbanceWrenches w(dist, m);
  dyn::DriftPropagator p = disturbed(m, traj, w, o);
  const dyn::BasePose pose0 = dyn::planarPose(0.2, 0.1, 0.4, tb.base.com_height);
  dyn::Vec6 t0 = dyn::Vec6::Zero();
  const Eigen::Vector2d v0(0.03, -0.02);
  t0[3] = v0.x();
  t0[4] = v0.y();
  const dyn::Vec6 h = p.momentum(0.0, pose0, t0);
  const auto out = p.run(0.0, pose0, 0.4, h, times(6.0, 6));
  for (const auto& s : out) {
    const Eigen::Vector2d expect = pose0.p_I_B.head<2>() + v0 * tau * (1.0 - std::exp(-s.t / tau));
    EXPECT_LT((s.pose.p_I_B.head<2>() - expect).norm(), kIntegrationTol) << "t = " << s.t;
    EXPECT_NEAR(s.yaw, 0.4, kIntegrationTol) << "t = " << s.t;
    EXPECT_LT((s.t0.segment<2>(3) - v0 * std::exp(-s.t / tau)).norm(), kIntegrationTol);
  }
}

TEST(DisturbedDrift, RejectsMismatchedModels) {
  const Testbed tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  // A disturbance model of another testbed (one link fewer).
  Testbed shorter = tb;
  shorter.links.pop_back();
  shorter.arms[0].links.pop_back();
  validateTestbed(shorter);
  const devices::DisturbanceModel other(shorter, devices::DeviceConfig{});
  EXPECT_THROW(DisturbanceWrenches(other, m), std::invalid_argument);
}

}  // namespace
}  // namespace fssim::compare
