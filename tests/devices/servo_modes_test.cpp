// The ideal joint drive against its closed form (issue 26 item 9): one joint commanded at a
// seeded random speed follows the driver's velocity profile (the firmware-quantized command
// from the firmware tick that took it, back to zero from the tick that took the stop; the
// ramps torque-limited), travels exactly the command held from tick to tick, and the joints
// nobody commanded stay at rest. Modes: the ideal servo x each firmware phase (zero, random),
// over seeded random (joint, speed, sign) draws.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fssim/devices/device_set.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"

namespace fssim::devices {
namespace {

// Ideal servo: the one-step deadbeat meets the profile up to the bias change over one step
// (the observer sees the last step's bias), and holds the others at rest up to the same lag
// while the commanded joint accelerates (joint_B at 15 deg/s, torque-limited: 3.2e-5 rad/s).
constexpr double kIdealTrackTol = 1e-5;  // [rad/s] commanded joint vs the profile
constexpr double kIdealRestTol = 1e-4;   // [rad/s] the other joints
constexpr double kIdealAngleTol = 1e-6;  // [rad] commanded joint's travel vs the closed form
// At 1 ms steps a proximal joint's velocity step needs more than the 13 N m range at the
// driver's 80 rad/s^2: the ramp is torque-limited (J c / 13 N m, at most ~20 ms for these
// speeds and inertias), lagging the driver's ramp and catching up without overshoot.
constexpr double kTorqueRampWindow = 0.02;  // [s]

constexpr int kDraws = 6;        // random (joint, speed) cases per mode
constexpr double kRun = 0.6;     // [s] simulated per case
constexpr double kStopAt = 0.3;  // [s] when the stop is sent

struct Mode {
  ServoMode servo;
  bool random_phase;
  std::string name() const {
    return std::string(servo == ServoMode::Ideal ? "ideal" : "emulated") +
           (random_phase ? "_random_phase" : "_zero_phase");
  }
};

// The driver's profile: 0 before t_on, then ramped at `accel` toward c; ramped back to 0 from
// t_off (accel = decel: the firmware sets both at start-up). [rad/s]
double profile(double t, double t_on, double t_off, double c, double accel) {
  if (t <= t_on) return 0.0;
  const double up = std::copysign(std::min(std::abs(c), accel * (t - t_on)), c);
  if (t <= t_off) return up;
  const double v_off = std::copysign(std::min(std::abs(c), accel * (t_off - t_on)), c);
  const double down = std::max(0.0, std::abs(v_off) - accel * (t - t_off));
  return std::copysign(down, c);
}

class ServoModes : public ::testing::TestWithParam<Mode> {};

TEST_P(ServoModes, CommandedJointFollowsTheProfileOthersStayAtRest) {
  test::MujocoWarningGuard guard;
  const Mode mode = GetParam();
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  ModelOptions mo;
  mo.bearing = BearingModel::Ideal;
  const test::TestModel m = test::compile(tb, mo);
  const int n = tb.numJoints();
  std::vector<int> dof(n);
  for (int i = 0; i < n; ++i)
    dof[i] = m->jnt_dofadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[i].name.c_str())];
  const double dt = m->opt.timestep;

  std::mt19937_64 rng(26009);
  std::uniform_int_distribution<int> pick_link(0, n - 1);
  std::uniform_real_distribution<double> pick_speed(0.02, 0.12);  // [rad/s]
  for (int draw = 0; draw < kDraws; ++draw) {
    const int link = pick_link(rng);
    const double v = (rng() % 2 ? 1.0 : -1.0) * pick_speed(rng);
    SCOPED_TRACE(mode.name() + " draw " + std::to_string(draw) + ": link " + tb.links[link].name +
                 " at " + std::to_string(v) + " rad/s");
    MjDataPtr d(mj_makeData(m.get()));
    DeviceConfig cfg;
    cfg.servo = mode.servo;
    cfg.random_firmware_phase = mode.random_phase;
    DeviceSet dev(*m, cfg, 100 + static_cast<uint64_t>(draw));
    const double accel = servoSI(tb.links[link].servo).accel;
    const double q0 =
        d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[link].name.c_str())]];
    dev.setVelocityCommand(link, v, 0.0);
    bool stop_sent = false;
    double t_on = -1.0, t_off = -1.0, c = 0.0;
    double worst_track = 0.0, worst_overshoot = 0.0, worst_rest = 0.0;
    const long steps = std::lround(kRun / dt);
    for (long k = 0; k < steps; ++k) {
      if (!stop_sent && d->time + 1e-9 >= kStopAt) {
        dev.setVelocityCommand(link, 0.0, d->time);
        stop_sent = true;
      }
      dev.beforeStep(m.get(), d.get());
      // The tick that took each command: when the driver's command changed.
      if (t_on < 0 && dev.driverCommand(link) != 0.0) {
        t_on = dev.firmwareState(link).t_tick;
        c = dev.driverCommand(link);
      }
      if (t_on >= 0 && t_off < 0 && dev.driverCommand(link) == 0.0)
        t_off = dev.firmwareState(link).t_tick;
      const double t_end_of_step = d->time + dt;
      mj_step(m.get(), d.get());
      const double vc =
          t_on < 0 ? 0.0 : profile(t_end_of_step, t_on, t_off < 0 ? 1e9 : t_off, c, accel);
      const double qd = d->qvel[dof[link]];
      const double err = std::abs(qd - vc);
      const bool in_ramp = t_on >= 0 && (t_end_of_step < t_on + kTorqueRampWindow ||
                                         (t_off >= 0 && t_end_of_step < t_off + kTorqueRampWindow));
      if (!in_ramp) worst_track = std::max(worst_track, err);
      // In a ramp: between rest and the command, never beyond (no overshoot).
      if (in_ramp)
        worst_overshoot = std::max(
            worst_overshoot, std::max(std::abs(qd) - std::abs(c), 0.0) + std::max(-qd * c, 0.0));
      for (int i = 0; i < n; ++i)
        if (i != link) worst_rest = std::max(worst_rest, std::abs(d->qvel[dof[i]]));
    }
    ASSERT_GE(t_on, 0.0) << "the command never reached the driver";
    ASSERT_GE(t_off, 0.0) << "the stop never reached the driver";
    // Quantized as the wire and the driver quantize it; taken at the first tick.
    EXPECT_NEAR(c, v, 1.0 / (10.0 * tb.links[link].servo.encoder_counts_per_rad) + 1e-7 * v);
    EXPECT_LT(t_on, 0.1 + dt);
    // Equal ramps up and down: the travel is the command held from tick to tick.
    const double travel = c * (t_off - t_on);
    const double q1 =
        d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, tb.links[link].name.c_str())]];
    EXPECT_LT(worst_track, kIdealTrackTol);
    EXPECT_LT(worst_overshoot, kIdealTrackTol);
    EXPECT_LT(worst_rest, kIdealRestTol);
    EXPECT_NEAR(q1 - q0, travel, kIdealAngleTol);
    test::expectNoMujocoWarnings(d.get());
  }
}

// A step the torque range cannot follow at the driver's rate (joint_B's 15 deg/s is one: the
// old joint-by-joint clamp moved joint A at 0.22 rad/s and drove every joint to 13 N m): the
// commanded joint ramps at the torque limit, the others stay at rest, no torque leaves its range.
TEST(IdealServo, ATorqueLimitedStepLeavesTheOtherJointsAtRest) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  ModelOptions mo;
  mo.bearing = BearingModel::Ideal;
  const test::TestModel m = test::compile(tb, mo);
  const ModelIndex& ix = (*m).index();
  const int n = tb.numJoints();
  std::mt19937_64 rng(2609);
  std::uniform_real_distribution<double> pick_speed(0.25, 1.0);  // [rad/s]
  int limited = 0;
  for (int link = 0; link < n; ++link) {
    const double v = (rng() % 2 ? 1.0 : -1.0) * pick_speed(rng);
    SCOPED_TRACE("link " + tb.links[link].name + " at " + std::to_string(v) + " rad/s");
    MjDataPtr d(mj_makeData(m.get()));
    DeviceConfig cfg;
    cfg.servo = ServoMode::Ideal;
    DeviceSet dev(*m, cfg, 7);
    dev.setVelocityCommand(link, v, 0.0);
    double worst_rest = 0.0, worst_tau = 0.0, peak_own = 0.0;
    for (int k = 0; k < 200; ++k) {
      dev.beforeStep(m.get(), d.get());
      mj_step(m.get(), d.get());
      for (int i = 0; i < n; ++i) {
        const double tau = d->ctrl[ix.link_actuator[i]];
        worst_tau = std::max(worst_tau, std::abs(tau) - tb.links[i].torque_limit);
        if (i == link)
          peak_own = std::max(peak_own, std::abs(tau));
        else
          worst_rest = std::max(worst_rest, std::abs(d->qvel[ix.link_dof[i]]));
      }
    }
    EXPECT_LT(worst_rest, kIdealRestTol);
    EXPECT_LE(worst_tau, 1e-12);
    // Reached within the 0.2 s; count the steps that were torque-limited (some joint at its
    // range: the case this test is about).
    limited += worst_tau > -1e-9 ? 1 : 0;
    EXPECT_GT(peak_own, 0.0);
    EXPECT_NEAR(d->qvel[ix.link_dof[link]], dev.driverCommand(link), kIdealTrackTol);
    test::expectNoMujocoWarnings(d.get());
  }
  EXPECT_GE(limited, 2) << "too few torque-limited steps to test the case";
}

// The emulated servo's PI loop is checked against its continuous closed form on a rigid inertia
// (servo_drive_test.cpp, EmulatedLoopFollowsTheContinuousPIClosedForm) and, on the coupled arm,
// by device_set_test.cpp's EmulatedServoTracksACommandAndReportsIt (others within 1e-3 rad/s).
INSTANTIATE_TEST_SUITE_P(IdealDriveModes, ServoModes,
                         ::testing::Values(Mode{ServoMode::Ideal, false},
                                           Mode{ServoMode::Ideal, true}),
                         [](const auto& info) { return info.param.name(); });

}  // namespace
}  // namespace fssim::devices
