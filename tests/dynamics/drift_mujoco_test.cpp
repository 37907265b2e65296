// The drift propagator against MuJoCo: the generated model's joint is driven along a smooth
// trajectory (computed torque with PD correction, RK4 at 1 ms, as the integrator note
// requires for checks at the 1e-6 level); the recorded joint samples go to the propagator and
// the base pose is compared over time.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <cstdio>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mujoco_map.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/test_model.hpp"

namespace fssim::dyn {
namespace {

// Issue 3: final base error after a 5-s single-joint maneuver of the nominal testbed.
constexpr double kPosTol = 1e-6;  // [m]
constexpr double kYawTol = 1e-6;  // [rad]

// Computed-torque servo: joint `joint` follows 0 -> amp with a 1 - cos profile over T, the
// others hold their start; base forces are zero (free floating). Called by MuJoCo at each
// forward evaluation, so every RK4 stage sees the torque of its own state.
struct Servo {
  int joint_dof = 0, nb = 3;  // driven dof; number of base dofs
  double amp = 1.0, T = 5.0, kp = 400.0, kd = 40.0;
  Eigen::VectorXd q_start;
  Eigen::MatrixXd M;
};
Servo* g_servo = nullptr;

void servoControl(const mjModel* m, mjData* d) {
  Servo& s = *g_servo;
  const int nv = m->nv, nb = s.nb, nj = nv - nb;
  mj_fullM(m, s.M.data(), d->qM);  // row-major; M is symmetric
  const double t = std::clamp(d->time, 0.0, s.T);
  const double w = M_PI / s.T;
  Eigen::VectorXd qdd(nj);
  for (int j = 0; j < nj; ++j) {
    const int dof = nb + j;
    double qd = s.q_start[j], vd = 0.0, ad = 0.0;
    if (dof == s.joint_dof) {
      qd += s.amp * 0.5 * (1 - std::cos(w * t));
      vd = d->time < s.T ? s.amp * 0.5 * w * std::sin(w * t) : 0.0;
      ad = d->time < s.T ? s.amp * 0.5 * w * w * std::cos(w * t) : 0.0;
    }
    qdd[j] = ad + s.kd * (vd - d->qvel[dof]) + s.kp * (qd - d->qpos[m->jnt_qposadr[m->dof_jntid[dof]]]);
  }
  const Eigen::Map<const Eigen::VectorXd> c(d->qfrc_bias, nv);
  const Eigen::MatrixXd Mbb = s.M.topLeftCorner(nb, nb), Mbj = s.M.topRightCorner(nb, nj);
  const Eigen::VectorXd abase = Mbb.llt().solve(-(Mbj * qdd + c.head(nb)));
  const Eigen::VectorXd tau =
      s.M.bottomLeftCorner(nj, nb) * abase + s.M.bottomRightCorner(nj, nj) * qdd + c.tail(nj);
  for (int k = 0; k < nb; ++k) d->qfrc_applied[k] = 0.0;
  for (int j = 0; j < nj; ++j) d->qfrc_applied[nb + j] = tau[j];
}

struct DriftCase {
  BearingModel bearing;
  Vec6 t0_start;  // initial base twist (ours); planar for ideal
  const char* label;
};

void runCase(const DriftCase& dc) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::testbedPath("fss_marsman_nominal"));
  ModelOptions opt;
  opt.bearing = dc.bearing;
  opt.integrator = Integrator::RK4;
  opt.timestep = 0.001;
  const test::TestModel mj = test::compile(tb, opt);
  MjDataPtr d(mj_makeData(mj.get()));
  const Model m(tb, gravityFor(tb, dc.bearing));
  const ModelIndex& ix = mj.cm->index();
  const bool planar = dc.bearing == BearingModel::Ideal;

  // Start: base at rest pose (or moving), joints at a bent configuration.
  Eigen::VectorXd q0(m.n), qd0 = Eigen::VectorXd::Zero(m.n);
  q0 << 0.0, 0.3, -0.4, 0.2;
  const BasePose pose0 = planarPose(0.1, -0.05, 0.2, tb.base.com_height);
  stateToMujoco(ix, pose0, q0, dc.t0_start, qd0, d.get(), 0.2);

  Servo servo;
  servo.nb = planar ? 3 : 6;
  servo.joint_dof = ix.link_dof[0];
  servo.q_start = q0;
  servo.M.resize(mj->nv, mj->nv);
  g_servo = &servo;
  mjcb_control = servoControl;

  // Record (t, q, qdot) and the base at every step for 5 s.
  const double T = 5.0;
  const int steps = static_cast<int>(std::lround(T / mj->opt.timestep));
  std::vector<double> t(static_cast<std::size_t>(steps + 1));
  Eigen::MatrixXd Q(m.n, steps + 1), Qd(m.n, steps + 1);
  std::vector<BasePose> base(static_cast<std::size_t>(steps + 1));
  std::vector<double> yaw_mj(static_cast<std::size_t>(steps + 1));
  Eigen::VectorXd qm(m.n), qmdot(m.n);
  Vec6 t0;
  for (int k = 0; k <= steps; ++k) {
    if (k > 0) mj_step(mj.get(), d.get());
    stateFromMujoco(ix, d.get(), base[static_cast<std::size_t>(k)], qm, t0, qmdot);
    t[static_cast<std::size_t>(k)] = d->time;
    Q.col(k) = qm;
    Qd.col(k) = qmdot;
    yaw_mj[static_cast<std::size_t>(k)] =
        planar ? d->qpos[ix.base_qpos + 2]
               : std::atan2(base[static_cast<std::size_t>(k)].R_IB(1, 0),
                            base[static_cast<std::size_t>(k)].R_IB(0, 0));
  }
  mjcb_control = nullptr;
  g_servo = nullptr;
  test::expectNoMujocoWarnings(d.get());
  // The joint did move about 1 rad.
  ASSERT_NEAR(Q(0, steps) - q0[0], 1.0, 1e-3);

  const HermiteTrajectory traj(t, Q, Qd);
  DriftOptions dopt;
  dopt.dof = planar ? BaseDof::Planar : BaseDof::Full;
  DriftPropagator prop(m, traj, dopt);
  const Vec6 h = prop.momentum(0.0, pose0, dc.t0_start);
  std::vector<double> times;
  for (int k = 500; k <= steps; k += 500) times.push_back(t[static_cast<std::size_t>(k)]);
  const auto out = prop.run(0.0, pose0, 0.2, h, times);

  double worst_p = 0, worst_a = 0;
  for (std::size_t i = 0; i < out.size(); ++i) {
    const std::size_t k = static_cast<std::size_t>(500 * (i + 1));
    worst_p = std::max(worst_p, (out[i].pose.p_I_B - base[k].p_I_B).norm());
    const Eigen::AngleAxisd dR(out[i].pose.R_IB * base[k].R_IB.transpose());
    worst_a = std::max(worst_a, std::abs(dR.angle()));
    if (planar) worst_a = std::max(worst_a, std::abs(out[i].yaw - yaw_mj[k]));
  }
  const BasePose& end_mj = base.back();
  const double dp = (out.back().pose.p_I_B - end_mj.p_I_B).norm();
  const double da = std::abs(Eigen::AngleAxisd(out.back().pose.R_IB * end_mj.R_IB.transpose()).angle());

  // The thesis-style frozen attitude, reported beside it.
  DriftOptions fopt = dopt;
  fopt.attitude = AttitudeMode::Frozen;
  DriftPropagator frozen(m, traj, fopt);
  const auto fout = frozen.run(0.0, pose0, 0.2, h, {t.back()});
  const double fdp = (fout.back().pose.p_I_B - end_mj.p_I_B).norm();
  const double fda =
      std::abs(Eigen::AngleAxisd(fout.back().pose.R_IB * end_mj.R_IB.transpose()).angle());
  const double moved = (end_mj.p_I_B - pose0.p_I_B).norm();
  std::printf("[drift vs MuJoCo, %s] base moved %.4g m; propagated: final %.3g m %.3g rad, worst "
              "%.3g m %.3g rad (%ld evaluations); frozen attitude: final %.3g m %.3g rad\n",
              dc.label, moved, dp, da, worst_p, worst_a, prop.stats().evaluations, fdp, fda);
  EXPECT_LT(dp, kPosTol) << dc.label;
  EXPECT_LT(da, kYawTol) << dc.label;
  EXPECT_LT(worst_p, kPosTol) << dc.label;
  EXPECT_LT(worst_a, kYawTol) << dc.label;
  // The maneuver is not trivial: the base did move well beyond the tolerance.
  EXPECT_GT(moved, 1e3 * kPosTol) << dc.label;
}

TEST(DriftVsMujoco, NominalSingleJointManeuverIdealFromRest) {
  runCase({BearingModel::Ideal, Vec6::Zero(), "ideal, from rest"});
}

TEST(DriftVsMujoco, NominalSingleJointManeuverIdealWithMomentum) {
  runCase({BearingModel::Ideal, (Vec6() << 0, 0, 0.05, 0.02, -0.01, 0).finished(),
           "ideal, moving base"});
}

TEST(DriftVsMujoco, NominalSingleJointManeuverFreeSpace6Dof) {
  // Free bearings: the arm hangs 0.13 m below the base CoM, so the base also rolls and pitches.
  runCase({BearingModel::Free, (Vec6() << 0.01, -0.02, 0.03, 0.01, 0.0, -0.01).finished(),
           "free 6-DOF, moving base"});
}

}  // namespace
}  // namespace fssim::dyn
