// The reaction wheel's drive: the first-order torque lag in closed form, the torque limit, the
// speed limit.
#include "fssim/devices/wheel_drive.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fssim::devices {
namespace {

constexpr double kDt = 0.001;

TEST(WheelDrive, TorqueFollowsTheDemandWithItsTimeConstant) {
  ReactionWheel w;
  w.fitted = true;
  WheelDrive d(w, kDt);
  d.demand(0.05);
  for (int k = 1; k <= 100; ++k) {
    const double tau = d.step(0.0);
    // tau_k = tau_c (1 - exp(-k dt / T)).
    EXPECT_NEAR(tau, 0.05 * (1.0 - std::exp(-k * kDt / w.time_constant)), 1e-15) << k;
  }
  EXPECT_EQ(d.stats().torque_limited_time, 0.0);
}

TEST(WheelDrive, TorqueLimitClipsAndIsCounted) {
  ReactionWheel w;
  w.fitted = true;
  w.time_constant = 0.0;
  WheelDrive d(w, kDt);
  d.demand(-0.5);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(d.step(0.0), -w.torque_limit);
  EXPECT_NEAR(d.stats().torque_limited_time, 10 * kDt, 1e-15);
  // A demand exactly at the limit (what a controller that clips its own demand sends) is at
  // the limit too: counted, so a loop's saturation is reported.
  d.demand(w.torque_limit);
  EXPECT_EQ(d.step(0.0), w.torque_limit);
  EXPECT_NEAR(d.stats().torque_limited_time, 11 * kDt, 1e-15);
}

TEST(WheelDrive, AtTheSpeedLimitTheDriveDoesNotSpeedItUpButSlowsItDown) {
  ReactionWheel w;
  w.fitted = true;
  w.time_constant = 0.0;
  WheelDrive d(w, kDt);
  d.demand(0.05);
  EXPECT_EQ(d.step(w.speed_limit), 0.0);         // would speed it up
  EXPECT_EQ(d.step(-w.speed_limit), 0.05);       // slows it down
  EXPECT_EQ(d.step(0.9 * w.speed_limit), 0.05);  // below the limit
  EXPECT_NEAR(d.stats().speed_limited_time, kDt, 1e-15);
  EXPECT_EQ(d.stats().peak_speed, w.speed_limit);
}

}  // namespace
}  // namespace fssim::devices
