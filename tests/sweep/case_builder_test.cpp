// Cases are made at the YAML level: values land where their paths say (scenario, testbed
// through overrides, list elements), unknown paths are refused before anything runs with the
// sweep file's line and a did-you-mean, refused values fail their case naming the parameter.
#include "fssim/sweep/case_builder.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/model/yaml_util.hpp"
#include "sweep/sweep_fixture.hpp"

namespace fssim::sweep {
namespace {

using ::testing::HasSubstr;

// The InputError validatePaths() throws for the sweep `body` (fails the test when none).
std::string refusal(const std::string& body, int* line = nullptr) {
  const test::SweepFiles f("cb_refuse");
  const SweepSpec s = f.spec(body);
  const CaseBuilder b(s);
  try {
    b.validatePaths();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.file().string());
    if (line) *line = e.line();
    return e.what();
  }
  ADD_FAILURE() << "accepted:\n" << body;
  return "";
}

TEST(CaseBuilder, WritesScenarioAndTestbedValues) {
  const test::SweepFiles f("cb_values");
  const SweepSpec s = f.spec(R"(parameters:
  - {name: m, path: testbed.base.mass, values: [20, 30]}
  - {name: izz, path: "testbed.base.inertia[2]", values: [0.3]}
  - {name: lm, path: testbed.link_types.marsman.mass, values: [3.5]}
  - {name: lizz, path: "testbed.link_types.marsman.inertia[2]", values: [0.05]}
  - {name: tilt, path: scenario.devices.table_tilt.angle_urad, values: [40]}
  - {name: to, path: "scenario.commands[0].to_deg", values: [10]}
  - {name: sd, path: scenario.seed, values: [11]}
)");
  const CaseBuilder b(s);
  b.validatePaths();
  ASSERT_EQ(s.cases(), 2);
  const Scenario c1 = b.caseScenario(1);
  EXPECT_EQ(c1.testbed.base.mass, 30.0);
  EXPECT_EQ(c1.testbed.base.inertia(2, 2), 0.3);
  EXPECT_EQ(c1.testbed.base.inertia(0, 0), 0.22);  // the other elements of the list stay
  for (const Link& L : c1.testbed.links) {
    EXPECT_EQ(L.mass, 3.5);
    EXPECT_EQ(L.inertia(2, 2), 0.05);
    EXPECT_EQ(L.inertia(1, 1), 0.04);
  }
  EXPECT_NEAR(c1.devices.tilt.angle, 40e-6, 1e-18);
  EXPECT_NEAR(c1.commands[0].q_to, 10 * M_PI / 180, 1e-15);
  EXPECT_EQ(c1.seed, 11u);
  EXPECT_EQ(b.caseScenario(0).testbed.base.mass, 20.0);
}

TEST(CaseBuilder, KeepsTheScenariosOwnOverrides) {
  const std::string scenario = R"(testbed:
  file: models/fss_marsman_nominal.yaml
  overrides: {base: {inertia: [0.3, 0.3, 0.5]}}
duration: 0.2
)";
  const test::SweepFiles f("cb_over", scenario);
  const SweepSpec s =
      f.spec("parameters:\n  - {name: i, path: 'testbed.base.inertia[0]', values: [0.4]}\n");
  const CaseBuilder b(s);
  b.validatePaths();
  const Scenario c = b.caseScenario(0);
  EXPECT_EQ(c.testbed.base.inertia(0, 0), 0.4);
  EXPECT_EQ(c.testbed.base.inertia(2, 2), 0.5);  // from the scenario's overrides, not the file
}

TEST(CaseBuilder, PerCaseSeeds) {
  const test::SweepFiles f("cb_seed");
  const SweepSpec s = f.spec(
      "seed: 5\ncase_seed: per_case\nparameters:\n"
      "  - {name: m, path: testbed.base.mass, values: [12, 12]}\n");
  const CaseBuilder b(s);
  EXPECT_EQ(b.caseScenario(0).seed, perCaseSeed(5, 0));
  EXPECT_EQ(b.caseScenario(1).seed, perCaseSeed(5, 1));
}

TEST(CaseBuilder, UnknownScenarioKeyGetsTheLoadersSuggestion) {
  int line = 0;
  const std::string e = refusal(R"(parameters:
  - {name: m, path: testbed.base.mass, values: [20]}
  - name: tilt
    path: scenario.devices.table_tlt.angle_urad
    values: [0.01]
)",
                                &line);
  EXPECT_EQ(line, 5);  // the path's line in the sweep file (after the scenario line)
  EXPECT_THAT(e, HasSubstr("key 'parameters[1].path'"));
  EXPECT_THAT(e, HasSubstr("unknown parameter path 'scenario.devices.table_tlt.angle_urad'"));
  EXPECT_THAT(e, HasSubstr("did you mean 'table_tilt'"));
}

TEST(CaseBuilder, UnknownTestbedKeyGetsTheLoadersSuggestion) {
  const std::string e =
      refusal("parameters:\n  - {name: m, path: testbed.base.masss, values: [1]}\n");
  EXPECT_THAT(e, HasSubstr("unknown parameter path 'testbed.base.masss'"));
  EXPECT_THAT(e, HasSubstr("did you mean 'mass'"));
}

TEST(CaseBuilder, OtherUnknownPaths) {
  EXPECT_THAT(refusal("parameters:\n  - {name: m, path: testbed.link_types.marsmann.mass, "
                      "values: [1]}\n"),
              HasSubstr("no link type 'marsmann' (types: marsman); did you mean 'marsman'"));
  EXPECT_THAT(refusal("parameters:\n  - {name: m, path: 'testbed.base.inertia[3]', values: [1]}\n"),
              HasSubstr("'base.inertia' has 3 entries: there is no [3]"));
  EXPECT_THAT(refusal("parameters:\n  - {name: m, path: testbed.base.mass.x, values: [1]}\n"),
              HasSubstr("'base.mass' is a value, not a map"));
  EXPECT_THAT(refusal("parameters:\n  - {name: m, path: testbed.base.inertia, values: [1]}\n"),
              HasSubstr("'base.inertia' is a list: a parameter sets one value"));
  EXPECT_THAT(refusal("parameters:\n  - {name: m, path: 'scenario.commands[4].to_deg', "
                      "values: [1]}\n"),
              HasSubstr("'commands' has 1 entries"));
  // A map the path creates that the loader cannot take without more keys.
  EXPECT_THAT(refusal("parameters:\n  - {name: d, path: scenario.devices.table_tilt.direction_deg,"
                      " values: [1]}\n"),
              HasSubstr("missing required key 'angle_urad'"));
}

TEST(CaseBuilder, AMapTwoPathsCreateTogetherIsAccepted) {
  // table_tilt needs angle_urad: direction_deg alone is refused (above), with it accepted.
  const test::SweepFiles f("cb_together");
  const SweepSpec s = f.spec(R"(combination: zip
parameters:
  - {name: d, path: scenario.devices.table_tilt.direction_deg, values: [10, 20]}
  - {name: a, path: scenario.devices.table_tilt.angle_urad, values: [5, 50]}
)");
  const CaseBuilder b(s);
  b.validatePaths();
  EXPECT_NEAR(b.caseScenario(1).devices.tilt.angle, 50e-6, 1e-18);
}

TEST(CaseBuilder, RefusedValueFailsItsCaseNamingTheParameter) {
  const test::SweepFiles f("cb_badvalue");
  const SweepSpec s =
      f.spec("parameters:\n  - {name: m, path: testbed.base.mass, values: [12, -1]}\n");
  const CaseBuilder b(s);
  b.validatePaths();  // the path is fine
  EXPECT_NO_THROW(b.caseScenario(0));
  try {
    b.caseScenario(1);
    ADD_FAILURE() << "accepted a negative mass";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("m = -1 (testbed.base.mass): must be positive"));
  }
}

TEST(SweepSpec, ChecksItsOwnKeysAndColumns) {
  const test::SweepFiles f("cb_spec");
  const auto fails = [&](const std::string& body, const std::string& what) {
    try {
      f.spec(body);
      ADD_FAILURE() << "accepted:\n" << body;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(what)) << body;
    }
  };
  const std::string p = "parameters:\n  - {name: m, path: testbed.base.mass, values: [12, 13]}\n";
  fails(p + "metrcs: []\n", "did you mean 'metrics'");
  fails(p + "metrics:\n  - {name: x, derived: mass_ration}\n", "did you mean 'mass_ratio'");
  fails(p + "metrics:\n  - {name: m, derived: mass_ratio}\n", "a second column called 'm'");
  fails(p + "metrics:\n  - {name: r, ratio: [m, mas]}\n", "no parameter or earlier metric 'mas'");
  fails(p + "figures:\n  - {name: f, x: m, y: mm}\n",
        "no parameter or metric 'mm' (did you mean 'm'?)");
  fails(p + "metrics:\n  - {name: x, summary: 'base..x'}\n", "empty key");
  fails(
      "parameters:\n  - zip:\n    - {name: a, path: testbed.base.mass, values: [1, 2]}\n"
      "    - {name: b, path: scenario.seed, values: [1, 2, 3]}\n",
      "a zip takes entries of one count");
  fails("case_seed: per_case\nparameters:\n  - {name: s, path: scenario.seed, values: [1]}\n",
        "choose one");
  fails("parameters:\n  - {name: a, path: scenario.testbed.file, values: [x.yaml]}\n",
        "through 'testbed.<key>' paths");
  fails("parameters:\n  - {name: case, path: scenario.seed, values: [1]}\n", "every results table");
}

TEST(SweepSpec, CountsNestedCombinations) {
  const test::SweepFiles f("cb_count");
  const SweepSpec s = f.spec(R"(parameters:
  - {name: m, path: testbed.base.mass, grid: {from: 6, to: 600, count: 5, scale: log}}
  - zip:
      - {name: lm, path: testbed.link_types.marsman.mass, values: [1, 2, 3]}
      - {name: li, path: 'testbed.link_types.marsman.inertia[2]', values: [0.01, 0.02, 0.03]}
)");
  EXPECT_EQ(s.cases(), 15);
  const test::SweepFiles g("cb_count_zip");
  const SweepSpec z = g.spec(R"(combination: zip
parameters:
  - {name: m, path: testbed.base.mass, values: [10, 20, 30]}
  - {name: s, path: scenario.seed, random: {distribution: uniform, low: 0, high: 9, count: 3}}
)");
  EXPECT_EQ(z.cases(), 3);
}

}  // namespace
}  // namespace fssim::sweep
