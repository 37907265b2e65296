// Scenario loading: what a valid file turns into, and each kind of bad input with its own
// message naming the file, the line and the key.
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

const char* kHeader =
    "testbed: models/fss_marsman_nominal.yaml\n"
    "integrator: RK4\n"
    "timestep: 0.001\n"
    "duration: 10\n";

struct Loaded {
  test::TempDir dir{"scenario"};
  std::filesystem::path file;
  Scenario load(const std::string& text) {
    file = dir / "s.yaml";
    test::writeText(file, text);
    return loadScenario(file, {});
  }
};

// Loads `text` expecting an InputError; returns it.
InputError loadError(const std::string& text, std::string* file = nullptr) {
  Loaded l;
  try {
    l.load(text);
  } catch (const InputError& e) {
    if (file) *file = l.file.string();
    return e;
  }
  ADD_FAILURE() << "no InputError for:\n" << text;
  return InputError("", 0, "", "");
}

TEST(ScenarioLoad, MovesChainFromThePlannedPositionAndDelaysFollowThePreviousCommand) {
  Loaded l;
  const Scenario s =
      l.load(std::string(kHeader) +
             "initial: {q_deg: {B: 10}}\n"
             "commands:\n"
             "  - {type: move, link: B, start: 1, to_deg: 40, speed_deg_s: 10}\n"
             "  - {type: move, link: B, delay: 0.5, to_deg: -20, duration: 2,\n"
             "     profile: cosine, capture: true}\n"
             "  - {type: step, link: A, delay: 0.25, duration: 1, velocity_deg_s: 5}\n");
  ASSERT_EQ(s.commands.size(), 3u);
  constexpr double kTimeTol = 1e-12;
  EXPECT_NEAR(s.commands[0].t0, 1.0, kTimeTol);
  EXPECT_NEAR(s.commands[0].t1, 4.0, kTimeTol);  // 30 deg at 10 deg/s
  EXPECT_NEAR(s.commands[1].t0, 4.5, kTimeTol);
  EXPECT_NEAR(s.commands[1].q_from, 40 * kDeg, 1e-15);
  EXPECT_NEAR(s.commands[2].t0, 6.75, kTimeTol);
  // Planned displacement of B: 10 deg start, +30, -60.
  const int B = s.testbed.linkIndex("B");
  EXPECT_NEAR(s.q_initial[B] + s.plan.displacement(B, 10.0), -20 * kDeg, 1e-14);
  ASSERT_EQ(s.captures.size(), 1u);
  EXPECT_EQ(s.captures[0].trigger, CaptureRequest::Trigger::Rest);
  EXPECT_NEAR(s.captures[0].t, 6.5, kTimeTol);
  EXPECT_EQ(s.steps, 10000);
  EXPECT_EQ(s.steps_per_tick, 100);
  EXPECT_EQ(s.name, "s");
  EXPECT_EQ(s.outputs.dir, std::filesystem::path("out") / "s");
}

// The table's disturbances act on the servicer only: a target on a tilted table kept its speed
// (a new user's finding). Refused at the key until vehicles feel them; the tube (on the base
// only by definition) and per-pad drag by name stay accepted.
TEST(ScenarioLoad, TableDisturbancesAreRefusedWithVehicles) {
  const std::string tb =
      "testbed:\n  file: models/fss_marsman_nominal.yaml\n  overrides:\n    vehicles:\n"
      "      - {name: target, mass: 5.0, inertia: [0.05, 0.05, 0.08], footprint: [0.3, 0.2, "
      "0.3], com_height: 0.15, pose: {x: -1.0, y: 1.0, yaw_deg: 30}}\nduration: 1\n";
  const struct {
    const char *devices, *key;
    int line;
  } cases[] = {
      {"devices: {table_tilt: {angle_urad: 1000, direction_deg: 0}}\n", "devices.table_tilt", 7},
      {"devices:\n  bearings: {drag_time_constant: 3}\n", "devices.bearings.drag_time_constant",
       8}};
  for (const auto& c : cases) {
    const InputError e = loadError(tb + c.devices);
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_EQ(e.line(), c.line) << e.what();
    EXPECT_THAT(std::string(e.what()), HasSubstr("vehicle 'target'")) << e.what();
  }
  Loaded l;
  EXPECT_NO_THROW(l.load(tb + "devices: {bearings: {pads: {base: {drag: 1}}}}\n"));
  EXPECT_NO_THROW(l.load(tb + "devices: {table_tilt: {angle_urad: 0, direction_deg: 0}}\n"));
}

TEST(ScenarioLoad, InlineTestbedOverridesApply) {
  Loaded l;
  const Scenario s = l.load(
      "testbed:\n"
      "  file: models/fss_marsman_nominal.yaml\n"
      "  overrides: {base: {mass: 15.5}}\n"
      "duration: 1\n");
  EXPECT_EQ(s.testbed.base.mass, 15.5);
  EXPECT_EQ(s.testbed.links.size(), 4u);
}

// A testbed file's own error, reached through a scenario, names the testbed file's line: as a
// plain path, as {file} alone and as {file, overrides} that leave the bad key alone.
TEST(ScenarioLoad, AnErrorInTheTestbedFileNamesItsOwnLineWhicheverWayTheScenarioNamesIt) {
  test::TempDir dir{"scenario_tb"};
  std::string tb = test::readText(test::sourceDir() / "models" / "fss_marsman_nominal.yaml");
  const std::string good = "  mass: 12.0";
  const std::size_t at = tb.find(good);
  ASSERT_NE(at, std::string::npos);
  tb.replace(at, good.size(), "  mass: -12.0");
  const int line = 1 + static_cast<int>(std::count(tb.begin(), tb.begin() + at, '\n'));
  test::writeText(dir / "tb.yaml", tb);
  const std::string refs[] = {"testbed: tb.yaml\n", "testbed: {file: tb.yaml}\n",
                              "testbed: {file: tb.yaml, overrides: {name: other}}\n"};
  for (const std::string& ref : refs) {
    test::writeText(dir / "s.yaml", ref + "duration: 1\n");
    try {
      loadScenario(dir / "s.yaml", {});
      ADD_FAILURE() << "no error for " << ref;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), (dir / "tb.yaml").string()) << ref << e.what();
      EXPECT_EQ(e.line(), line) << ref << e.what();
      EXPECT_EQ(e.key(), "base.mass") << ref << e.what();
    }
  }
}

struct BadCase {
  const char* name;
  std::string text;
  int line;
  const char* key;
  const char* message;
};

class ScenarioBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(ScenarioBadInput, NamesFileLineKeyAndSaysWhatIsWrong) {
  const BadCase& c = GetParam();
  std::string file;
  const InputError e = loadError(c.text, &file);
  EXPECT_EQ(e.file(), file) << e.what();
  EXPECT_EQ(e.line(), c.line) << e.what();
  EXPECT_EQ(e.key(), c.key) << e.what();
  EXPECT_THAT(std::string(e.what()), HasSubstr(c.message));
}

const std::string H = kHeader;  // lines 1-4

INSTANTIATE_TEST_SUITE_P(
    Cases, ScenarioBadInput,
    ::testing::Values(
        BadCase{"UnknownKey", H + "seeed: 3\n", 5, "seeed", "did you mean 'seed'"},
        BadCase{"UnknownLink",
                H + "commands:\n  - {type: step, link: Q, start: 0, end: 1, velocity_deg_s: 1}\n",
                6, "commands[0].link", "no link 'Q'"},
        BadCase{"NegativeTime",
                H + "commands:\n  - {type: step, link: A, start: -1, end: 1, velocity_deg_s: 1}\n",
                6, "commands[0].start", "must not be negative"},
        BadCase{"Overlap",
                H + "commands:\n"
                    "  - {type: step, link: A, start: 1, end: 3, velocity_deg_s: 1}\n"
                    "  - {type: step, link: B, start: 1, end: 3, velocity_deg_s: 1}\n"
                    "  - {type: move, link: A, start: 2, to_deg: 5, speed_deg_s: 1}\n",
                8, "commands[2]", "overlaps command 0"},
        BadCase{"CommandAfterTheEnd",
                H + "commands:\n  - {type: step, link: A, start: 9, end: 11, velocity_deg_s: 1}\n",
                6, "commands[0]", "after the scenario's duration"},
        BadCase{"MoveBeyondTheFirmwareLimit",
                H + "commands:\n  - {type: move, link: C, start: 0, to_deg: 88, speed_deg_s: 5}\n",
                6, "commands[0].to_deg", "outside its reach"},
        BadCase{
            "MoveFromTheWrongPlace",
            H + "commands:\n  - {type: move, link: C, from_deg: 5, to_deg: 8, speed_deg_s: 5}\n", 6,
            "commands[0]", "planned to be at 0 deg"},
        BadCase{"UnknownCommandType",
                H + "commands:\n  - {type: stpe, link: A, start: 0, end: 1, velocity_deg_s: 1}\n",
                6, "commands[0].type", "did you mean 'step'"},
        BadCase{"DurationNotWholeSteps",
                "testbed: models/fss_marsman_nominal.yaml\ntimestep: 0.003\nduration: 1\n", 3,
                "duration", "not a whole number of timesteps"},
        BadCase{"OverrideErrorPointsIntoTheScenario",
                "testbed:\n  file: models/fss_marsman_nominal.yaml\n"
                "  overrides:\n    base: {mass: -2}\nduration: 1\n",
                4, "testbed.overrides.base.mass", "must be positive"},
        BadCase{"MissingTestbedFile", "testbed: models/nope.yaml\nduration: 1\n", 1, "testbed",
                "not found"},
        BadCase{"NestedDevicesKeyAtTheTop", H + "devices:\n  servo: ideal\n  drag_time_constant: 90\n",
                7, "devices.drag_time_constant", "belongs under devices.bearings"},
        BadCase{"NestedMocapKeyAtTheTop", H + "devices: {position_sigma: 0.001}\n", 5,
                "devices.position_sigma", "belongs under devices.mocap"},
        BadCase{"ListKeyUnderDevices", H + "devices: {[a, b]: 1}\n", 5, "devices",
                "plain word"},
        BadCase{"BadDevicesKey", H + "devices: {telemetry: {los: 0.1}}\n", 5,
                "devices.telemetry.los", "unknown key"},
        BadCase{"CaptureBeforeTime", H + "captures: {times: [-0.5]}\n", 5, "captures.times[0]",
                "must not be negative"}),
    [](const ::testing::TestParamInfo<BadCase>& i) { return std::string(i.param.name); });

}  // namespace
}  // namespace fssim
