// Servo drive against a simulated rigid inertia: step response, acceleration limit, current
// saturation with foldback, encoder quantization, and the unit readings of the driver file.

#include "fssim/devices/servo_drive.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace fssim::devices {
namespace {

// Output-side inertia of one MARSMAN link about its joint (0.04 + 2.88 * 0.195^2) plus the
// reflected rotor [kg m^2].
constexpr double kJLink = 0.04 + 2.88 * 0.195 * 0.195;
// Plant integration sub-step between servo updates [s].
constexpr double kPlantDt = 1e-5;

struct Plant {
  double J = 0.0, q = 0.0, v = 0.0;
  // Holds `tau` for `T` seconds (exact for constant torque on a rigid inertia).
  void advance(double tau, double T) {
    const double a = tau / J;
    q += v * T + 0.5 * a * T * T;
    v += a * T;
  }
};

ServoSI nominalSI(bool firmware_accel = true) { return servoSI(ServoParams{}, firmware_accel); }

TEST(ServoDrive, UnitReadingsOfTheDriverFile) {
  const ServoSI si = nominalSI();
  const double kRel = 1e-12;
  // 3060 read as mN m/A and 13000 as mN m at the output: the peak current gives the peak torque.
  EXPECT_NEAR(si.Kt, 3.06, kRel);
  EXPECT_NEAR(si.tau_peak, 13.0, kRel);
  EXPECT_NEAR(si.Kt * si.I_peak, 13.0, 0.01);
  // 29000 x 1e-6 kg cm^2 at the rotor, times 30^2: the armature of the nominal testbed.
  EXPECT_NEAR(si.J_reflected, 2.61e-3, 1e-9);
  // Firmware acceleration 50000 x 1000 counts/s^2 at 624339 counts/rad.
  EXPECT_NEAR(si.accel, 50000.0 * 1000.0 / 624339.0, 1e-9);
  EXPECT_NEAR(nominalSI(false).accel, 500.0 * 1000.0 / 624339.0, 1e-9);
  EXPECT_NEAR(si.T, 1.0 / 3000.0, 1e-15);
}

TEST(ServoDrive, StepSettlesWithoutSustainedOscillation) {
  const ServoSI si = nominalSI();
  ServoDrive s(si);
  Plant p{kJLink + si.J_reflected};
  s.reset(p.q);
  const double cmd = 0.5;
  s.setCommand(cmd);
  const int steps = static_cast<int>(1.5 / si.T);
  double vmin = 1e9, vmax = -1e9, overshoot = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double tau = s.update(p.q, si.T);
    p.advance(tau, si.T);
    overshoot = std::max(overshoot, p.v - cmd);
    if (k * si.T > 1.0) {  // last 0.5 s
      vmin = std::min(vmin, p.v);
      vmax = std::max(vmax, p.v);
    }
  }
  // Velocity resolution of the encoder over one servo period [rad/s].
  const double quantum = 1.0 / (si.counts_per_rad * si.T);
  EXPECT_NEAR(0.5 * (vmin + vmax), cmd, quantum);
  EXPECT_LT(vmax - vmin, 2.0 * quantum) << "sustained oscillation";
  EXPECT_LT(overshoot, 0.05 * cmd);
}

// The emulated velocity loop against its closed form (issue 26 item 9): with the limits out of
// the way (setpoint ramp, current and torque clamps, encoder resolution), the PI loop on a rigid
// inertia J is the continuous system J v' = Kt (Kp e + Ki x), x' = e, e = c - v for a step c,
// i.e. x'' + 2 zeta w x' + w^2 x = 0 with 2 zeta w = Kt Kp / J, w^2 = Kt Ki / J, x(0) = 0,
// x'(0) = c. Its roots s1, s2 give e(t) = c (s1 e^(s1 t) - s2 e^(s2 t)) / (s1 - s2) (real roots:
// the nominal gains are overdamped, zeta ~ 3). The discrete loop (3 kHz, encoder difference over
// a period, torque held) departs from it by the phase it adds, below |s1| T (2.6 % of c at the
// nominal gains; measured 1.0 %): kLoopTol. After the fast root has died out the slow tail is
// matched within 5 % of itself (measured 0.1 %): a loop with the integral gain doubled (0.7 %
// of c late) or the proportional gain 10 % high (0.3 %) misses that bound.
TEST(ServoDrive, EmulatedLoopFollowsTheContinuousPIClosedForm) {
  ServoSI si = nominalSI();
  si.accel = si.decel = 1e12;  // the setpoint steps
  si.counts_per_rad = 1e12;    // no quantization
  si.I_peak = si.I_cont = 1e9;
  si.tau_peak = 1e9;
  si.i2t_budget = 1e9;
  const double J = kJLink + si.J_reflected;
  const double b = si.Kt * si.Kp / J, k = si.Kt * si.Ki / J;  // 2 zeta w, w^2 [1/s], [1/s^2]
  ASSERT_GT(b * b, 4.0 * k) << "the nominal loop is expected overdamped";
  const double root = std::sqrt(b * b - 4.0 * k);
  const double s1 = 0.5 * (-b - root), s2 = 0.5 * (-b + root);
  const double c = 0.2;  // [rad/s]
  const auto e_cf = [&](double t) {
    return c * (s1 * std::exp(s1 * t) - s2 * std::exp(s2 * t)) / (s1 - s2);
  };
  const double kLoopTol = std::abs(s1) * si.T;  // relative to c
  ServoDrive s(si);
  Plant p{J};
  s.reset(p.q);
  s.setCommand(c);
  double worst = 0.0, worst_late = 0.0;
  const int steps = static_cast<int>(2.0 / si.T);
  for (int n = 0; n < steps; ++n) {
    p.advance(s.update(p.q, si.T), si.T);
    const double t = (n + 1) * si.T, dev = std::abs((c - p.v) - e_cf(t));
    worst = std::max(worst, dev);
    if (t > 0.2) worst_late = std::max(worst_late, dev);  // the integral's slow root alone
  }
  EXPECT_LT(worst, kLoopTol * c) << "s1 " << s1 << " /s, s2 " << s2 << " /s";
  // After the fast root has died out (|s1| 0.2 s > 15) the error is the slow root's tail,
  // c s2 e^(s2 t) / (s2 - s1), at most ~3 % of c.
  EXPECT_LT(worst_late, 0.05 * std::abs(c * s2 / (s2 - s1))) << "s2 " << s2 << " /s";
}

TEST(ServoDrive, AccelerationLimitBoundsTheSlope) {
  // The driver file's own limit (500 -> 0.8 rad/s^2), slow enough for the loop to follow.
  const ServoSI si = nominalSI(false);
  ServoDrive s(si);
  Plant p{kJLink + si.J_reflected};
  s.reset(0.0);
  s.setCommand(0.4);
  double prev_sp = 0.0, max_slope = 0.0, prev_v = 0.0, max_plant_slope = 0.0;
  const double window = 0.05;  // plant slope measured over 50 ms to average quantization
  const int per_window = static_cast<int>(std::lround(window / si.T));
  for (int k = 1; k <= static_cast<int>(0.6 / si.T); ++k) {
    p.advance(s.update(p.q, si.T), si.T);
    max_slope = std::max(max_slope, (s.setpoint() - prev_sp) / si.T);
    prev_sp = s.setpoint();
    if (k % per_window == 0) {
      max_plant_slope = std::max(max_plant_slope, (p.v - prev_v) / window);
      prev_v = p.v;
    }
  }
  const double kSlopeTol = 1e-9;
  EXPECT_LE(max_slope, si.accel * (1.0 + kSlopeTol));
  EXPECT_GT(max_slope, si.accel * (1.0 - kSlopeTol));
  EXPECT_LE(max_plant_slope, si.accel * 1.05);
  // After the ramp the setpoint holds the command.
  EXPECT_NEAR(s.setpoint(), 0.4, 1e-12);
}

TEST(ServoDrive, DecelerationLimitOnSlowing) {
  ServoParams prm;
  prm.firmware_accel = 50000.0;
  ServoSI si = servoSI(prm);
  si.decel = si.accel / 4.0;
  ServoDrive s(si);
  s.reset(0.0);
  s.setCommand(1.0);
  for (int k = 0; k < 300; ++k) s.update(0.0, si.T);
  ASSERT_NEAR(s.setpoint(), 1.0, 1e-12);
  s.setCommand(0.0);
  const double before = s.setpoint();
  s.update(0.0, si.T);
  EXPECT_NEAR(before - s.setpoint(), si.decel * si.T, 1e-12);
}

TEST(ServoDrive, BlockedJointSaturatesAtTheCurrentLimitThenFoldsBack) {
  const ServoSI si = nominalSI();
  ServoDrive s(si);
  s.reset(0.0);
  s.setCommand(1.0);
  double tau_at_half_second = 0.0;
  const int steps = static_cast<int>(3.0 / si.T);
  for (int k = 1; k <= steps; ++k) {
    s.update(0.0, si.T);  // the joint does not move
    if (k == static_cast<int>(0.5 / si.T)) tau_at_half_second = s.torque();
  }
  const double kTauTol = 1e-9;
  // Peak current through the torque constant while the I^2 t budget lasts (4.25 A x 3.06 N m/A,
  // capped by the motor's 13 N m peak rating)...
  EXPECT_NEAR(tau_at_half_second, std::min(si.Kt * si.I_peak, si.tau_peak), kTauTol);
  EXPECT_GT(tau_at_half_second, 0.99 * si.Kt * si.I_peak);
  // ...then the continuous current (budget (Ip^2 - Ic^2) tp spent after tp = 1 s).
  EXPECT_NEAR(s.torque(), si.Kt * si.I_cont, kTauTol);
  EXPECT_NEAR(s.currentLimit(), si.I_cont, 0.0);
}

TEST(ServoDrive, EncoderStepsByOneCount) {
  const ServoSI si = nominalSI();
  ServoDrive s(si);
  const double q0 = 0.3;
  s.reset(q0);
  const int64_t c0 = s.encoderCounts();
  EXPECT_EQ(c0, std::llround(q0 * si.counts_per_rad));
  // One count further: the reading steps by exactly one, and the velocity is one count per T.
  const double q1 = (static_cast<double>(c0) + 1.0) / si.counts_per_rad;
  s.update(q1, si.T);
  EXPECT_EQ(s.encoderCounts(), c0 + 1);
  EXPECT_NEAR(s.encoderVelocity(), 1.0 / (si.counts_per_rad * si.T), 1e-9);
  // A motion of a fifth of a count is invisible.
  s.update(q1 + 0.2 / si.counts_per_rad, si.T);
  EXPECT_EQ(s.encoderCounts(), c0 + 1);
  EXPECT_EQ(s.encoderVelocity(), 0.0);
}

}  // namespace
}  // namespace fssim::devices
