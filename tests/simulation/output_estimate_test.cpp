// The output estimate `fssim run` prints and checks before a run (issue 26 item 14): against
// the files every shipped scenario actually writes, and the refusal above the limit.
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/output_estimate.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/simulation/outputs.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

// The estimate's stated accuracy (output_estimate.hpp): the files 0.4 to 1.2 times it
// (measured on the shipped scenarios, 2 s each; bearing_contact writes the longest numbers).
constexpr double kLowShare = 0.4, kHighShare = 1.25;

TEST(OutputEstimate, MatchesTheFilesOfEveryShippedScenario) {
  test::MujocoWarningGuard guard;
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(e.path().filename().string());
    const auto s = std::make_shared<const Scenario>(loadScenario(e.path()));
    Simulation sim(s);
    RunOptions o;
    o.progress = false;
    o.max_duration = 2.0;
    const OutputEstimate est = estimateOutputs(sim, o);
    const RunResult r = runSimulation(sim, o);
    ASSERT_TRUE(r.complete) << r.error;
    EXPECT_EQ(est.state_rows, r.state.rows() + 1);  // the bound: one row more at most
    EXPECT_EQ(est.state_cols, r.state.cols());
    if (s->outputs.state) {
      const double bytes = static_cast<double>(stateCsv(r.state).size());
      EXPECT_GE(bytes, kLowShare * est.state_bytes);
      EXPECT_LE(bytes, kHighShare * est.state_bytes);
    }
    if (s->outputs.telemetry) {
      const double bytes = static_cast<double>(telemetryCsv(*s, r).size());
      EXPECT_GE(bytes, kLowShare * est.telemetry_bytes);
      EXPECT_LE(bytes, kHighShare * est.telemetry_bytes);
    }
    EXPECT_NO_THROW(checkOutputSize(*s, est, false));
  }
  EXPECT_GT(count, 10);
}

TEST(OutputEstimate, RefusedAboveTheLimitUnlessAsked) {
  test::TempDir dir("estimate");
  const auto file = dir / "long.yaml";
  test::writeText(file, "testbed: " + test::modelPath("fss_marsman_nominal.yaml").string() +
                            "\nduration: 1999\noutputs: {state_every: 1}\n");
  auto s = std::make_shared<const Scenario>(loadScenario(file));
  Simulation sim(s);
  const OutputEstimate est = estimateOutputs(sim);
  EXPECT_GT(est.fileBytes(), kLargeOutputBytes);
  EXPECT_GT(est.memory_bytes, est.fileBytes());
  int fits = 0;
  try {
    checkOutputSize(*s, est, false);
    FAIL() << "not refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.key(), "outputs.state_every");
    const std::string m = e.message(), tag = "; outputs.state_every ";
    ASSERT_NE(m.find(tag), std::string::npos) << m;
    fits = std::stoi(m.substr(m.find(tag) + tag.size()));
    EXPECT_THAT(m, HasSubstr(std::to_string(fits) + " would fit"));
  }
  EXPECT_NO_THROW(checkOutputSize(*s, est, true));
  // The scenario key asks for it too; a state_every that fits passes.
  test::writeText(file, "testbed: " + test::modelPath("fss_marsman_nominal.yaml").string() +
                            "\nduration: 1999\noutputs: {state_every: 1, allow_large_output: "
                            "true}\n");
  EXPECT_NO_THROW(checkOutputSize(loadScenario(file), est, false));
  // The state_every it suggests fits, and one less does not.
  RunOptions o;
  o.state_every = fits;
  EXPECT_NO_THROW(checkOutputSize(*s, estimateOutputs(sim, o), false));
  o.state_every = fits - 1;
  EXPECT_THROW(checkOutputSize(*s, estimateOutputs(sim, o), false), InputError);
}

}  // namespace
}  // namespace fssim
