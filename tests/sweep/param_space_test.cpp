// Parameter values (lists, linear and log grids, seeded random draws) and their combination
// into cases (product, zip, nested groups).
#include "fssim/sweep/param_space.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {
namespace {

using ::testing::HasSubstr;

const YamlCtx kCtx{"sweep.yaml", "parameters[0]"};

std::vector<double> numbers(const std::string& yaml, uint64_t seed = 0,
                            const std::string& name = "p") {
  std::vector<double> out;
  for (const Value& v : expandValues(YAML::Load(yaml), kCtx, seed, name)) {
    EXPECT_TRUE(v.numeric) << v.text;
    out.push_back(v.number);
  }
  return out;
}

double mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(ParamValues, ListKeepsScalarsAsWritten) {
  const auto v = expandValues(YAML::Load("{values: [1.50, 2, ideal]}"), kCtx, 0, "p");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_EQ(v[0].text, "1.50");  // written into the YAML as the user wrote it
  EXPECT_DOUBLE_EQ(v[0].number, 1.5);
  EXPECT_TRUE(v[1].numeric);
  EXPECT_FALSE(v[2].numeric);
  EXPECT_EQ(v[2].text, "ideal");
}

TEST(ParamValues, LinearGridHasExactEndsAndEqualSteps) {
  const auto v = numbers("{grid: {from: 0.1, to: 0.7, count: 7}}");
  ASSERT_EQ(v.size(), 7u);
  EXPECT_EQ(v.front(), 0.1);
  EXPECT_EQ(v.back(), 0.7);
  for (std::size_t k = 1; k < v.size(); ++k) EXPECT_NEAR(v[k] - v[k - 1], 0.1, 1e-15);
}

TEST(ParamValues, StepGridStopsAtTheEnd) {
  EXPECT_EQ(numbers("{grid: {from: 1, to: 10, step: 1}}").size(), 10u);
  EXPECT_EQ(numbers("{grid: {from: 0, to: 1, step: 0.1}}").size(), 11u);  // 1.0 within slack
  EXPECT_EQ(numbers("{grid: {from: 0, to: 1.05, step: 0.1}}").size(), 11u);
}

TEST(ParamValues, LogGridHasConstantRatio) {
  const auto v = numbers("{grid: {from: 0.5, to: 50, count: 9, scale: log}}");
  ASSERT_EQ(v.size(), 9u);
  EXPECT_EQ(v.front(), 0.5);
  EXPECT_EQ(v.back(), 50.0);
  const double r = std::pow(100.0, 1.0 / 8.0);  // two decades in 8 steps
  for (std::size_t k = 1; k < v.size(); ++k) EXPECT_NEAR(v[k] / v[k - 1], r, 1e-13);
}

TEST(ParamValues, RandomDrawsAreSeeded) {
  const std::string u = "{random: {distribution: uniform, low: -1, high: 3, count: 50, seed: 7}}";
  EXPECT_EQ(numbers(u), numbers(u));
  EXPECT_NE(numbers(u), numbers("{random: {distribution: uniform, low: -1, high: 3, count: 50, "
                                "seed: 8}}"));
  // Without `seed`: the sweep seed and the parameter's name; other names draw otherwise.
  const std::string d = "{random: {distribution: uniform, low: 0, high: 1, count: 20}}";
  EXPECT_EQ(numbers(d, 1, "a"), numbers(d, 1, "a"));
  EXPECT_NE(numbers(d, 1, "a"), numbers(d, 1, "b"));
  EXPECT_NE(numbers(d, 1, "a"), numbers(d, 2, "a"));
}

TEST(ParamValues, RandomDistributionsHaveTheirMoments) {
  constexpr int kN = 20000;
  // Tolerances: 5 standard errors of the estimate.
  const auto u = numbers(fmt::format(
      "{{random: {{distribution: uniform, low: 2, high: 6, count: {}, seed: 1}}}}", kN));
  for (double x : u) ASSERT_TRUE(x >= 2 && x < 6);
  EXPECT_NEAR(mean(u), 4.0, 5 * (4 / std::sqrt(12.0)) / std::sqrt(kN));
  const auto n = numbers(fmt::format(
      "{{random: {{distribution: normal, mean: -3, sigma: 0.5, count: {}, seed: 2}}}}", kN));
  EXPECT_NEAR(mean(n), -3.0, 5 * 0.5 / std::sqrt(kN));
  EXPECT_NEAR(stddev(n), 0.5, 5 * 0.5 / std::sqrt(2.0 * kN));
  // log_uniform: ln x uniform on [ln 0.01, ln 100).
  const auto l = numbers(fmt::format(
      "{{random: {{distribution: log_uniform, low: 0.01, high: 100, count: {}, seed: 3}}}}", kN));
  std::vector<double> logs;
  for (double x : l) {
    ASSERT_TRUE(x >= 0.01 && x < 100 * (1 + 1e-15));
    logs.push_back(std::log(x));
  }
  EXPECT_NEAR(mean(logs), 0.0, 5 * (std::log(1e4) / std::sqrt(12.0)) / std::sqrt(kN));
}

TEST(ParamValues, BadValueSpecsNameTheKey) {
  const auto fails = [](const std::string& yaml, const std::string& what) {
    try {
      expandValues(YAML::Load(yaml), kCtx, 0, "p");
      ADD_FAILURE() << "accepted " << yaml;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(what)) << yaml;
    }
  };
  fails("{grid: {from: 0, to: 5, count: 3, scale: log}}", "positive ends");
  fails("{grid: {from: 1, to: 5, cnt: 3}}", "did you mean 'count'");
  fails("{random: {distribution: normall, mean: 0, sigma: 1, count: 3}}", "did you mean");
  fails("{random: {distribution: normal, low: 0, sigma: 1, count: 3}}", "not a parameter");
  fails("{values: [1], grid: {from: 0, to: 1, count: 2}}", "exactly one");
  fails("{values: []}", "non-empty");
}

TEST(ParamPaths, ParseRootsKeysAndIndices) {
  const YAML::Node at = YAML::Load("x");
  const ParamPath p = parseParamPath("testbed.link_types.marsman.inertia[2]", at, kCtx);
  EXPECT_EQ(p.root, ParamPath::Root::Testbed);
  ASSERT_EQ(p.steps.size(), 4u);
  EXPECT_EQ(p.steps[3].index, 2);
  EXPECT_EQ(p.relative(), "link_types.marsman.inertia[2]");
  EXPECT_EQ(parseParamPath("scenario.commands[1].to_deg", at, kCtx).relative(),
            "commands[1].to_deg");
  for (const char* bad : {"testbd.base.mass", "base.mass", "scenario", "scenario.a..b",
                          "scenario.a[x]", "scenario.a[1", "testbed.[0]"}) {
    EXPECT_THROW(parseParamPath(bad, at, kCtx), InputError) << bad;
  }
  try {
    parseParamPath("testbd.base.mass", at, kCtx);
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("did you mean 'testbed'"));
  }
}

// Three parameters with 2, 3 and 4 values.
std::vector<Parameter> threeParameters() {
  std::vector<Parameter> ps(3);
  for (int p = 0; p < 3; ++p)
    for (int k = 0; k < p + 2; ++k) ps[p].values.push_back(numberValue(k));
  return ps;
}

Combination leaf(int p) {
  Combination c;
  c.op = Combination::Op::Leaf;
  c.parameter = p;
  return c;
}

TEST(Combinations, ProductCountsAndRunsTheLastEntryFastest) {
  const auto ps = threeParameters();
  Combination c;
  c.op = Combination::Op::Product;
  c.children = {leaf(0), leaf(1), leaf(2)};
  ASSERT_EQ(combinationSize(c, ps), 24);
  std::vector<int> idx(3);
  long i = 0;
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 3; ++b)
      for (int d = 0; d < 4; ++d, ++i) {
        combinationIndices(c, ps, i, idx);
        EXPECT_EQ(idx, (std::vector<int>{a, b, d})) << i;
      }
}

TEST(Combinations, ZipTakesTheIthOfEachAndNestsInAProduct) {
  auto ps = threeParameters();
  ps[1].values.pop_back();  // 2 values, as parameter 0
  Combination z;
  z.op = Combination::Op::Zip;
  z.children = {leaf(0), leaf(1)};
  EXPECT_EQ(combinationSize(z, ps), 2);
  Combination c;
  c.op = Combination::Op::Product;
  c.children = {z, leaf(2)};
  ASSERT_EQ(combinationSize(c, ps), 8);
  std::vector<int> idx(3);
  combinationIndices(c, ps, 5, idx);  // zip entry 1, parameter 2 value 1
  EXPECT_EQ(idx, (std::vector<int>{1, 1, 1}));
}

TEST(Seeds, PerCaseSeedsDifferAndRepeat) {
  EXPECT_EQ(perCaseSeed(1, 5), perCaseSeed(1, 5));
  EXPECT_NE(perCaseSeed(1, 5), perCaseSeed(1, 6));
  EXPECT_NE(perCaseSeed(1, 5), perCaseSeed(2, 5));
  EXPECT_EQ(splitmix64(0), 0xE220A8397B1DCDAFull);  // the published first output for seed 0
}

}  // namespace
}  // namespace fssim::sweep
