// Station keeping faster than the ground station (issue 27, a new user's finding): the arm's
// momentum the feedforward differences changes once per ground tick (commands and telemetry at
// the ground rate), so a loop at N times that rate used to give the whole change within one of
// its own periods, a spike N times the reaction that tripped the authority gate (rate 50 Hz on
// station_keeping.yaml: 36 mm after 6 s, 257 mm after 30 s, against 0.80 mm at 10 Hz). Over
// every shipped station-keeping scenario, the loop run at faster rates (up to the motion
// capture's, whole multiples of the ground rate) must hold the base as well as at the
// scenario's own rate, within kSlack; other rates above the ground rate are refused.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "control/control_test_util.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::control {
namespace {

using test::editedScenario;
using test::runInMemory;

constexpr double kSpan = 6.0;   // [s] the first arm moves of every shipped scenario
constexpr double kSlack = 1.5;  // faster loop's max position error / the own rate's
constexpr double kFloor = 2e-4;  // [m] errors below this (motion capture noise level) pass

double positionErrorMax(const std::string& name, double rate_hz) {
  const Scenario s = editedScenario(name, [&](YAML::Node& n) {
    if (rate_hz > 0) n["control"]["station_keeping"]["rate_hz"] = rate_hz;
  });
  const RunResult r = runInMemory(s, kSpan);
  EXPECT_TRUE(r.complete) << name << " at " << rate_hz << " Hz: " << r.error;
  return test::figure(test::loopReport(r, "station_keeping"), "position_error_true_max_m");
}

TEST(StationKeepingRate, AFasterLoopHoldsTheBaseAsWellOnEveryShippedScenario) {
  test::MujocoWarningGuard guard;
  int checked = 0;
  for (const auto& f : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (f.path().extension() != ".yaml") continue;
    const std::string name = f.path().stem().string();
    const Scenario probe = editedScenario(name);
    const ControlSpec* c = controlOf(probe);
    if (c == nullptr || !c->station_keeping) continue;
    const double own = positionErrorMax(name, 0.0);
    const double own_rate = c->station_keeping->rate_hz;
    // Whole multiples of the ground rate (others are refused on load, below).
    for (const double mult : {2.0, 4.0, 5.0}) {
      const double rate = own_rate * mult;
      if (rate > c->mocap.rate_hz) continue;  // refused: faster than its input
      const double fast = positionErrorMax(name, rate);
      std::printf("%s: %g Hz %.3g mm, %g Hz %.3g mm\n", name.c_str(), own_rate, own * 1e3, rate,
                  fast * 1e3);
      EXPECT_LT(fast, std::max(kSlack * own, kFloor)) << name << " at " << rate << " Hz";
      ++checked;
    }
  }
  EXPECT_GE(checked, 6);
}

// A loop faster than the ground station but not a whole number of times per ground tick
// cannot hold the reaction over whole periods (at 25 Hz the 0.12 s holds straddled the 0.1 s
// ticks: 1.9 mm against 0.78 mm): refused on load at its key, naming the rates that work.
TEST(StationKeepingRate, ARateThatIsNotAWholeMultipleOfTheGroundRateIsRefused) {
  for (const double rate : {12.5, 25.0, 40.0 / 3.0}) {
    try {
      editedScenario("station_keeping", [&](YAML::Node& n) {
        n["control"]["station_keeping"]["rate_hz"] = rate;
      });
      ADD_FAILURE() << rate << " Hz accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), "control.station_keeping.rate_hz") << e.what();
      EXPECT_NE(std::string(e.what()).find("whole number of times per tick"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace fssim::control
