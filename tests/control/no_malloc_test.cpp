// The control step does not allocate: once a closed-loop run is under way, many physics steps
// with every loop ticking (station keeping's allocation and model update, the end-effector
// loop's Jacobian, joint tracking) make no heap allocation at all, on top of the devices' own
// guarantee (tests/devices/device_set_test.cpp).

#include <gtest/gtest.h>

#include <memory>

#include "control/control_test_util.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/malloc_counter.hpp"

namespace fssim::control {
namespace {

// Steps before counting (first ticks, first telemetry, the mocap stream's first frames) and
// steps counted: 3 s, 30 ticks of every 10 Hz loop, 300 mocap frames.
constexpr long kWarmup = 2000, kCounted = 3000;

long allocationsOfSteps(const std::string& scenario) {
  auto s = std::make_shared<const Scenario>(test::editedScenario(scenario));
  Simulation sim(s);
  EXPECT_NE(sim.control(), nullptr);
  for (long k = 0; k < kWarmup; ++k) sim.step();
  test::startCountingAllocations();
  for (long k = 0; k < kCounted; ++k) sim.step();
  const long n = test::stopCountingAllocations();
  EXPECT_TRUE(sim.error().empty()) << sim.error();
  return n;
}

TEST(ControlNoMalloc, StationKeepingStepsDoNotAllocate) {
  EXPECT_EQ(allocationsOfSteps("station_keeping"), 0);
}

TEST(ControlNoMalloc, EndEffectorTrackingStepsDoNotAllocate) {
  EXPECT_EQ(allocationsOfSteps("ee_tracking"), 0);
}

TEST(ControlNoMalloc, JointTrackingStepsDoNotAllocate) {
  EXPECT_EQ(allocationsOfSteps("joint_tracking"), 0);
}

TEST(ControlNoMalloc, TheCounterIsLive) {
  test::startCountingAllocations();
  auto p = std::make_unique<std::vector<double>>(1000);
  EXPECT_GE(test::stopCountingAllocations(), 1);
}

}  // namespace
}  // namespace fssim::control
