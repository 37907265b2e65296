// Devices around the generated MuJoCo model: table tilt and pad drag against closed forms, the
// servo and firmware in the loop (tracking, joint limit, telemetry), the ideal servo,
// reproducibility, the timestep bound, and no heap allocation per step.

#include "fssim/devices/device_set.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/malloc_counter.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"


namespace fssim::devices {
namespace {

// Closed-form agreement of the tilt acceleration and the drag decay (issue 4: 1 %).
constexpr double kRelTol = 0.01;
// Relative accuracy of a decay integrated with the drag in every RK4 stage: the floor is the
// rounding of a few thousand steps, not the method.
constexpr double kRk4DecayRelTol = 1e-12;

Testbed nominal() { return loadTestbed(test::modelPath("fss_marsman_nominal.yaml")); }

test::TestModel build(const Testbed& tb, BearingModel b) {
  ModelOptions opt;
  opt.bearing = b;
  return test::compile(tb, opt);
}

// Linear velocity of the base CoM in I, for any bearing model.
Eigen::Vector3d baseVelocity(const mjModel* m, mjData* d) {
  mj_forward(m, d);
  mjtNum v[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, mj_name2id(m, mjOBJ_BODY, "base"), v, 0);
  return {v[3], v[4], v[5]};
}

void run(DeviceSet& dev, const mjModel* m, mjData* d, double seconds) {
  const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
  for (int k = 0; k < steps; ++k) {
    dev.beforeStep(m, d);
    mj_step(m, d);
  }
}

class TiltTest : public ::testing::TestWithParam<BearingModel> {};

TEST_P(TiltTest, FreeBaseAcceleratesAtGSinTilt) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, GetParam());
  MjDataPtr d(mj_makeData(m.get()));
  DeviceConfig cfg;
  cfg.tilt.angle = 200e-6;
  cfg.tilt.direction = 30.0 * M_PI / 180.0;
  DeviceSet dev(*m, cfg, 1);
  // Uniform field: the system accelerates as one body; v(t) = a t from rest.
  const double T = 2.0;
  run(dev, m.get(), d.get(), T);
  const Eigen::Vector3d v = baseVelocity(m.get(), d.get());
  const double a = tb.gravity * std::sin(cfg.tilt.angle);
  const Eigen::Vector3d expected(a * T * std::cos(cfg.tilt.direction),
                                 a * T * std::sin(cfg.tilt.direction), 0.0);
  EXPECT_NEAR(v.x(), expected.x(), kRelTol * expected.norm());
  EXPECT_NEAR(v.y(), expected.y(), kRelTol * expected.norm());
  EXPECT_NEAR(v.head<2>().norm() / T, a, kRelTol * a);
  test::expectNoMujocoWarnings(d.get());
}

INSTANTIATE_TEST_SUITE_P(Bearings, TiltTest,
                         ::testing::Values(BearingModel::Ideal, BearingModel::Contact));

TEST(Drag, CoastingBaseDecaysWithTheTimeConstant) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  DeviceConfig cfg;
  cfg.drag_time_constant = 4.0;
  DeviceSet dev(*m, cfg, 1);
  // The whole system coasting along x at v0 (joints at rest relative to the base).
  const double v0 = 0.05, T = 3.0;
  d->qvel[0] = v0;
  run(dev, m.get(), d.get(), T);
  const Eigen::Vector3d v = baseVelocity(m.get(), d.get());
  const double expected = v0 * std::exp(-T / cfg.drag_time_constant);
  EXPECT_NEAR(v.x(), expected, kRelTol * expected);
  EXPECT_NEAR(v.y(), 0.0, kRelTol * expected);
  // The time constant read back from the decay.
  EXPECT_NEAR(-T / std::log(v.x() / v0), cfg.drag_time_constant,
              kRelTol * cfg.drag_time_constant);
  // The drag is part of the ODE, evaluated in every RK4 stage: the decay is integrated to RK4's
  // accuracy, a relative error of about (T / tau) (dt / tau)^4 / 120 (here 2e-17), far inside
  // kRk4DecayRelTol. Held constant over each step it would be first order, about
  // (T / tau) dt / (2 tau) = 1e-4.
  EXPECT_NEAR(v.x(), expected, kRk4DecayRelTol * expected);
  std::printf("coasting decay: relative error %.3g after %.1f s\n", v.x() / expected - 1.0, T);
  test::expectNoMujocoWarnings(d.get());
}

TEST(Disturbances, PadDragOnASpinningBaseAndActionReaction) {
  const Testbed tb = nominal();
  DeviceConfig cfg;
  PadImperfection base;
  base.target = "base";
  base.drag = 0.3;
  cfg.pads.push_back(base);
  cfg.tubing_damping = 0.02;
  const DisturbanceModel dm(tb, cfg);
  std::vector<BodyKinematics> k(dm.numBodies());
  std::vector<Wrench> w(dm.numBodies());
  // Base spinning about its CoM at omega, links carried along rigidly (no relative rotation).
  const double omega = 0.4;
  for (auto& b : k) b.omega_I = Eigen::Vector3d(0, 0, omega);
  dm.wrenches(k, w);
  double sum_r2 = 0.0;
  for (const AirPad& p : tb.base.pads) sum_r2 += p.position.head<2>().squaredNorm();
  const double kAlgTol = 1e-12;
  EXPECT_NEAR(w[0][2], -base.drag * sum_r2 * omega, kAlgTol);
  EXPECT_NEAR(w[0].tail<3>().norm(), 0.0, kAlgTol);  // symmetric pads: no net force
  for (int b = 1; b < dm.numBodies(); ++b) EXPECT_NEAR(w[b].norm(), 0.0, kAlgTol);
  // Tubing: a link turning relative to its parent feels -c w_rel, the parent the reaction.
  k[2].omega_I.z() += 1.0;
  dm.wrenches(k, w);
  // Link B (body 2) turns against both its parent A and its child C.
  EXPECT_NEAR(w[2][2], -2 * 0.02, kAlgTol);
  EXPECT_NEAR(w[1][2], 0.02, kAlgTol);
  EXPECT_NEAR(w[3][2], 0.02, kAlgTol);
  EXPECT_NEAR(w[1][2] + w[2][2] + w[3][2], 0.0, kAlgTol);
}

TEST(Disturbances, MisalignmentForceTurnsWithTheBody) {
  const Testbed tb = nominal();
  DeviceConfig cfg;
  PadImperfection p;
  p.target = "base_pad0";
  p.misalignment = Eigen::Vector2d(0.01, 0.0);
  cfg.pads.push_back(p);
  const DisturbanceModel dm(tb, cfg);
  std::vector<BodyKinematics> k(dm.numBodies());
  std::vector<Wrench> w(dm.numBodies());
  k[0].R_IB = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  dm.wrenches(k, w);
  const double kAlgTol = 1e-12;
  EXPECT_NEAR(w[0][3], 0.0, kAlgTol);
  EXPECT_NEAR(w[0][4], 0.01, kAlgTol);
  // Moment about the CoM: r = R (0.10, 0, -0.25) = (0, 0.10, -0.25), f = (0, 0.01, 0).
  EXPECT_NEAR(w[0][0], 0.25 * 0.01, kAlgTol);
  EXPECT_NEAR(w[0][2], 0.0, kAlgTol);
}

TEST(DeviceSet, EmulatedServoTracksACommandAndReportsIt) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  DeviceSet dev(*m, DeviceConfig{}, 3);
  const int link = 1;
  dev.setVelocityCommand(link, 0.2, 0.0);
  run(dev, m.get(), d.get(), 1.5);
  const int dof = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[link].name.c_str())];
  // Within 1 % of the command once settled; the other joints hold still (within 1 mrad/s).
  EXPECT_NEAR(d->qvel[dof], 0.2, 0.01 * 0.2);
  for (int i = 0; i < tb.numJoints(); ++i) {
    if (i == link) continue;
    const int di = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[i].name.c_str())];
    EXPECT_NEAR(d->qvel[di], 0.0, 1e-3) << tb.links[i].name;
  }
  // Telemetry: 10 Hz packets (15 ticks in 1.5 s, counting t = 0) that parse and report it.
  EXPECT_EQ(dev.firmwareState(link).ticks, 15);
  Telemetry tm, last;
  int n = 0;
  while (dev.receiveTelemetry(link, tm)) {
    last = tm;
    ++n;
  }
  EXPECT_EQ(n, 15);
  EXPECT_NEAR(last.velocity, 0.2, 0.01 * 0.2);
  EXPECT_EQ(last.position, static_cast<float>(dev.firmwareState(link).position));
  EXPECT_GT(std::fabs(last.torque), 0.0);
  test::expectNoMujocoWarnings(d.get());
}

TEST(DeviceSet, FirmwareStopsTheJointAtEightyFiveDegrees) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  DeviceSet dev(*m, DeviceConfig{}, 3);
  const int link = 3;
  const double v = 0.5;
  dev.setVelocityCommand(link, v, 0.0);
  run(dev, m.get(), d.get(), 4.0);
  const int qa = m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[link].name.c_str())];
  const double limit = tb.links[link].servo.joint_limit;
  // Stopped beyond the limit by at most two firmware periods of travel at v (the rule sees the
  // previous tick's reading) plus the deceleration distance.
  const double decel = servoSI(tb.links[link].servo).decel;
  EXPECT_GT(d->qpos[qa], limit);
  EXPECT_LT(d->qpos[qa], limit + 2 * 0.1 * v + v * v / (2 * decel) + 0.01);
  EXPECT_EQ(dev.driverCommand(link), 0.0);
  EXPECT_GE(dev.firmwareState(link).limit_stops, 1);
  // A command further out is refused; one back toward zero runs.
  dev.setVelocityCommand(link, 0.3, d->time);
  run(dev, m.get(), d.get(), 0.3);
  EXPECT_EQ(dev.driverCommand(link), 0.0);
  EXPECT_GE(dev.firmwareState(link).commands_refused, 1);
  dev.setVelocityCommand(link, -0.3, d->time);
  run(dev, m.get(), d.get(), 0.5);
  EXPECT_LT(dev.driverCommand(link), 0.0);
  EXPECT_LT(d->qpos[qa], limit);
}

TEST(DeviceSet, IdealServoFollowsTheProgrammedVelocity) {
  test::MujocoWarningGuard guard;
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  DeviceConfig cfg;
  cfg.servo = ServoMode::Ideal;
  DeviceSet dev(*m, cfg, 3);
  const double cmd[4] = {0.1, -0.05, 0.08, 0.12};
  for (int i = 0; i < 4; ++i) dev.setVelocityCommand(i, cmd[i], 0.0);
  run(dev, m.get(), d.get(), 0.2);  // first tick at t = 0, then settle
  double worst = 0.0;
  for (int k = 0; k < 500; ++k) {
    dev.beforeStep(m.get(), d.get());
    mj_step(m.get(), d.get());
    for (int i = 0; i < 4; ++i) {
      const int di = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[i].name.c_str())];
      worst = std::max(worst, std::fabs(d->qvel[di] - dev.driverCommand(i)));
    }
  }
  // Tracking error per step stays at the level of the bias change over one step.
  constexpr double kTrackTol = 1e-5;  // [rad/s]
  EXPECT_LT(worst, kTrackTol);
  test::expectNoMujocoWarnings(d.get());
}

std::vector<uint8_t> noisyRun(uint64_t seed) {
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  DeviceConfig cfg;
  cfg.torque_sensor.noise_counts = 2000;
  cfg.telemetry_loss = 0.1;
  cfg.telemetry_reorder = 0.1;
  cfg.random_firmware_phase = true;
  cfg.mocap.position_sigma = 1e-3;
  DeviceSet dev(*m, cfg, seed);
  dev.setVelocityCommand(0, 0.1, 0.0);
  std::vector<uint8_t> bytes;
  for (int k = 0; k < 1000; ++k) {
    dev.beforeStep(m.get(), d.get());
    mj_step(m.get(), d.get());
    for (int i = 0; i < tb.numJoints(); ++i) {
      Telemetry t;
      while (dev.receiveTelemetry(i, t)) {
        const Datagram g = encodeTelemetry(t.position, t.velocity, t.torque);
        bytes.insert(bytes.end(), g.begin(), g.end());
      }
    }
  }
  const MocapSample s = dev.capture(m.get(), d.get());
  const auto* p = reinterpret_cast<const uint8_t*>(&s.base.x);
  bytes.insert(bytes.end(), p, p + sizeof(double));
  return bytes;
}

TEST(DeviceSet, SameSeedSameBytes) {
  const auto a = noisyRun(5), b = noisyRun(5), c = noisyRun(6);
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

TEST(DeviceSet, NoHeapAllocationPerStep) {
  const Testbed tb = nominal();
  for (ServoMode mode : {ServoMode::Emulated, ServoMode::Ideal}) {
    const test::TestModel m = build(tb, BearingModel::Contact);
    MjDataPtr d(mj_makeData(m.get()));
    DeviceConfig cfg;
    cfg.servo = mode;
    cfg.drag_time_constant = 30;
    cfg.tubing_damping = 0.01;
    cfg.tilt.angle = 1e-4;
    cfg.table = devices::TableField{"", {0.3, -0.2}, 2.0, {{1, 0, 3e-5}, {2, 0, 8e-5}, {1, 2, -4e-5}}};
    cfg.tube = {0.2, 0.1, {0.5, 1.0}, {-0.16, 0.0}};  // the field and tube run every step too
    cfg.torque_sensor.noise_counts = 100;
    cfg.telemetry_loss = 0.1;
    cfg.telemetry_reorder = 0.1;
    DeviceSet dev(*m, cfg, 1);
    dev.setVelocityCommand(0, 0.1, 0.0);
    dev.beforeStep(m.get(), d.get());  // start-up (tare, first forward)
    mj_step(m.get(), d.get());
    test::startCountingAllocations();
    for (int k = 0; k < 500; ++k) {
      dev.beforeStep(m.get(), d.get());
      mj_step(m.get(), d.get());
      Telemetry t;
      while (dev.receiveTelemetry(0, t)) {
      }
    }
    const long allocs = test::stopCountingAllocations();
    EXPECT_EQ(allocs, 0) << (mode == ServoMode::Ideal ? "ideal" : "emulated");
  }
}

TEST(DeviceSet, RefusesAnotherDataAndALostPassiveCallback) {
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get())), other(mj_makeData(m.get()));
  DeviceConfig cfg;
  cfg.drag_time_constant = 30;
  DeviceSet dev(*m, cfg, 1);
  dev.beforeStep(m.get(), d.get());
  EXPECT_THROW(dev.beforeStep(m.get(), other.get()), std::logic_error);
  const mjfGeneric saved = mjcb_passive;
  mjcb_passive = nullptr;  // somebody else takes the callback: the drag would be lost
  EXPECT_THROW(dev.beforeStep(m.get(), d.get()), std::logic_error);
  mjcb_passive = saved;
  EXPECT_NO_THROW(dev.beforeStep(m.get(), d.get()));
}

TEST(DeviceSet, TimestepBound) {
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  DeviceSet dev(*m, DeviceConfig{}, 1);
  EXPECT_NEAR(dev.servoPeriod(), 1.0 / 3000.0, 1e-15);
  EXPECT_EQ(dev.checkTimestep(tb.timestep), "");
  EXPECT_GT(dev.maxTimestep(), tb.timestep);
  EXPECT_LE(dev.maxTimestep(), 0.1);
  EXPECT_NE(dev.checkTimestep(0.1), "");
  EXPECT_NE(dev.checkTimestep(0.0), "");
  // The bound is the one-step loop gain: a stiffer loop lowers it in proportion.
  Testbed stiff = tb;
  for (Link& L : stiff.links) L.servo.vel_vp *= 10.0;
  const test::TestModel m_stiff = build(stiff, BearingModel::Ideal);
  DeviceSet dev_stiff(*m_stiff, DeviceConfig{}, 1);
  if (dev.maxTimestep() < 0.1) {
    EXPECT_NEAR(dev_stiff.maxTimestep(), dev.maxTimestep() / 10.0, 1e-12);
  }
}

TEST(Mocap, CapturesSitePosesWithSeededNoise) {
  const Testbed tb = nominal();
  const test::TestModel m = build(tb, BearingModel::Ideal);
  MjDataPtr d(mj_makeData(m.get()));
  d->qpos[0] = 0.3;
  d->qpos[2] = 0.5;
  mj_forward(m.get(), d.get());
  Mocap exact(*m, MocapConfig{}, 1);
  const MocapSample s = exact.capture(m.get(), d.get());
  const int site = mj_name2id(m.get(), mjOBJ_SITE, "base_marker");
  EXPECT_EQ(s.base.x, d->site_xpos[3 * site]);
  EXPECT_NEAR(s.base.theta, 0.5, 1e-12);
  ASSERT_EQ(s.ee.size(), 1u);
  EXPECT_EQ(s.ee_names[0], "D");
  MocapConfig noisy{2e-3, 0.01};
  Mocap a(*m, noisy, 9), b(*m, noisy, 9);
  double sx = 0, sxx = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const MocapSample sa = a.capture(m.get(), d.get()), sb = b.capture(m.get(), d.get());
    EXPECT_EQ(sa.base.x, sb.base.x);
    const double e = sa.base.x - s.base.x;
    sx += e;
    sxx += e * e;
  }
  // Sample standard deviation within 5 % of sigma (n = 4000: 1 sigma of the estimate is 1.1 %).
  EXPECT_NEAR(std::sqrt(sxx / n - (sx / n) * (sx / n)), noisy.position_sigma,
              0.05 * noisy.position_sigma);
  EXPECT_TRUE(Mocap::atRest(m.get(), d.get(), 1e-9));
}

}  // namespace
}  // namespace fssim::devices

namespace fssim::devices {
namespace {

// The wrenches DeviceSet applies equal the pure function of the state, with the state taken
// from MuJoCo's own body velocities (mj_objectVelocity), for a moving, turning system.
TEST(DeviceSet, AppliedWrenchesAreThePureFunctionOfTheState) {
  const Testbed tb = nominal();
  for (BearingModel b : {BearingModel::Ideal, BearingModel::Contact}) {
    const test::TestModel m = build(tb, b);
    MjDataPtr d(mj_makeData(m.get()));
    DeviceConfig cfg;
    cfg.drag_time_constant = 10;
    cfg.tubing_damping = 0.01;
    PadImperfection p;
    p.target = "C";
    p.misalignment = Eigen::Vector2d(0.003, -0.002);
    cfg.pads.push_back(p);
    DeviceSet dev(*m, cfg, 1);
    Rng rng(3, 0);
    for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0.2 * (rng.uniform() - 0.5);
    const int j0 = b == BearingModel::Ideal ? 3 : 1;  // joints before the links
    for (int i = 0; i < tb.numJoints(); ++i) d->qpos[m->jnt_qposadr[j0 + i]] = 0.3 * (i + 1);
    dev.beforeStep(m.get(), d.get());
    mj_forward(m.get(), d.get());
    std::vector<BodyKinematics> k(tb.numJoints() + 1);
    for (int bi = 0; bi <= tb.numJoints(); ++bi) {
      const int id = bi + 1;
      k[bi].R_IB = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * id);
      k[bi].p_I = Eigen::Map<const Eigen::Vector3d>(d->xpos + 3 * id);
      k[bi].p_I_com = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * id);
      mjtNum v[6];
      mj_objectVelocity(m.get(), d.get(), mjOBJ_BODY, id, v, 0);
      k[bi].omega_I = Eigen::Vector3d(v[0], v[1], v[2]);
      k[bi].v_I_com = Eigen::Vector3d(v[3], v[4], v[5]);
    }
    std::vector<Wrench> w(k.size());
    dev.disturbances().wrenches(k, w);
    constexpr double kAgreeTol = 1e-12;  // [N, N m]
    for (std::size_t bi = 0; bi < w.size(); ++bi)
      EXPECT_LT((w[bi] - dev.appliedWrenches()[bi]).norm(), kAgreeTol) << bi;
  }
}

}  // namespace
}  // namespace fssim::devices
