// A case is its scenario parsed once and opened once: one Simulation, one model compilation,
// and the same numbers as `fssim run` of that scenario (the runner over the step API), bit for
// bit; the case record depends on nothing but the sweep's inputs.
#include "fssim/sweep/case_run.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "fssim/model/compiled_model.hpp"
#include "fssim/simulation/outputs.hpp"
#include "support/mujoco_guard.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

// Two base masses; a summary, a compare and a per-maneuver metric (one row per physics step).
const char* kBody = R"(parameters:
  - {name: m, path: testbed.base.mass, values: [9, 40]}
metrics:
  - {name: yaw, summary: base.drift.yaw}
  - {name: analytic, compare: predictions.analytic.max_pos}
  - {name: error, derived: fixed_base_error}
)";

TEST(CaseRun, OneCompilationPerCaseOnTheCasesOwnModel) {
  const fssim::test::MujocoWarningGuard guard;
  const test::SweepFiles f("case_run_one");
  const SweepSpec spec = f.spec(kBody);
  const CaseBuilder b(spec);
  b.validatePaths();
  for (long i = 0; i < spec.cases(); ++i) {
    CaseOutputs keep;
    const long before = CompiledModel::compileCount();
    const CaseRecord r = runCase(spec, b, i, &keep);
    EXPECT_EQ(CompiledModel::compileCount() - before, 1) << "case " << i;
    ASSERT_TRUE(r.ok()) << r.reason;
    ASSERT_TRUE(keep.sim);
    const double m = spec.parameters[0].values[static_cast<std::size_t>(i)].number;
    EXPECT_EQ(keep.sim->scenario().testbed.base.mass, m);
    EXPECT_EQ(keep.sim->model().testbed().base.mass, m);  // compiled from the case's testbed
    EXPECT_EQ(r.steps, keep.sim->scenario().steps);
    EXPECT_EQ(keep.run.state.rows(), r.steps + 1);  // every step
  }
}

TEST(CaseRun, SameNumbersAsRunningTheCaseScenario) {
  const fssim::test::MujocoWarningGuard guard;
  const test::SweepFiles f("case_run_same");
  const SweepSpec spec = f.spec(kBody);
  const CaseBuilder b(spec);
  const CaseRecord r = runCase(spec, b, 1);
  ASSERT_TRUE(r.ok()) << r.reason;
  // The case's scenario run as `fssim run` runs it (rows every outputs.state_every steps, not
  // every step as the case's compare metric asks): the base drift comes from the states at the
  // start and at the end, which both runs reach through the same steps.
  const Scenario s = b.caseScenario(1);
  RunOptions o;
  o.write_files = false;
  o.progress = false;
  const RunResult run = runScenario(s, o);
  const auto summary = nlohmann::json::parse(summaryJson(s, run));
  EXPECT_EQ(r.metrics[0], summary["base"]["drift"]["yaw"].get<double>());
  EXPECT_EQ(r.t_end, run.t_end);
  // The base mass reached the physics: the other case's base turns otherwise.
  const CaseRecord light = runCase(spec, b, 0);
  ASSERT_TRUE(light.ok()) << light.reason;
  EXPECT_NE(light.metrics[0], r.metrics[0]);
  // The record holds inputs and results only: running the case again gives the same bytes.
  EXPECT_EQ(caseJson(spec, runCase(spec, b, 1)), caseJson(spec, r));
}

// A record says which fssim ran it; a rerun by another build that gives the same numbers is the
// same case (sameCase ignores provenance only), one with another number is not.
TEST(CaseRun, RecordsCarryProvenanceAndSameCaseIgnoresOnlyIt) {
  const fssim::test::MujocoWarningGuard guard;
  const test::SweepFiles f("case_run_prov");
  const SweepSpec spec = f.spec(kBody);
  const CaseBuilder b(spec);
  const std::string text = caseJson(spec, runCase(spec, b, 0));
  auto j = nlohmann::ordered_json::parse(text);
  ASSERT_TRUE(j.contains("provenance"));
  EXPECT_TRUE(j["provenance"].contains("git_revision"));
  EXPECT_TRUE(j["provenance"].contains("mujoco_version"));
  EXPECT_TRUE(sameCase(text, text));
  j["provenance"]["git_revision"] = "0000000";  // another build
  EXPECT_TRUE(sameCase(text, j.dump(2)));
  j["metrics"]["yaw"] = j["metrics"]["yaw"].get<double>() + 1e-15;  // another number
  EXPECT_FALSE(sameCase(text, j.dump(2)));
  EXPECT_FALSE(sameCase(text, "not json"));
}

}  // namespace
}  // namespace fssim::sweep
