// Regression over every shipped scenario: each scenarios/*.yaml has a committed baseline
// (baselines/<file stem>.json) and its comparison stays within the baseline's tolerances. One
// test case per scenario (the CLI's regression mode: tests/cli/cmd_compare_test.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/reactionless/maneuver.hpp"
#include "fssim/compare/baseline.hpp"
#include "fssim/compare/comparison.hpp"
#include "fssim/scenario/capture_spec.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/util/atomic_file.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

const fs::path kSource(FSSIM_SOURCE_DIR);

std::vector<std::string> shippedScenarios() {
  std::vector<std::string> out;
  const fs::path dir = kSource / "scenarios";
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

fs::path baselineOf(const std::string& stem) { return kSource / "baselines" / (stem + ".json"); }

TEST(ShippedScenarios, EveryScenarioHasABaseline) {
  for (const std::string& s : shippedScenarios()) {
    // fssim compare refuses a capture (its analytic side is not built: issue 28 item 3).
    if (captureOf(loadScenario(kSource / "scenarios" / (s + ".yaml")))) continue;
    EXPECT_TRUE(fs::is_regular_file(baselineOf(s)))
        << "scenarios/" << s << ".yaml has no baseline: fssim compare scenarios/" << s
        << ".yaml --write-baseline baselines/" << s << ".json";
  }
}

class ScenarioRegression : public ::testing::TestWithParam<std::string> {};

TEST_P(ScenarioRegression, WithinBaselineTolerances) {
  const std::string stem = GetParam();
  if (!fs::is_regular_file(baselineOf(stem))) GTEST_SKIP() << "no baseline (reported above)";
  test::MujocoWarningGuard guard;
  const Baseline base = readBaseline(baselineOf(stem));
  const Scenario s = loadScenario(kSource / "scenarios" / (stem + ".yaml"));
  // The same (possibly shortened) run the baseline was made from.
  const RunResult r = runForComparison(s, base.max_duration);
  EXPECT_TRUE(r.complete) << r.error;
  const BaselineCheck chk = checkBaseline(compareRun(s, r), base.quantities);
  for (const Regression& reg : chk.regressions) ADD_FAILURE() << "REGRESSED " << reg.message;
  EXPECT_GT(chk.checked, 0);
}

std::string caseName(const ::testing::TestParamInfo<std::string>& info) {
  std::string n = info.param;
  for (char& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}

INSTANTIATE_TEST_SUITE_P(Shipped, ScenarioRegression, ::testing::ValuesIn(shippedScenarios()),
                         caseName);
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(ScenarioRegression);

}  // namespace
}  // namespace fssim::compare
