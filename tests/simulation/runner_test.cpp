// Running scenarios: conservation laws on ideal bearings, the mirror-symmetric two-arm case,
// the path-only property of single-joint maneuvers, every shipped scenario, reproducibility,
// divergence handling (the `fssim run` command: tests/cli).
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/render/image.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/render/state_csv.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/outputs.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

std::filesystem::path scenarioPath(const std::string& name) {
  return test::sourceDir() / "scenarios" / (name + ".yaml");
}

RunResult runInMemory(const Scenario& s, double max_duration = 0.0) {
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  o.max_duration = max_duration;
  return runScenario(s, o);
}

double maxAbs(const StateSamples& st, const std::string& col) {
  double m = 0.0;
  for (double v : st.series(col)) m = std::max(m, std::abs(v));
  return m;
}

double maxDeviation(const StateSamples& st, const std::string& col) {
  const auto v = st.series(col);
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x - v.front()));
  return m;
}

// Total momentum of an internally actuated system starting at rest stays zero (RK4 at 1 ms
// keeps it to ~1e-11 on smooth motions; the bound is 1e-9).
constexpr double kMomentumTol = 1e-9;
constexpr double kComTol = 1e-9;  // [m]

TEST(RunScenario, IdealBearingsConserveMomentumAndKeepTheComStill) {
  test::MujocoWarningGuard guard;
  // The default scenario: ideal bearings, no device imperfections, RK4, emulated servos; every
  // joint moves.
  const Scenario s = loadScenario(scenarioPath("default"));
  ASSERT_EQ(s.integrator, Integrator::RK4);
  ASSERT_FALSE(s.devices.hasDisturbances());
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  // With ideal bearings the table carries the moments about horizontal axes: P_x, P_y, P_z
  // (identically 0) and L_z are the conserved components.
  for (const char* c : {"P_x", "P_y", "P_z", "L_z"})
    EXPECT_LE(maxAbs(r.state, c), kMomentumTol) << c;
  for (const char* c : {"com_x", "com_y", "com_z"})
    EXPECT_LE(maxDeviation(r.state, c), kComTol) << c;
  // ... while the base itself moved and turned.
  EXPECT_GT(maxAbs(r.state, "base_yaw"), 1e-3);
  EXPECT_GT(maxAbs(r.state, "base_x"), 1e-3);
}

TEST(RunScenario, FreeFloatingConservesAllSixMomentumComponents) {
  test::MujocoWarningGuard guard;
  YAML::Node doc = loadYamlFile(scenarioPath("default").string());
  doc["bearing"] = "free";
  const Scenario s = parseScenario(doc, scenarioPath("default"));
  const RunResult r = runInMemory(s, 10.0);
  ASSERT_TRUE(r.complete) << r.error;
  for (const char* c : {"P_x", "P_y", "P_z", "L_x", "L_y", "L_z"})
    EXPECT_LE(maxAbs(r.state, c), kMomentumTol) << c;
  for (const char* c : {"com_x", "com_y", "com_z"})
    EXPECT_LE(maxDeviation(r.state, c), kComTol) << c;
}

TEST(RunScenario, MirrorSymmetricArmsLeaveBaseYawAndXAtZero) {
  test::MujocoWarningGuard guard;
  // Arms on +x and -x, the -x joints the negatives of the +x ones: a mirror image about x = 0.
  // The reactions cancel in x and yaw; y is free to move.
  constexpr double kMirrorTol = 1e-9;
  const Scenario s = loadScenario(scenarioPath("two_arm_mirror"));
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  EXPECT_LE(maxAbs(r.state, "base_yaw"), kMirrorTol);
  EXPECT_LE(maxAbs(r.state, "base_x"), kMirrorTol);
  EXPECT_GT(maxAbs(r.state, "base_y"), 1e-2);  // the symmetric motion does move the base in y
  // The joints really mirror each other.
  for (const auto& [a, b] : {std::pair{"A", "E"}, {"B", "F"}, {"C", "G"}, {"D", "H"}}) {
    const auto qa = r.state.series(std::string("q_") + a);
    const auto qb = r.state.series(std::string("q_") + b);
    double worst = 0.0;
    for (std::size_t i = 0; i < qa.size(); ++i) worst = std::max(worst, std::abs(qa[i] + qb[i]));
    EXPECT_LE(worst, kMirrorTol) << a << " vs " << b;
  }
}

// One joint moved 0 -> 40 deg over `duration` seconds, ideal servo, RK4, then left to rest.
// Smooth (cosine) profiles keep the ideal servo inside the actuators' torque range: at the
// 10 Hz command steps it changes the joint speed within one physics step, and a saturated
// motor would lag the command and end the joint elsewhere.
Scenario singleJointManeuver(double duration, const std::string& profile) {
  const std::string text = fmt::format(
      "name: path_only\n"
      "testbed: models/fss_marsman_nominal.yaml\n"
      "bearing: ideal\nintegrator: RK4\ntimestep: 0.001\nduration: 17\n"
      "devices: {{servo: ideal}}\n"
      "commands:\n"
      "  - {{type: move, link: B, start: 0.5, to_deg: 40, duration: {}, profile: {}}}\n",
      duration, profile);
  return parseScenario(YAML::Load(text), test::sourceDir() / "scenarios" / "path_only.yaml");
}

TEST(RunScenario, SingleJointManeuverEndsWhereverItsSpeedWas) {
  test::MujocoWarningGuard guard;
  // Thesis Ch. V: with zero momentum a single-joint maneuver's end state depends on the joint's
  // path only, not on its timing. Needs the ideal servo (the joint follows its command) and RK4.
  constexpr double kPathOnlyTol = 1e-6;
  const RunResult slow = runInMemory(singleJointManeuver(15.0, "cosine"));
  const RunResult fast = runInMemory(singleJointManeuver(5.0, "cosine"));
  ASSERT_TRUE(slow.complete && fast.complete);
  const int last_s = slow.state.rows() - 1, last_f = fast.state.rows() - 1;
  for (const char* c : {"base_x", "base_y", "base_yaw", "q_B"}) {
    const int col = slow.state.column(c);
    EXPECT_NEAR(slow.state.at(last_s, col), fast.state.at(last_f, col), kPathOnlyTol) << c;
  }
  EXPECT_GT(std::abs(slow.base_end.z()), 1e-2);  // the maneuver turned the base noticeably
}

// A joint driven past the firmware's 85 deg limit: the run keeps the rule's events (the limit
// stop and the first refused command of the episode beyond the limit: the summary counts every
// refusal), in time order.
TEST(RunScenario, TheJointLimitRulesEventsAreKeptForTheRenders) {
  test::MujocoWarningGuard guard;
  const Scenario s = parseScenario(
      YAML::Load("name: limit\ntestbed: models/fss_marsman_nominal.yaml\nbearing: ideal\n"
                 "duration: 2.5\ndevices: {servo: ideal}\ncommands:\n"
                 "  - {type: step, link: B, start: 0.2, end: 2.3, velocity_deg_s: 60}\n"),
      scenarioPath("limit"));
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  ASSERT_EQ(r.links.size(), 4u);
  EXPECT_GE(r.links[1].limit_stops, 1);
  EXPECT_GE(r.links[1].commands_refused, 2);  // the step's commands beyond the limit
  using Kind = devices::CommandEvent::Kind;
  ASSERT_EQ(r.rule_events.size(), 2u);  // one episode: its first refusal and its stop
  EXPECT_NE(r.rule_events[0].kind, r.rule_events[1].kind);
  for (std::size_t i = 0; i < r.rule_events.size(); ++i) {
    const devices::CommandEvent& e = r.rule_events[i];
    EXPECT_EQ(e.link, 1);
    if (i > 0) {
      EXPECT_GE(e.t, r.rule_events[i - 1].t);
    }
  }
  // summary.json carries them for the viewer page (its markers), in the same order.
  const nlohmann::json j = nlohmann::json::parse(summaryJson(s, r));
  ASSERT_TRUE(j.contains("rule_events"));
  ASSERT_EQ(j["rule_events"].size(), r.rule_events.size());
  for (std::size_t i = 0; i < r.rule_events.size(); ++i) {
    EXPECT_EQ(j["rule_events"][i]["t"].get<double>(), r.rule_events[i].t);
    EXPECT_EQ(j["rule_events"][i]["link"], "B");
    EXPECT_EQ(j["rule_events"][i]["kind"],
              r.rule_events[i].kind == Kind::Refused ? "refused" : "limit_stop");
  }
  // A run the rule never acted in has no such key.
  EXPECT_FALSE(nlohmann::json::parse(summaryJson(s, RunResult{})).contains("rule_events"));
}

// A link that starts beyond the firmware's limit (87 deg) while the plan moves another: the
// ground station holds it with a zero velocity each tick, and the rule refuses each (beyond the
// limit only a command toward zero is executed, docs/FIRMWARE.md). The summary counts them all;
// rule_events logs the episode's first refusal and first stop only (on main: one event per
// refused tick, 97 in a 14 s run).
TEST(RunScenario, AZeroVelocityHoldBeyondTheLimitIsOneRuleEventPerEpisode) {
  test::MujocoWarningGuard guard;
  const Scenario s = parseScenario(
      YAML::Load("name: hold_beyond\ntestbed: models/fss_marsman_nominal.yaml\nbearing: ideal\n"
                 "duration: 3\ninitial: {q_deg: {A: 87}}\ncommands:\n"
                 "  - {type: move, link: B, start: 0.5, to_deg: 20, speed_deg_s: 10}\n"),
      scenarioPath("hold_beyond"));
  const RunResult r = runInMemory(s);
  ASSERT_TRUE(r.complete) << r.error;
  EXPECT_GE(r.links[0].commands_refused, 20);  // ~10 Hz of zero-velocity holds
  int refused = 0, stops = 0;
  for (const devices::CommandEvent& e : r.rule_events) {
    EXPECT_EQ(e.link, 0);
    refused += e.kind == devices::CommandEvent::Kind::Refused;
    stops += e.kind == devices::CommandEvent::Kind::LimitStop;
  }
  EXPECT_EQ(refused, 1);
  EXPECT_LE(stops, 1);
  const nlohmann::json j = nlohmann::json::parse(summaryJson(s, r));
  EXPECT_EQ(j["rule_events"].size(), r.rule_events.size());
  EXPECT_EQ(j["links"][0]["commands_refused"].get<long>(), r.links[0].commands_refused);
}

TEST(RunScenario, EveryShippedScenarioRunsAndItsOutputsParse) {
  test::MujocoWarningGuard guard;
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(e.path().filename().string());
    const Scenario s = loadScenario(e.path());
    test::TempDir dir("run");
    RunOptions o;
    o.out_dir = dir.path();
    o.progress = false;
    o.max_duration = 1.0;  // shortened: the full runs are what `fssim run` does
    const RunResult r = runScenario(s, o);
    ASSERT_TRUE(r.complete) << r.error;
    // The state CSV honours the contract the render part reads.
    ASSERT_TRUE(s.outputs.state);
    const StateTable st = loadStateCsv(dir / "state.csv");
    EXPECT_EQ(st.rows(), r.state.rows());
    EXPECT_EQ(st.links.size(), s.testbed.links.size());
    EXPECT_NEAR(st.tEnd(), 1.0, 1e-12);
    // Telemetry: one row per emitted datagram, header first.
    if (s.outputs.telemetry) {
      const std::string tel = test::readText(dir / "telemetry.csv");
      EXPECT_EQ(tel.rfind("t,link,position,velocity,torque,checksum,accepted,t_received\n", 0), 0u);
      EXPECT_EQ(static_cast<std::size_t>(std::count(tel.begin(), tel.end(), '\n')),
                r.telemetry.size() + 1);
    }
    if (s.outputs.captures) {
      const std::string cap = test::readText(dir / "captures.csv");
      EXPECT_EQ(static_cast<std::size_t>(std::count(cap.begin(), cap.end(), '\n')),
                r.captures.size() + 1);
    }
    const auto j = nlohmann::json::parse(test::readText(dir / "summary.json"));
    EXPECT_TRUE(j.at("complete").get<bool>());
    EXPECT_EQ(j.at("scenario").get<std::string>(), s.name);
    EXPECT_EQ(j.at("state_rows").get<int>(), r.state.rows());
  }
  EXPECT_GE(count, 10);
}

TEST(RunScenario, SameScenarioAndSeedGiveIdenticalFiles) {
  test::MujocoWarningGuard guard;
  // The campaign has noise on the VICON and the torque sensors: the seed fixes it.
  const Scenario s = loadScenario(scenarioPath("calibration_campaign"));
  test::TempDir a("rep_a"), b("rep_b");
  for (const auto* d : {&a, &b}) {
    RunOptions o;
    o.out_dir = d->path();
    o.progress = false;
    o.max_duration = 8.0;
    ASSERT_TRUE(runScenario(s, o).complete);
  }
  for (const char* f : {"state.csv", "telemetry.csv", "captures.csv", "summary.json"})
    EXPECT_EQ(test::readText(a / f), test::readText(b / f)) << f;
  // At least two captures with noise are in there.
  const std::string cap = test::readText(a / "captures.csv");
  EXPECT_GE(std::count(cap.begin(), cap.end(), '\n'), 3);
}

TEST(RunScenario, DivergenceStopsTheRunAndKeepsWhatWasRecorded) {
  // Almost massless links driven at full torque, Euler at 50 ms: MuJoCo flags a bad QACC.
  const std::string text =
      "name: diverge\n"
      "testbed:\n"
      "  file: models/fss_marsman_nominal.yaml\n"
      "  overrides:\n"
      "    link_types: {marsman: {mass: 0.001, inertia: [1.0e-9, 1.0e-9, 1.0e-9], armature: 0}}\n"
      "bearing: free\nintegrator: Euler\ntimestep: 0.05\nduration: 5\n"
      "devices: {servo: ideal}\n"
      "commands:\n  - {type: step, link: A, start: 0, duration: 4, velocity_deg_s: 80}\n";
  const Scenario s = parseScenario(YAML::Load(text), test::sourceDir() / "scenarios" / "d.yaml");
  test::TempDir dir("div");
  RunOptions o;
  o.out_dir = dir.path();
  o.progress = false;
  const auto previous = mju_user_warning;
  mju_user_warning = [](const char*) {};  // expected here
  const RunResult r = runScenario(s, o);
  mju_user_warning = previous;
  EXPECT_FALSE(r.complete);
  EXPECT_THAT(r.error, HasSubstr("diverged at t ="));
  EXPECT_LT(r.t_end, s.duration);
  ASSERT_GT(r.state.rows(), 0);
  for (double v : r.state.values) EXPECT_TRUE(std::isfinite(v));
  const auto j = nlohmann::json::parse(test::readText(dir / "summary.json"));
  EXPECT_FALSE(j.at("complete").get<bool>());
  EXPECT_THAT(j.at("error").get<std::string>(), HasSubstr("diverged"));
  EXPECT_EQ(loadStateCsv(dir / "state.csv").rows(), r.state.rows());
}

TEST(RunScenario, RenderRequestsAreCarriedOutFromTheRecordedRows) {
  test::MujocoWarningGuard guard;
  const std::string text =
      "name: render\ntestbed: models/fss_marsman_nominal.yaml\nduration: 1\n"
      "commands:\n  - {type: move, link: A, start: 0.1, to_deg: 10, speed_deg_s: 20}\n"
      "outputs: {state_every: 10}\n"
      "render:\n  - {kind: still, name: top, times: [0.9], camera: top, width: 160, height: 120}\n";
  const Scenario s = parseScenario(YAML::Load(text), test::sourceDir() / "scenarios" / "r.yaml");
  test::TempDir dir("render");
  // One compiled model for the run and its renders.
  const long compiles = CompiledModel::compileCount();
  Simulation sim(std::make_shared<const Scenario>(s));
  RunOptions o;
  o.progress = false;
  const RunResult r = runSimulation(sim, o);
  ASSERT_TRUE(r.complete) << r.error;
  RenderJobOptions ro;
  ro.out_dir = dir.path();
  ro.progress = false;
  const std::vector<RenderResult> rr = renderRecorded(sim.model(), r.state, r.t_end, s.render, ro);
  ASSERT_EQ(rr.size(), 1u);
  EXPECT_EQ(CompiledModel::compileCount() - compiles, 1);
  const auto png = dir / stillFileName("top", 0.9);
  ASSERT_TRUE(std::filesystem::exists(png));
  const Image img = readPng(png);
  EXPECT_EQ(img.width, 160);
  EXPECT_EQ(img.height, 120);
}

// A shortened run draws what it recorded and says which stills and spans it left out.
TEST(RunScenario, RendersPastAShortenedRunsEndAreNamedInNotices) {
  test::MujocoWarningGuard guard;
  const std::string text =
      "name: render\ntestbed: models/fss_marsman_nominal.yaml\nduration: 1\n"
      "outputs: {state_every: 10}\n"
      "render:\n  - {kind: still, name: top, times: [0.2, 0.7, 0.9], camera: top, width: 160, "
      "height: 120}\n"
      "  - {kind: sheet, name: late, span: [0.6, 1.0], frames: 2, columns: 2, width: 320, "
      "height: 120}\n";
  const Scenario s = parseScenario(YAML::Load(text), test::sourceDir() / "scenarios" / "r.yaml");
  test::TempDir dir("render_short");
  Simulation sim(std::make_shared<const Scenario>(s));
  RunOptions o;
  o.progress = false;
  o.max_duration = 0.5;
  const RunResult r = runSimulation(sim, o);
  RenderJobOptions ro;
  ro.out_dir = dir.path();
  ro.progress = false;
  std::string notices;
  int files = 0;
  for (const RenderResult& rr : renderRecorded(sim.model(), r.state, r.t_end, s.render, ro)) {
    notices += rr.notice + "\n";
    files += static_cast<int>(rr.files.size());
  }
  EXPECT_EQ(files, 1);  // the still at 0.2 s
  EXPECT_TRUE(std::filesystem::exists(dir / stillFileName("top", 0.2)));
  EXPECT_THAT(notices, HasSubstr("render 'top': stills at t = 0.7, 0.9 s past the run's end"));
  EXPECT_THAT(notices, HasSubstr("render 'late' starts at t = 0.6 s, past the run's end"));
}

}  // namespace
}  // namespace fssim
