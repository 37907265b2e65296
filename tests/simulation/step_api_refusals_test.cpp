// The step API refuses what cannot be done instead of doing nothing or diverging: velocity
// commands the link's command decoder drops on the wire (NaN, inf, beyond the driver's 32-bit
// velocity register), non-finite times, ending a run before where it is; advanceTo lands on the
// steps stepsTo counts.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

constexpr double kInf = std::numeric_limits<double>::infinity();

Simulation openNominal() {
  return Simulation(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")), TestbedOptions{});
}

TEST(StepApiRefusals, VelocityCommandsTheWireRefuses) {
  test::MujocoWarningGuard guard;
  Simulation sim = openNominal();
  const ServoParams& sp = sim.model().testbed().links[1].servo;
  // (2^31 - 1) x 0.1 counts/s / 624339 counts/rad.
  EXPECT_NEAR(maxVelocityCommand(sp), 343.96, 0.005);
  const double limit = maxVelocityCommand(sp);
  for (double v : {std::nan(""), kInf, -kInf, 1e308, std::nextafter(limit, kInf), -344.0}) {
    try {
      sim.sendVelocityCommand(1, v);
      ADD_FAILURE() << v << " taken";
    } catch (const std::invalid_argument& e) {
      EXPECT_THAT(e.what(), HasSubstr("rad_per_s = "));
      EXPECT_THAT(e.what(), HasSubstr("for link B"));
      EXPECT_THAT(e.what(), HasSubstr("decoder refuses it"));
    }
  }
  sim.sendVelocityCommand(1, 0.2);
  sim.advanceTo(0.2);
  EXPECT_FALSE(sim.diverged()) << sim.error();
  EXPECT_GT(sim.qdot(1), 0.0);
}

TEST(StepApiRefusals, TimesAndEnds) {
  test::MujocoWarningGuard guard;
  Simulation sim = openNominal();
  EXPECT_THROW(sim.advanceTo(std::nan("")), std::invalid_argument);
  EXPECT_THROW(sim.advanceTo(kInf), std::invalid_argument);  // without an end: would never return
  EXPECT_THROW(sim.stepsTo(-kInf), std::invalid_argument);
  EXPECT_EQ(sim.stepsTo(-1.0), 0);
  EXPECT_EQ(sim.stepsTo(0.5), 500);
  EXPECT_EQ(sim.stepsTo(1e300), std::numeric_limits<long>::max());  // no end
  EXPECT_EQ(sim.advanceTo(0.0105), 11);  // the first step at or after t
  EXPECT_EQ(sim.stepsTo(0.011), 0);      // 11 x 0.001 is 0.011 to within 1e-9 s
  sim.endAfter(20);
  EXPECT_EQ(sim.stepsTo(1e300), 9);  // to the end
  EXPECT_THROW(sim.endAfter(5), std::invalid_argument);
  EXPECT_EQ(sim.totalSteps(), 20);
  sim.endAfter(11);  // ends here
  EXPECT_TRUE(sim.finished());
}

}  // namespace
}  // namespace fssim
