// The thruster valves: pulse width with its rounding and minimum on-time, the Schmitt trigger,
// the opening and closing delays, the gas budget, and what is counted.
#include "fssim/devices/thrusters.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace fssim::devices {
namespace {

constexpr double kDt = 0.001;

ThrusterSet oneThruster() {
  ThrusterSet ts;
  ts.units = {{"T0", Eigen::Vector3d(0.16, 0.16, 0), Eigen::Vector3d(-1, 0, 0)}};
  return ts;  // defaults: 0.15 N, delays 6 / 4 ms, min on 10 ms, pwm 0.1 s
}

// Thrust of thruster 0 at every step over `seconds`, with demand `u` set at the start.
std::vector<double> run(ThrusterBank& b, double u, double seconds, double t0 = 0.0) {
  std::vector<double> out;
  const double d[1] = {u};
  b.demand(d);
  const long n = std::lround(seconds / kDt);
  for (long i = 0; i < n; ++i) {
    b.step(t0 + static_cast<double>(i) * kDt);
    out.push_back(b.thrust(0));
  }
  return out;
}

long onSteps(const std::vector<double>& f) {
  long n = 0;
  for (double v : f) n += v > 0.0;
  return n;
}

TEST(Thrusters, PulseWidthOnTimeIsTheDutyCycleShiftedByTheDelays) {
  const ThrusterSet ts = oneThruster();
  ThrusterBank b(ts, kDt);
  // 40 % of full thrust: 40 ms pulse per 100 ms period, on from 6 ms to 44 ms (close delay 4).
  const std::vector<double> f = run(b, 0.4 * ts.force, 0.3);
  for (int p = 0; p < 3; ++p) {
    for (int i = 0; i < 100; ++i) {
      const bool on = i >= 6 && i < 44;
      EXPECT_EQ(f[static_cast<std::size_t>(100 * p + i)] > 0.0, on) << p << " " << i;
    }
  }
  // Mean thrust over a period: (40 - 6 + 4) ms of 0.15 N per 100 ms.
  EXPECT_EQ(onSteps(f), 3 * 38);
  EXPECT_EQ(b.stats(0).firings, 3);
  EXPECT_NEAR(b.stats(0).impulse, 3 * 0.038 * 0.15, 1e-15);
  EXPECT_NEAR(b.propellantUsed(), 3 * 0.038 * ts.massFlow(), 1e-15);
}

TEST(Thrusters, FullDemandKeepsTheValveOpenAcrossPeriods) {
  const ThrusterSet ts = oneThruster();
  ThrusterBank b(ts, kDt);
  const std::vector<double> f = run(b, 2.0 * ts.force, 0.5);  // saturated demand
  EXPECT_EQ(onSteps(f), 500 - 6);  // open after the first 6 ms, never closed
  EXPECT_EQ(b.stats(0).firings, 1);
  EXPECT_NEAR(b.stats(0).saturated_time, 5 * 0.1, 1e-12);  // every period counted
  // A demand of exactly the full force (what an allocator clipping its own thrusts sends) is
  // saturation too; just below it is not.
  ThrusterBank full(ts, kDt), below(ts, kDt);
  run(full, ts.force, 0.5);
  run(below, 0.99 * ts.force, 0.5);
  EXPECT_NEAR(full.stats(0).saturated_time, 5 * 0.1, 1e-12);
  EXPECT_EQ(below.stats(0).saturated_time, 0.0);
}

TEST(Thrusters, MinimumOnTimeExtendsOrDropsShortPulses) {
  const ThrusterSet ts = oneThruster();
  {
    ThrusterBank b(ts, kDt);  // 7 ms asked: at least half the minimum -> 10 ms
    const std::vector<double> f = run(b, 0.07 * ts.force, 0.1);
    EXPECT_EQ(onSteps(f), 10 - 6 + 4);
    EXPECT_EQ(b.stats(0).pulses_extended, 1);
  }
  {
    ThrusterBank b(ts, kDt);  // 4 ms asked: below half -> no pulse
    const std::vector<double> f = run(b, 0.04 * ts.force, 0.1);
    EXPECT_EQ(onSteps(f), 0);
    EXPECT_EQ(b.stats(0).pulses_dropped, 1);
    EXPECT_EQ(b.propellantUsed(), 0.0);
  }
}

TEST(Thrusters, SchmittTriggerHasHysteresisAndAMinimumOnTime) {
  ThrusterSet ts = oneThruster();
  ts.logic = ValveLogic::Schmitt;  // on above 0.5, off below 0.2 of the force
  ThrusterBank b(ts, kDt);
  std::vector<double> f = run(b, 0.4 * ts.force, 0.2);  // between the thresholds: stays off
  EXPECT_EQ(onSteps(f), 0);
  f = run(b, 0.6 * ts.force, 0.2, 0.2);  // above: opens at the next period (0.2 s) + 6 ms
  EXPECT_EQ(onSteps(f), 200 - 6);
  f = run(b, 0.3 * ts.force, 0.2, 0.4);  // between: stays on
  EXPECT_EQ(onSteps(f), 200);
  f = run(b, 0.1 * ts.force, 0.2, 0.6);  // below: closes at 0.6 s + 4 ms
  EXPECT_EQ(onSteps(f), 4);
  EXPECT_EQ(b.stats(0).firings, 1);
}

TEST(Thrusters, NoGasNoThrust) {
  ThrusterSet ts = oneThruster();
  ts.propellant = 0.0495 * ts.massFlow();  // spent within the 50th millisecond of thrust
  ThrusterBank b(ts, kDt);
  const std::vector<double> f = run(b, ts.force, 0.3);
  EXPECT_EQ(onSteps(f), 50);
  EXPECT_NEAR(b.exhaustedAt(), 0.006 + 0.050, 1e-12);
}

TEST(Thrusters, ThrustersAreIndependent) {
  ThrusterSet ts = oneThruster();
  ts.units.push_back({"T1", Eigen::Vector3d(-0.16, 0.16, 0), Eigen::Vector3d(1, 0, 0)});
  ThrusterBank b(ts, kDt);
  const double d[2] = {0.2 * ts.force, 0.0};
  b.demand(d);
  long on0 = 0, on1 = 0;
  for (int i = 0; i < 100; ++i) {
    b.step(i * kDt);
    on0 += b.thrust(0) > 0;
    on1 += b.thrust(1) > 0;
  }
  EXPECT_EQ(on0, 20 - 6 + 4);
  EXPECT_EQ(on1, 0);
}

}  // namespace
}  // namespace fssim::devices
