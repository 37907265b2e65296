// Station keeping when the actuators saturate (issue 27): holds drawn at random (seeded) over
// the yaw and position a lab may ask from the actuated FSS at rest (a hold up to 85 deg and
// 0.3 m away, abort_yaw_deg being 90), with tanks from a few tenths of a gram (spent within the
// first second: the wheel alone turns the base) to the full 100 g. A large step saturates the
// wheel (0.1 N m, 0.63 N m s) and the thrusters (0.3 N): the loop must approach within its
// braking (kBrakeShare of the authority), not overshoot, and, once the gas is spent, hold the
// yaw with the wheel without the position error it can no longer correct leaking into the
// torque through the composite inertia's coupling. On main, hold 60 deg from -30 deg with a
// 0.3 g tank peaked at 87.5 deg and settled at 81 deg.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "control/control_test_util.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "support/mujoco_guard.hpp"
#include "support/sanitizer.hpp"

namespace fssim::control {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::uint64_t kSeed = 2027;
constexpr int kCases = test::kAddressSanitizer ? 2 : 6;
constexpr double kDuration = 50.0;          // [s] the slowest turn (wheel alone, 85 deg) settles
constexpr double kSettledFrom = 45.0;       // [s] the settled window
constexpr double kYawOvershoot = 2.0 * kDeg;  // [rad] past the hold, along the turn
constexpr double kYawSettled = 0.5 * kDeg;    // [rad] mean error over the settled window
constexpr double kPosSettled = 0.005;       // [m] settled error (gas left)
constexpr double kGasLeft = 0.9;            // of the tank used at most: the gas lasted

struct Hold {
  double yaw0, yaw, x, y, tank;  // [rad], [rad], [m], [m], [kg]
};

Hold draw(int i) {
  std::mt19937_64 rng(kSeed + static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Hold h;
  h.yaw0 = (-45.0 + 90.0 * u(rng)) * kDeg;
  const double turn = (20.0 + 65.0 * u(rng)) * (u(rng) < 0.5 ? -1.0 : 1.0);
  h.yaw = h.yaw0 + turn * kDeg;
  const double r = 0.3 * u(rng), dir = 2.0 * M_PI * u(rng);
  h.x = r * std::cos(dir);
  h.y = r * std::sin(dir);
  // Log-uniform, alternately a tank spent within the first seconds (0.2 g to 5 g) and one that
  // lasts (60 g to 100 g: the approach and the firing at the mocap noise spend over 20 g in the
  // 50 s, so tanks of 5-25 g ran out before settling and left no case bounding the position).
  h.tank = i % 2 == 0 ? 2e-4 * std::pow(25.0, u(rng)) : 6e-2 * std::pow(5.0 / 3.0, u(rng));
  return h;
}

TEST(StationKeepingSaturation, LargeHoldsDoNotOvershootAndTheYawSettlesWhateverTheTank) {
  test::MujocoWarningGuard guard;
  int with_gas = 0;
  for (int i = 0; i < kCases; ++i) {
    const Hold h = draw(i);
    const Scenario s = test::editedScenario("station_keeping", [&](YAML::Node& n) {
      YAML::Node tb;
      tb["file"] = n["testbed"].as<std::string>();
      tb["overrides"]["base"]["thrusters"]["propellant"] = h.tank;
      n["testbed"] = tb;
      n["duration"] = kDuration;
      n["timestep"] = 0.002;
      n.remove("commands");
      n.remove("render");
      n["devices"]["servo"] = "ideal";  // the arm held still: nothing to emulate
      n["initial"]["base"]["yaw_deg"] = h.yaw0 / kDeg;
      YAML::Node sk = n["control"]["station_keeping"];
      sk["hold"]["x"] = h.x;
      sk["hold"]["y"] = h.y;
      sk["hold"]["yaw_deg"] = h.yaw / kDeg;
      sk["abort_error"] = 3.0;  // spent gas leaves the position free: the base circles the CoM
    });
    const RunResult r = test::runInMemory(s);
    ASSERT_TRUE(r.complete) << i << ": " << r.error;
    const auto t = r.state.series("t"), yaw = r.state.series("base_yaw");
    const auto x = r.state.series("base_x"), y = r.state.series("base_y");
    const auto gas = r.state.series("propellant_used");
    // The ground station's count of the gas runs a little ahead of the valves' (pulses cut to
    // whole steps): a tank it counted spent shows nearly all used.
    const bool gas_left = gas.back() < kGasLeft * h.tank;
    const double sgn = h.yaw > h.yaw0 ? 1.0 : -1.0;
    const double ex0 = h.x - x[0], ey0 = h.y - y[0], e0 = std::hypot(ex0, ey0);
    // Position overshoot: the base CoM's path past the hold along the approach. The base CoM
    // swings about the system's as the base turns (below), so what the test can claim with gas
    // left is that the overshoot stays within that swing (the position loop adds none of its
    // own; measured 5-131 mm against swings of 250-400 mm: loose, the loop counters part of the
    // swing) and that, settled, the base CoM stays within kPosSettled of the hold at every row.
    // With the gas spent the position is free (the base circles the system CoM): not bounded.
    double yaw_over = 0.0, pos_over = 0.0, yaw_end = 0.0, pos_end = 0.0, pos_peak = 0.0;
    int n_end = 0;
    for (std::size_t k = 0; k < t.size(); ++k) {
      const double ey = std::remainder(yaw[k] - h.yaw, 2.0 * M_PI);
      yaw_over = std::max(yaw_over, sgn * ey);
      if (e0 > 0.0) pos_over = std::max(pos_over, ((x[k] - h.x) * ex0 + (y[k] - h.y) * ey0) / e0);
      if (t[k] < kSettledFrom) continue;
      yaw_end += ey;
      pos_end += std::hypot(x[k] - h.x, y[k] - h.y);
      pos_peak = std::max(pos_peak, std::hypot(x[k] - h.x, y[k] - h.y));
      ++n_end;
    }
    ASSERT_GT(n_end, 0);
    // The base CoM's distance d from the system's (the arm held at its start): over a turn by
    // dpsi it swings by up to the chord 2 d sin(dpsi / 2) about the system CoM, which only the
    // thrusters move.
    const dyn::Model m(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal));
    dyn::Workspace ws(m);
    dyn::forwardKinematics(m, dyn::planarPose(0, 0, 0, m.base_com_height), s.q_initial, ws);
    const double d = (dyn::systemCom(m, ws) - ws.body[0].r_I).head<2>().norm();
    const double swing = 2.0 * d * std::sin(0.5 * std::abs(h.yaw - h.yaw0));
    yaw_end /= n_end;
    pos_end /= n_end;
    std::printf("hold %d: yaw %.1f -> %.1f deg, (%.3f, %.3f) m, tank %.2f g%s: yaw overshoot "
                "%.3g deg, settled %.3g deg; position overshoot %.3g mm (swing %.3g mm), settled %.3g mm "
                "(peak %.3g mm)\n",
                i, h.yaw0 / kDeg, h.yaw / kDeg, h.x, h.y, h.tank * 1e3,
                gas_left ? "" : " (spent)", yaw_over / kDeg, yaw_end / kDeg, pos_over * 1e3,
                swing * 1e3, pos_end * 1e3, pos_peak * 1e3);
    EXPECT_LT(yaw_over, kYawOvershoot) << i;
    EXPECT_LT(std::abs(yaw_end), kYawSettled) << i;
    if (gas_left) {
      ++with_gas;
      EXPECT_LT(pos_end, kPosSettled) << i;
      EXPECT_LT(pos_peak, kPosSettled) << i;
      EXPECT_LT(pos_over, swing + kPosSettled) << i;
    }
  }
  EXPECT_GT(with_gas, 0) << "no hold kept its gas: the position bounds asserted nothing";
}

// The user's case (from -30 deg, hold 60 deg, 0.3 g tank, arm still): on main 87.5 deg peak.
TEST(StationKeepingSaturation, TheWheelAloneTurnsTheBase90DegWithoutOvershoot) {
  test::MujocoWarningGuard guard;
  const Scenario s = test::editedScenario("station_keeping", [](YAML::Node& n) {
    YAML::Node tb;
    tb["file"] = n["testbed"].as<std::string>();
    tb["overrides"]["base"]["thrusters"]["propellant"] = 3e-4;
    n["testbed"] = tb;
    n["duration"] = kDuration;
    n["timestep"] = 0.002;
    n.remove("commands");
    n.remove("render");
    n["devices"]["servo"] = "ideal";
    n["initial"]["base"]["yaw_deg"] = -30.0;
    n["control"]["station_keeping"]["hold"] = YAML::Load("{x: 0, y: 0, yaw_deg: 60}");
    n["control"]["station_keeping"]["abort_error"] = 3.0;
  });
  const RunResult r = test::runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  const auto yaw = r.state.series("base_yaw");
  double peak = -M_PI;
  for (double v : yaw) peak = std::max(peak, v);
  std::printf("-30 -> 60 deg, 0.3 g tank: peak %.2f deg, end %.2f deg\n", peak / kDeg,
              yaw.back() / kDeg);
  EXPECT_LT(peak, 60.0 * kDeg + kYawOvershoot);
  EXPECT_NEAR(yaw.back(), 60.0 * kDeg, kYawSettled);
}

}  // namespace
}  // namespace fssim::control
