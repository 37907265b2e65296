// Input a lab types by mistake, and messages that did not say enough (issue 26, items 8, 11,
// 13, 14): duplicate keys in every kind of YAML file, implausible commands, files too large,
// non-UTF-8 run files, write errors without a reason, and a few messages that named the wrong
// thing or nothing.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"

// GCC 12's -Wrestrict false positive on std::string concatenation (GCC bug 105329).
#pragma GCC diagnostic ignored "-Wrestrict"

namespace fssim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

std::string shipped(const std::string& rel) { return test::readText(test::sourceDir() / rel); }

// 1-based line of the first occurrence of `what` in `text`.
int lineOf(const std::string& text, const std::string& what) {
  const std::size_t at = text.find(what);
  return at == std::string::npos
             ? -1
             : 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

std::string run(const fs::path& scenario, const fs::path& out, const std::string& extra = "") {
  return "run '" + scenario.string() + "' --no-render -o '" + out.string() + "' " + extra;
}

// Item 8: `duration: 5` appended to joint_B ran 20 of 20 s; now exit 2 naming both lines.
TEST(CliInputs, DuplicateKeyInAScenarioIsRefused) {
  test::TempDir dir("in_dup_s");
  const std::string text = shipped("scenarios/joint_B.yaml");
  const auto file = dir / "dup.yaml";
  test::writeText(file, text + "duration: 5\n");
  const int first = lineOf(text, "duration: 20");
  const int second = 1 + static_cast<int>(std::count(text.begin(), text.end(), '\n'));
  const test::CliResult r = test::runFssim(run(file, dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr(fmt::format("dup.yaml:{}: key 'duration': duplicate key: first "
                                              "on line {}, again on line {}",
                                              second, first, second)));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// A testbed (nested: a link type's servo map) and a sweep file (a parameter's map).
TEST(CliInputs, DuplicateKeyInATestbedAndASweepIsRefused) {
  test::TempDir dir("in_dup_tb");
  std::string tb = shipped("models/fss_marsman_nominal.yaml");
  const std::string servo = "servo: {gear_ratio: 30, motor_inertia: 29000}";
  ASSERT_NE(tb.find(servo), std::string::npos);
  tb.replace(tb.find(servo), servo.size(),
             "servo: {gear_ratio: 30, motor_inertia: 29000, gear_ratio: 50}");
  test::writeText(dir / "tb.yaml", tb);
  test::writeText(dir / "s.yaml",
                  "testbed: tb.yaml\nduration: 1\ncommands:\n"
                  "  - {type: step, link: B, start: 0, end: 0.5, velocity_deg_s: 5}\n");
  test::CliResult r = test::runFssim(run(dir / "s.yaml", dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  const int line = lineOf(tb, "gear_ratio: 50");
  EXPECT_THAT(r.output, HasSubstr(fmt::format("tb.yaml:{}: key 'link_types.marsman.servo."
                                              "gear_ratio': duplicate key: first on line {}, "
                                              "again on line {}",
                                              line, line, line)));
  EXPECT_FALSE(fs::exists(dir / "out"));

  test::writeText(dir / "joint_B.yaml", shipped("scenarios/joint_B.yaml"));
  test::writeText(dir / "sw.yaml",
                  "name: dup\nscenario: joint_B.yaml\nparameters:\n"
                  "  - name: tilt\n    path: scenario.devices.table_tilt.angle_urad\n"
                  "    values: [1, 2]\n    values: [3]\n"
                  "metrics:\n  - {name: d, summary: base.drift.x}\n");
  r = test::runFssim("sweep '" + (dir / "sw.yaml").string() + "' -o '" + (dir / "sweep").string() +
                     "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("sw.yaml:7: key 'parameters[0].values': duplicate key: first "
                                  "on line 6, again on line 7"));
  EXPECT_FALSE(fs::exists(dir / "sweep"));
}

// Item 11: beyond the driver's 21 rad/s, and a 0.9 ms move (degrees given with a rad/s speed):
// the run goes ahead, warned on stderr and flagged in summary.json, naming file, line, key.
TEST(CliInputs, ImplausibleCommandsAreWarnedAndFlagged) {
  test::TempDir dir("in_warn");
  const auto file = dir / "fast.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 2\ncommands:\n"
                  "  - {type: move, link: A, start: 0.5, to_deg: 30, speed: 100}\n"
                  "  - {type: move, link: B, start: 1.0, to_deg: 0.785, speed: 15}\n");
  const test::CliResult r = test::runFssim(run(file, dir / "out", "--max-duration 0.2"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr(fmt::format("fssim run: warning: {}", file.string()) +
                                  ":4: key 'commands[0].speed': link A is asked for 100 rad/s "
                                  "(5730 deg/s), beyond its driver's velocity limit 20.99 rad/s"));
  EXPECT_THAT(r.output, HasSubstr(":5: key 'commands[1].speed': link B is to move 0.785 deg in "
                                  "0.913 ms at 15 rad/s (859.4 deg/s), shorter than a tenth "
                                  "of a ground-station period (100 ms)"));
  EXPECT_THAT(r.output, HasSubstr("did you mean 'speed_deg_s'?"));
  const auto j = nlohmann::json::parse(test::readText(dir / "out" / "summary.json"));
  EXPECT_TRUE(j["flagged"].get<bool>());
  // A's move: beyond the limit and 5 ms long; B's: 0.9 ms long.
  ASSERT_EQ(j["input_warnings"].size(), 3u);
  EXPECT_THAT(j["input_warnings"][0].get<std::string>(), HasSubstr("velocity limit"));
  EXPECT_THAT(r.output, HasSubstr(fmt::format("** FLAGGED: {}:5:", file.string())));
  // Shipped scenarios warn about nothing (the calibration campaigns' 40-95 ms moves included).
  for (const char* name : {"joint_B", "calibration_campaign_designed"}) {
    const test::CliResult ok =
        test::runFssim(run(test::sourceDir() / "scenarios" / fmt::format("{}.yaml", name),
                           dir / name, "--max-duration 0.1"));
    EXPECT_THAT(ok.output, Not(HasSubstr("warning"))) << name;
  }
}

// A start beyond the firmware's 85 deg joint-limit rule ran without a word while the firmware
// refused every hold (a new user's q_deg A 88): warned, naming initial.q_deg.A and its line; a
// start inside the rule (84.9 deg) is not.
TEST(CliInputs, AStartBeyondTheFirmwareJointLimitIsWarned) {
  test::TempDir dir("in_start");
  for (const double a : {88.0, -86.0, 84.9}) {
    const auto file = dir / fmt::format("start{}.yaml", a);
    test::writeText(file, fmt::format("testbed: models/fss_marsman_nominal.yaml\nduration: 1\n"
                                      "initial:\n  q_deg: {{B: 10, A: {}}}\n",
                                      a));
    const test::CliResult r = test::runFssim(run(file, dir / fmt::format("out{}", a)));
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const auto j =
        nlohmann::json::parse(test::readText(dir / fmt::format("out{}", a) / "summary.json"));
    if (std::abs(a) < 85.0) {
      EXPECT_FALSE(j["flagged"].get<bool>()) << r.output;
      continue;
    }
    EXPECT_THAT(r.output, HasSubstr(fmt::format("{}:4: key 'initial.q_deg.A': link A starts at "
                                                "{} deg, beyond the firmware's joint-limit rule",
                                                file.string(), a)));
    EXPECT_TRUE(j["flagged"].get<bool>());
    ASSERT_EQ(j["input_warnings"].size(), 1u);
  }
}

// Flag checks printed CLI11's range, up to a 300-digit 1.8e308 ("Value 0 not in range 0.000000
// to 1797693..."): now a short message naming the flag and what it must be.
TEST(CliInputs, AFlagOutOfRangeSaysWhatItMustBe) {
  struct Case {
    const char* args;
    const char* says;
  };
  const fs::path sweep = test::sourceDir() / "studies" / "bench_sweep.yaml";
  const fs::path scn = test::sourceDir() / "scenarios" / "default.yaml";
  for (const Case& c : {Case{"sweep {} --workers 0", "--workers: 0 must be greater than 0"},
                        Case{"run {} --max-duration abc", "--max-duration: 'abc' is not a number"},
                        Case{"run {} --max-duration -1", "--max-duration: -1 must be greater than 0"},
                        Case{"run {} --max-duration inf", "--max-duration: 'inf' is not a number"}}) {
    const std::string target = std::string(c.args).rfind("sweep", 0) == 0 ? sweep.string()
                                                                            : scn.string();
    const test::CliResult r = test::runFssim(fmt::format(fmt::runtime(c.args), target));
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(c.says));
    EXPECT_THAT(r.output, Not(HasSubstr("179769")));
  }
}

// Item 14: 1999 s at state_every 1 wrote 1.31 GB with no estimate; now refused up front naming
// outputs.state_every and a value that fits; every run prints its estimate.
TEST(CliInputs, ALargeOutputIsEstimatedAndRefusedUnlessAsked) {
  test::TempDir dir("in_large");
  const auto file = dir / "long.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 1999\n"
                  "outputs:\n  state_every: 1\n");
  test::CliResult r = test::runFssim(run(file, dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("long.yaml:4: key 'outputs.state_every': this run would write "
                                  "about"));
  EXPECT_THAT(r.output, HasSubstr("pass --allow-large-output"));
  EXPECT_FALSE(fs::exists(dir / "out"));
  // Shortened, the same scenario is small: estimated and run.
  r = test::runFssim(run(file, dir / "out", "--max-duration 0.05"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("fssim run: expected outputs: state.csv 52 rows x"));
}

// Item 13: a non-UTF-8 byte in telemetry.csv or in state.csv's header made `fssim view` exit 1
// with "[json.exception.type_error.316]" and no file or line.
TEST(CliInputs, ViewNamesTheFileAndLineOfANonUtf8Byte) {
  test::TempDir dir("in_utf8");
  const fs::path run_dir = dir / "run";
  ASSERT_EQ(
      test::runFssim("run --max-duration 0.5 --no-render -o '" + run_dir.string() + "'").exit_code,
      0);
  for (const std::string name : {"telemetry.csv", "state.csv"}) {
    test::TempDir copy("in_utf8_copy");
    for (const auto& e : fs::directory_iterator(run_dir))
      fs::copy_file(e.path(), copy / e.path().filename().string());
    std::string text = test::readText(copy / name);
    const int line = name == "state.csv" ? 1 : 3;
    std::size_t at = 0;
    for (int l = 1; l < line; ++l) at = text.find('\n', at) + 1;
    text.insert(at + 1, "\xff");  // inside the header's first name, or a row's time
    test::writeText(copy / name, text);
    const fs::path html = dir / fmt::format("{}.html", name);
    const test::CliResult r =
        test::runFssim("view '" + copy.path().string() + "' -o '" + html.string() + "'");
    EXPECT_THAT(r.output, HasSubstr(fmt::format("{}:{}: byte 0xFF at column 2 is not UTF-8 text",
                                                name, line)));
    EXPECT_THAT(r.output, Not(HasSubstr("json.exception")));
    if (name == "state.csv") {  // the scene cannot be shown: refused
      EXPECT_EQ(r.exit_code, 2) << r.output;
      EXPECT_FALSE(fs::exists(html));
    } else {  // as any telemetry.csv the viewer cannot read: its plots left out, with a notice
      EXPECT_EQ(r.exit_code, 0) << r.output;
      EXPECT_THAT(r.output, HasSubstr("(telemetry plots left out)"));
      EXPECT_TRUE(fs::exists(html));
    }
  }
}

// Item 16: summary.json names its units; a loop's errors print like the drift line (mm, deg)
// beside their configured bound.
TEST(CliInputs, SummaryUnitsAndLoopErrorsBesideTheirBounds) {
  test::TempDir dir("in_units");
  const test::CliResult r = test::runFssim(
      run(test::sourceDir() / "scenarios/station_keeping.yaml", dir / "out", "--max-duration 2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("station_keeping position error max "));
  EXPECT_THAT(r.output, HasSubstr(" mm (abort_error 500 mm: held); yaw error max "));
  EXPECT_THAT(r.output, HasSubstr(" deg (abort_yaw_deg 90 deg: held)"));
  EXPECT_THAT(r.output, Not(HasSubstr("position_error_true_max_m")));
  const auto j = nlohmann::json::parse(test::readText(dir / "out" / "summary.json"));
  EXPECT_EQ(j["units"]["timestep"], "s");
  EXPECT_EQ(j["units"]["base.*.yaw"], "rad");
  EXPECT_EQ(j["units"]["suffixes"]["_Nm"], "N m");
  const auto& b = j["control"]["station_keeping"]["bounds"];
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0]["figure"], "position_error_true_max_m");
  EXPECT_DOUBLE_EQ(b[0]["bound"].get<double>(), 0.5);
  EXPECT_TRUE(b[0]["held"].get<bool>());
  // Every number of the summary's top level and of its fixed objects has a unit or is a count.
  for (const char* k : {"timestep", "duration", "t_end", "ground_rate_hz", "com_drift"})
    EXPECT_TRUE(j["units"].contains(k)) << k;
}

// Item 13: a full disk said "error while writing X.tmp.PID" without the reason. A file-size
// limit (ulimit -f, SIGXFSZ ignored) makes the write fail as a full disk does.
TEST(CliInputs, AFailedWriteSaysWhy) {
  test::TempDir dir("in_full");
  const test::CliResult r =
      test::runFssim("run --max-duration 1 --no-render -o '" + (dir / "out").string() + "'",
                     "trap '' XFSZ; ulimit -f 8;");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("error while writing"));
  EXPECT_THAT(r.output, HasSubstr(".tmp."));
  EXPECT_THAT(r.output, HasSubstr(": File too large"));
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
}

// Item 13: `timestep: 1` was blamed on the ground-station period instead of the devices.
TEST(CliInputs, ATimestepAboveTheFirmwarePeriodGetsTheDeviceBound) {
  test::TempDir dir("in_dt");
  const auto file = dir / "dt.yaml";
  test::writeText(file, "testbed: models/fss_marsman_nominal.yaml\ntimestep: 1\nduration: 20\n");
  const test::CliResult r = test::runFssim(run(file, dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("dt.yaml:2: key 'timestep': timestep 1 s is too large for the "
                                  "devices: at most the firmware period 0.1 s"));
  EXPECT_THAT(r.output, Not(HasSubstr("ground-station")));
}

// Item 13: a 3,000-byte key was echoed whole (in a scenario and in a --fault flag).
TEST(CliInputs, ALongKeyIsCutInMessages) {
  test::TempDir dir("in_long");
  const std::string key(3000, 'x');
  const auto file = dir / "k.yaml";
  test::writeText(file,
                  "testbed: models/fss_marsman_nominal.yaml\nduration: 1\n? " + key + "\n: 1\n");
  const test::CliResult r = test::runFssim(run(file, dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("... (3000 bytes)': unknown key"));
  EXPECT_LT(r.output.size(), 400u) << r.output.size();
  const test::CliResult f = test::runFssim("twin models/fss_marsman_nominal.yaml --fault " + key +
                                           "=1 -o '" + (dir / "t").string() + "'");
  EXPECT_EQ(f.exit_code, 2) << f.output.substr(0, 300);
  EXPECT_LT(f.output.size(), 600u);
}

// Item 13: `--fault telemetry.los=0.1` got no did-you-mean.
TEST(CliInputs, AMistypedFaultGetsADidYouMean) {
  test::TempDir dir("in_fault");
  const test::CliResult r =
      test::runFssim("twin models/fss_marsman_nominal.yaml --fault telemetry.los=0.1 -o '" +
                     (dir / "t").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("(did you mean 'telemetry.loss'?)"));
  EXPECT_FALSE(fs::exists(dir / "t"));
}

// Item 13: a sweep path with an unknown key named it twice ("... 'scenario.durationx': key
// 'durationx': unknown key").
TEST(CliInputs, AnUnknownSweepPathNamesTheKeyOnce) {
  test::TempDir dir("in_sweep");
  test::writeText(dir / "joint_B.yaml", shipped("scenarios/joint_B.yaml"));
  test::writeText(dir / "sw.yaml",
                  "name: k\nscenario: joint_B.yaml\nparameters:\n"
                  "  - {name: p, path: scenario.durationx, values: [1, 2]}\n"
                  "metrics:\n  - {name: d, summary: base.drift.x}\n");
  const test::CliResult r = test::runFssim("sweep '" + (dir / "sw.yaml").string() + "' -o '" +
                                           (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("unknown parameter path 'scenario.durationx': unknown key (did "
                                  "you mean 'duration'?)"));
  const std::size_t first = r.output.find("durationx");
  EXPECT_EQ(r.output.find("durationx", first + 1), std::string::npos) << r.output;
}

// Item 13: a twin opened from a testbed wrote "duration": 0.0 beside its t_end.
TEST(CliInputs, ATestbedTwinSummaryGivesTheSpanItRan) {
  test::TempDir dir("in_twin");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  const test::CliResult r = test::runFssim(
      "twin models/fss_marsman_nominal.yaml --duration 0.3 --speed 10 --links-base " +
      b.links_base.str() + " --ground " + b.ground.str() + " -o '" + (dir / "t").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(test::readText(dir / "t" / "summary.json"));
  EXPECT_NEAR(j["t_end"].get<double>(), 0.3, 1e-9);
  EXPECT_DOUBLE_EQ(j["duration"].get<double>(), j["t_end"].get<double>());
}

}  // namespace
}  // namespace fssim
