// The scenario part is a pure description: none of its public headers reaches MuJoCo (checked
// at compile time: MuJoCo's headers define mjVERSION_HEADER), and loading a scenario compiles
// no model.
#include "fssim/scenario/command_plan.hpp"
#include "fssim/scenario/render_request.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"
#include "fssim/scenario/state_samples.hpp"

#ifdef mjVERSION_HEADER
#error "a public header of fssim/scenario includes MuJoCo"
#endif

#include <gtest/gtest.h>

#include "support/paths.hpp"

namespace fssim {
namespace {

TEST(PureDescription, LoadingAScenarioTouchesNoModel) {
  const Scenario s = loadScenario(test::sourceDir() / "scenarios" / "default.yaml", {});
  EXPECT_EQ(s.testbed.numJoints(), 4);
  EXPECT_EQ(s.steps, 20000);
  EXPECT_EQ(s.where.timestep.key, "timestep");
  EXPECT_EQ(s.where.timestep.line, 12);
  EXPECT_EQ(s.where.model.key, "bearing");
}

}  // namespace
}  // namespace fssim
