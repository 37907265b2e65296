// The base actuators in the analytic model against MuJoCo: the actuated testbed's joints driven
// along smooth trajectories (computed torque, base and wheel free), thrusters fired in an
// irregular pattern and the wheel torqued, RK4 at 1 ms. The drift propagator is given the
// recorded joints, the wheel's spin as an internal angular momentum (dyn::BaseWheel) and the
// thrusts as an external base wrench (dyn::ThrusterWrenches, switched at the steps); the base
// must agree within 1e-9 m / 1e-9 rad. Momentum bookkeeping: MuJoCo's total momentum changes
// by exactly the thrusters' integrated impulse, and the wheel's absolute spin by its motor's
// angular impulse.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mujoco_map.hpp"
#include "fssim/dynamics/thruster_wrenches.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"

namespace fssim::dyn {
namespace {

// Issue 17: trajectories within 1e-9 m / 1e-9 rad on ideal bearings; momentum change equal to
// the integrated impulse within 1e-9 relative.
constexpr double kPosTol = 1e-9;  // [m]
constexpr double kAngTol = 1e-9;  // [rad]
constexpr double kImpulseRelTol = 1e-9;
// MuJoCo's momentum in free space: its RK4 on the free joint's quaternion leaves 2e-10 rad of
// attitude error over the run here (the analytic model's is 1e-13), and the thrusts, fixed in
// B, turn with it: measured 1.3e-9 (P) and 2.3e-9 (L) relative.
constexpr double kMujocoFreeImpulseRelTol = 1e-8;

// Computed torque for the joints with base and wheel free: every RK4 stage sees the torques of
// its own state, including the thrusters' and the wheel motor's generalized forces.
struct Servo {
  std::vector<int> joint_dof, free_dof;
  Eigen::VectorXd q_start;
  double T = 3.0, kp = 400.0, kd = 40.0;
  Eigen::MatrixXd M;
};
Servo* g_servo = nullptr;

void desired(const Servo& s, int j, double t, double& q, double& v, double& a) {
  // Joint j swings by 0.4 (1 - cos) / 2 over T, phase-shifted per joint, then holds.
  const double amp = 0.4 * (j % 2 == 0 ? 1.0 : -0.7);
  const double w = M_PI / s.T;
  const double tc = std::clamp(t, 0.0, s.T);
  q = s.q_start[j] + amp * 0.5 * (1 - std::cos(w * tc));
  v = t < s.T ? amp * 0.5 * w * std::sin(w * tc) : 0.0;
  a = t < s.T ? amp * 0.5 * w * w * std::cos(w * tc) : 0.0;
}

void servoControl(const mjModel* m, mjData* d) {
  Servo& s = *g_servo;
  const int nv = m->nv;
  mj_fullM(m, s.M.data(), d->qM);
  // Generalized forces of the controls already set (thrusters, wheel): moment^T ctrl.
  Eigen::VectorXd f = Eigen::VectorXd::Zero(nv);
  for (int a = 0; a < m->nu; ++a)
    for (int v = 0; v < nv; ++v) f[v] += d->actuator_moment[a * nv + v] * d->ctrl[a];
  const Eigen::Map<const Eigen::VectorXd> c(d->qfrc_bias, nv);
  const int nj = static_cast<int>(s.joint_dof.size()), nf = static_cast<int>(s.free_dof.size());
  Eigen::VectorXd qdd(nj);
  for (int j = 0; j < nj; ++j) {
    double q, v, a;
    desired(s, j, d->time, q, v, a);
    const int dof = s.joint_dof[static_cast<std::size_t>(j)];
    qdd[j] =
        a + s.kd * (v - d->qvel[dof]) + s.kp * (q - d->qpos[m->jnt_qposadr[m->dof_jntid[dof]]]);
  }
  Eigen::MatrixXd Mff(nf, nf), Mfj(nf, nj), Mjf(nj, nf), Mjj(nj, nj);
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nf; ++b) Mff(a, b) = s.M(s.free_dof[a], s.free_dof[b]);
  for (int a = 0; a < nf; ++a)
    for (int b = 0; b < nj; ++b) Mfj(a, b) = Mjf(b, a) = s.M(s.free_dof[a], s.joint_dof[b]);
  for (int a = 0; a < nj; ++a)
    for (int b = 0; b < nj; ++b) Mjj(a, b) = s.M(s.joint_dof[a], s.joint_dof[b]);
  Eigen::VectorXd cf(nf), ff(nf), cj(nj), fj(nj);
  for (int a = 0; a < nf; ++a) {
    cf[a] = c[s.free_dof[a]];
    ff[a] = f[s.free_dof[a]];
  }
  for (int a = 0; a < nj; ++a) {
    cj[a] = c[s.joint_dof[a]];
    fj[a] = f[s.joint_dof[a]];
  }
  const Eigen::VectorXd af = Mff.llt().solve(ff - cf - Mfj * qdd);
  const Eigen::VectorXd tau = Mjf * af + Mjj * qdd + cj - fj;
  mju_zero(d->qfrc_applied, nv);
  for (int a = 0; a < nj; ++a) d->qfrc_applied[s.joint_dof[a]] = tau[a];
}

// Thruster k on at step i (an irregular pattern with a net impulse), and the wheel torque.
double thrustOf(int k, long i) {
  return ((i / 37 + 3 * k) % 7 == 0 || (i / 101 + k) % 11 == 0) ? 0.15 : 0.0;
}
double wheelTorqueAt(double t) { return 0.06 * std::sin(2.1 * t) + 0.02; }

struct Case {
  BearingModel bearing;
  const char* label;
};

void runCase(const Case& cs) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_actuated.yaml"));
  ModelOptions opt;
  opt.bearing = cs.bearing;
  opt.integrator = Integrator::RK4;
  opt.timestep = 0.001;
  const test::TestModel tm = test::compile(tb, opt);
  const mjModel* m = tm.get();
  const ModelIndex& mix = tm.cm->index();
  MjDataPtr d(mj_makeData(m));
  const Model model(tb, gravityFor(tb, cs.bearing));
  const ModelIndex& ix = mix;
  const bool planar = cs.bearing == BearingModel::Ideal;

  // Start: base at rest, joints bent, the wheel already spinning.
  Eigen::VectorXd q0(model.n), qd0 = Eigen::VectorXd::Zero(model.n);
  q0 << 0.2, -0.5, 0.4, 0.3;
  const BasePose pose0 = planarPose(0.1, -0.05, 0.2, tb.base.com_height);
  stateToMujoco(ix, pose0, q0, Vec6::Zero(), qd0, d.get(), 0.2);
  const double Omega0 = 40.0;
  d->qvel[mix.wheel_dof] = Omega0;
  mj_forward(m, d.get());

  Servo servo;
  servo.q_start = q0;
  for (int v = 0; v < m->nv; ++v) {
    const bool joint = std::find(ix.link_dof.begin(), ix.link_dof.end(), v) != ix.link_dof.end();
    (joint ? servo.joint_dof : servo.free_dof).push_back(v);
  }
  servo.M.resize(m->nv, m->nv);
  g_servo = &servo;
  mjcb_control = servoControl;

  const double T = 3.0;
  const long steps = std::lround(T / m->opt.timestep);
  const int nt = 8;
  std::vector<double> t(static_cast<std::size_t>(steps + 1));
  Eigen::MatrixXd Q(model.n, steps + 1), Qd(model.n, steps + 1), W(1, steps + 1), Wd(1, steps + 1);
  Eigen::MatrixXd F(nt, steps);  // thrust over step i
  std::vector<BasePose> base(static_cast<std::size_t>(steps + 1));
  std::vector<double> yaw(static_cast<std::size_t>(steps + 1));
  std::vector<Eigen::Vector3d> P(static_cast<std::size_t>(steps + 1)), L_O(P.size());
  std::vector<double> h_abs(static_cast<std::size_t>(steps + 1));  // rotor spin, absolute
  double wheel_impulse = 0.0;
  Eigen::VectorXd qm(model.n), qmdot(model.n);
  Vec6 t0;
  for (long i = 0; i <= steps; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    stateFromMujoco(ix, d.get(), base[k], qm, t0, qmdot);
    t[k] = d->time;
    Q.col(i) = qm;
    Qd.col(i) = qmdot;
    W(0, i) = d->qpos[mix.wheel_qpos];
    Wd(0, i) = d->qvel[mix.wheel_dof];
    yaw[k] =
        planar ? d->qpos[ix.base_qpos + 2] : std::atan2(base[k].R_IB(1, 0), base[k].R_IB(0, 0));
    // MuJoCo's total momentum: P and L about the origin (from L about the CoM).
    Eigen::Vector3d Pk = Eigen::Vector3d::Zero(), Lk = Eigen::Vector3d::Zero();
    mjtNum vel[6];
    for (int b = 1; b < m->nbody; ++b) {
      mj_objectVelocity(m, d.get(), mjOBJ_BODY, b, vel, 0);
      const Eigen::Map<const Eigen::Vector3d> w(vel), v(vel + 3), x(d->xipos + 3 * b),
          I(m->body_inertia + 3 * b);
      const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R(d->ximat + 9 * b);
      Pk += m->body_mass[b] * v;
      Lk += R * I.cwiseProduct(R.transpose() * w) + m->body_mass[b] * x.cross(v);
    }
    P[k] = Pk;
    L_O[k] = Lk;
    // The rotor's absolute spin about base z: J_w (omega . z_B + Omega).
    const Eigen::Vector3d zB = base[k].R_IB.col(2);
    h_abs[k] = tb.base.actuators.wheel.inertia * (t0.head<3>().dot(zB) + d->qvel[mix.wheel_dof]);
    if (i == steps) break;
    for (int j = 0; j < nt; ++j) {
      F(j, i) = thrustOf(j, i);
      d->ctrl[mix.thruster_actuator[static_cast<std::size_t>(j)]] = F(j, i);
    }
    const double tau_w = wheelTorqueAt(d->time);
    d->ctrl[mix.wheel_actuator] = tau_w;
    wheel_impulse += tau_w * m->opt.timestep;
    mj_step(m, d.get());
  }
  mjcb_control = nullptr;
  g_servo = nullptr;
  test::expectNoMujocoWarnings(d.get());

  // The analytic prediction, switched at every step.
  const HermiteTrajectory traj(t, Q, Qd);
  const HermiteTrajectory wheel_traj(t, W, Wd);
  const double J_w = tb.base.actuators.wheel.inertia;
  BaseWheel wheel([&](double time) {
    Eigen::VectorXd a(1), ad(1);
    wheel_traj.evaluate(time, a, ad);
    return J_w * ad[0];
  });
  ThrusterWrenches thr(tb.base.actuators.thrusters);
  DriftOptions dopt;
  dopt.dof = planar ? BaseDof::Planar : BaseDof::Full;
  DriftTerms terms;
  terms.wrenches.push_back(&thr);
  terms.internal = &wheel;
  DriftPropagator prop(model, traj, dopt, terms);
  const Vec6 h0 = prop.momentum(0.0, pose0, Vec6::Zero());
  prop.start(0.0, pose0, 0.2, h0);
  double worst_p = 0.0, worst_a = 0.0;
  Eigen::Vector3d impulse_f = Eigen::Vector3d::Zero(), impulse_n = Eigen::Vector3d::Zero();
  std::vector<double> Fi(nt);
  DriftSample s;
  for (long i = 0; i < steps; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    for (int j = 0; j < nt; ++j) Fi[static_cast<std::size_t>(j)] = F(j, i);
    thr.setThrust(Fi);
    // Impulse of the step (about the origin) by Simpson's rule: the thrusts are fixed in B and
    // the base turns, so the trapezoid rule's O(dt^3) error per step would be ~1e-8 of the
    // impulse over the run; the mid-step pose comes from the propagator (thrusts held).
    const DriftSample mid = prop.advance(0.5 * (t[k] + t[k + 1]));
    const Vec6 wa = thr.baseWrench(base[k].R_IB), wm = thr.baseWrench(mid.pose.R_IB),
               wb = thr.baseWrench(base[k + 1].R_IB);
    const double h6 = (t[k + 1] - t[k]) / 6.0;
    impulse_f += h6 * (wa.tail<3>() + 4.0 * wm.tail<3>() + wb.tail<3>());
    impulse_n += h6 * (wa.head<3>() + base[k].p_I_B.cross(wa.tail<3>()) +
                       4.0 * (wm.head<3>() + mid.pose.p_I_B.cross(wm.tail<3>())) + wb.head<3>() +
                       base[k + 1].p_I_B.cross(wb.tail<3>()));
    s = prop.advance(t[k + 1]);
    worst_p = std::max(worst_p, (s.pose.p_I_B - base[k + 1].p_I_B).norm());
    worst_a = std::max(
        worst_a, std::abs(Eigen::AngleAxisd(s.pose.R_IB * base[k + 1].R_IB.transpose()).angle()));
    if (planar) worst_a = std::max(worst_a, std::abs(s.yaw - yaw[k + 1]));
  }
  const double moved = (base.back().p_I_B - pose0.p_I_B).norm();
  const Eigen::Vector3d dP = P.back() - P.front();
  // The wheel's spin is part of MuJoCo's L (its body) and of the analytic h_O (h_int).
  const Eigen::Vector3d dL = L_O.back() - L_O.front();
  std::printf(
      "[actuated drift vs MuJoCo, %s] base moved %.4g m; worst %.3g m %.3g rad; "
      "|impulse| %.4g N s, |dP - impulse| %.3g; |angular impulse| %.4g, |dL - it| %.3g; "
      "analytic |h_O(T) - h_O(0) - impulse| %.3g\n",
      cs.label, moved, worst_p, worst_a, impulse_f.norm(), (dP - impulse_f).norm(),
      impulse_n.norm(), (dL - impulse_n).norm(),
      (s.h_O.tail<3>() - h0.tail<3>() - impulse_f).norm());
  EXPECT_LT(worst_p, kPosTol) << cs.label;
  EXPECT_LT(worst_a, kAngTol) << cs.label;
  EXPECT_GT(moved, 1e-3) << cs.label;  // the thrusters did move the base
  // Momentum bookkeeping (planar: P_x, P_y, L_z; the table takes the rest).
  const int rows = planar ? 2 : 3;
  const double mj_tol = planar ? kImpulseRelTol : kMujocoFreeImpulseRelTol;
  EXPECT_LT((dP - impulse_f).head(rows).norm(), mj_tol * impulse_f.head(rows).norm());
  const Eigen::Vector3d eL = dL - impulse_n;
  const double eLn = planar ? std::abs(eL.z()) : eL.norm();
  const double nLn = planar ? std::abs(impulse_n.z()) : impulse_n.norm();
  EXPECT_LT(eLn, mj_tol * nLn) << cs.label;
  // The analytic model's momentum moved by the same impulse.
  EXPECT_LT((s.h_O.tail<3>() - h0.tail<3>() - impulse_f).head(rows).norm(),
            kImpulseRelTol * impulse_f.head(rows).norm());
  // The rotor's absolute spin changed by the motor's angular impulse (planar: exactly; 6-DOF:
  // its axis turns with the base, so only the planar case is a closed identity).
  if (planar) {
    EXPECT_NEAR(h_abs.back() - h_abs.front(), wheel_impulse,
                1e-12 * std::abs(wheel_impulse) + 1e-14);
  }
}

TEST(ActuatedDriftVsMujoco, IdealBearings) { runCase({BearingModel::Ideal, "ideal"}); }
TEST(ActuatedDriftVsMujoco, FreeSpace6Dof) { runCase({BearingModel::Free, "free 6-DOF"}); }

}  // namespace
}  // namespace fssim::dyn
