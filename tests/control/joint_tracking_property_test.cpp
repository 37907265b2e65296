// Joint tracking beats open loop on every shipped joint maneuver (issue 27, item 3): each
// shipped scenario whose command plan moves a joint (scenarios/*.yaml) runs once with the plan
// sent open loop and once closed on telemetry (control.joint_tracking over every link: the
// plan's rate, the drivers' lead of driver_feedforward.hpp, the correction). Over the state
// rows the closed loop's largest joint error must be at least kRatio times smaller than the
// open loop's. Scenarios with ideal servos have no driver lag to remove (the open loop is exact
// to the wire's float32), those whose end-effector loop owns the arm have no joint plan, those
// with position targets are refused under joint tracking (a loop of their own): skipped by
// name in the output. Under station keeping the same bounds hold, the lead taking the station
// keeper's base wrench, except kStationKeptSteps for a stepping plan (below). Each run is cut at
// kSpan (the plans' first moves).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "control/control_test_util.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::control {
namespace {

using test::editedScenario;
using test::runInMemory;

constexpr double kRatio = 5.0;
// Not shortened under ASan: over the first 2 s the loop is still in its first move's transient
// (4.5-4.9x on default, joint_tracking, bearing_contact), and the claim is the maneuver's.
constexpr double kSpan = 6.0;  // [s]
constexpr double kMovedMin = 1e-3;  // [rad] a joint the plan moves by less is not a maneuver
// A plan that steps a joint's velocity (constant or ramp segments starting or ending at speed)
// asks for an infinite acceleration: the driver's P loop then leaves the link behind by about
// H*_ii dv / B_i within H*_ii / B_i (~40 ms) whatever the ground station sends at 10 Hz
// (docs/CONTROL.md, "Joint tracking"): there the loop must only be no worse than open loop.
constexpr double kNoWorse = 1.1;
// Under station keeping the lead takes the base wrench the station keeper commands each tick
// (driver_feedforward.hpp): a smooth plan is held to kRatio there too (first 6 s: station_keeping
// 0.0042 vs 0.263 deg, 62x; station_keeping_default 0.065 vs 0.79 deg, 12x; on main, whose lead
// took the free-floating base, 3.8x and 2.2x). A plan that steps a joint's velocity keeps its
// steps' floor, but the station keeper's load on the joints (its thrusters firing at the motion
// capture's noise) is what open loop leaves: kStationKeptSteps there (the reactionless plan,
// velocity steps at every tick: 0.0038 vs 0.0178 deg, 4.7x, the floor being the 0.0033 deg the
// same plan leaves without station keeping, reactionless_emulated; 0.8x on main).
constexpr double kStationKeptSteps = 4.0;

bool stepsVelocity(const CommandPlan& p) {
  for (const VelocitySegment& g : p.segments()) {
    const bool steps = g.profile == VelocityProfile::Constant
                           ? g.v != 0.0
                           : g.profile == VelocityProfile::Ramp && (g.v != 0.0 || g.v_end != 0.0);
    if (steps) return true;
  }
  return false;
}

TEST(JointTrackingProperty, OnEveryShippedJointManeuverTheLoopBeatsOpenLoop5x) {
  test::MujocoWarningGuard guard;
  int compared = 0;
  for (const auto& f : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (f.path().extension() != ".yaml") continue;
    const std::string name = f.path().stem().string();
    const Scenario probe = editedScenario(name);
    const ControlSpec* c = controlOf(probe);
    const bool targets = std::any_of(probe.commands.begin(), probe.commands.end(),
                                     [](const ScenarioCommand& k) { return k.type == "target"; });
    const char* skip = probe.devices.servo == devices::ServoMode::Ideal ? "ideal servos"
                       : c && c->end_effector                           ? "end-effector loop"
                       : targets ? "position targets: a loop of their own, refused under tracking"
                           : nullptr;
    if (skip != nullptr) {
      std::printf("%s: skipped (%s)\n", name.c_str(), skip);
      continue;
    }
    const Scenario open = editedScenario(name, [](YAML::Node& n) {
      if (n["control"]) n["control"].remove("joint_tracking");
      if (n["control"] && n["control"].size() == 0) n.remove("control");
    });
    const RunResult ro = runInMemory(open, kSpan);
    ASSERT_TRUE(ro.complete) << name << ": " << ro.error;
    double moved = 0.0;
    const double open_err = test::jointErrorMax(open, ro.state, &moved);
    if (moved < kMovedMin) {
      std::printf("%s: skipped (no joint maneuver in the first %g s)\n", name.c_str(), kSpan);
      continue;
    }
    const Scenario closed = editedScenario(name, [](YAML::Node& n) {
      if (!n["control"]["joint_tracking"])
        n["control"]["joint_tracking"] = YAML::Load("{gain: 2.0, max_speed_deg_s: 60}");
    });
    const RunResult rc = runInMemory(closed, kSpan);
    ASSERT_TRUE(rc.complete) << name << ": " << rc.error;
    const double closed_err = test::jointErrorMax(closed, rc.state);
    const bool steps = stepsVelocity(open.plan);
    const bool kept = c && c->station_keeping;
    std::printf("%s: max joint error %.3g deg closed, %.3g deg open loop (%.1fx)%s\n", name.c_str(),
                closed_err * 180 / M_PI, open_err * 180 / M_PI, open_err / closed_err,
                kept    ? "; station kept"
                : steps ? "; the plan steps a joint's velocity"
                        : "");
    if (kept && steps) {
      EXPECT_LT(kStationKeptSteps * closed_err, open_err) << name;
    } else if (steps) {
      EXPECT_LT(closed_err, kNoWorse * open_err) << name;
    } else {
      EXPECT_LT(kRatio * closed_err, open_err) << name;
      ++compared;
    }
  }
  EXPECT_GE(compared, 3);
}

}  // namespace
}  // namespace fssim::control
