// A run's own copy of the model (run_model.hpp): stepping it gives the same states, bit for bit,
// as stepping the compiled model, over every shipped scenario; a field changed in one run's copy
// is seen neither by the compiled model nor by another run that shares it, and reset() restores
// the copy's fields. A compiled model of another scenario is not shared.
#include "fssim/simulation/run_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/shipped.hpp"

namespace fssim {
namespace {

// Steps compared per scenario: past the first ground-station ticks and servo loops of every
// shipped scenario, cheap under ASan.
constexpr long kSteps = 120;

using test::shippedScenarios;

// The run's state: qpos, qvel, act, sensors and the motor torques, as raw doubles.
std::vector<double> state(const Simulation& sim) {
  const mjModel* m = sim.mj();
  const mjData* d = sim.data();
  std::vector<double> v(d->qpos, d->qpos + m->nq);
  v.insert(v.end(), d->qvel, d->qvel + m->nv);
  v.insert(v.end(), d->act, d->act + m->na);
  v.insert(v.end(), d->sensordata, d->sensordata + m->nsensordata);
  v.insert(v.end(), sim.outputTorques().begin(), sim.outputTorques().end());
  return v;
}

bool bitIdentical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Steps both runs in turn, `steps` steps, and says at which step they first differ (-1: never).
long firstDifference(Simulation& a, Simulation& b, long steps) {
  for (long k = 0; k < steps; ++k) {
    a.step();
    b.step();
    if (!bitIdentical(state(a), state(b))) return k + 1;
  }
  return -1;
}

TEST(RunModel, ACopyStepsBitForBitAsTheCompiledModelOverEveryShippedScenario) {
  test::MujocoWarningGuard guard;
  const auto paths = shippedScenarios();
  ASSERT_FALSE(paths.empty());
  for (const auto& p : paths) {
    SCOPED_TRACE(p.filename().string());
    const auto s = std::make_shared<const Scenario>(loadScenario(p));
    Simulation plain(s);
    OpenOptions o;
    o.own_model = true;
    o.shared_model = plain.modelPtr();
    Simulation copy(s, o);
    // A run that changes model fields (thrusters: the base mass) has its copy anyway.
    const bool needs = runNeedsOwnModel(*s);
    ASSERT_EQ(plain.ownsModel(), needs);
    ASSERT_TRUE(copy.ownsModel());
    EXPECT_EQ(copy.modelPtr(), plain.modelPtr());  // one compiled model, shared
    EXPECT_NE(copy.mj(), plain.mj());
    EXPECT_EQ(plain.mj() == plain.model().mj(), !needs);
    const long n = std::min(kSteps, s->steps);
    EXPECT_EQ(firstDifference(plain, copy, n), -1);
  }
}

TEST(RunModel, AFieldChangedInOneRunsCopyIsNotSeenByAnotherRunSharingTheCompiledModel) {
  test::MujocoWarningGuard guard;
  const auto s = std::make_shared<const Scenario>(loadScenario(test::sourceDir() / "scenarios" /
                                                               "default.yaml"));
  OpenOptions own;
  own.own_model = true;
  Simulation a(s, own);
  OpenOptions shared;
  shared.shared_model = a.modelPtr();
  Simulation b(s, shared);
  shared.own_model = true;
  Simulation c(s, shared);
  ASSERT_EQ(b.mutableModel(), nullptr);
  ASSERT_NE(a.mutableModel(), nullptr);

  // Heavy viscous damping on the first link's joint, in a's copy only.
  const int dof = a.model().index().link_dof[0];
  const double compiled = a.model().mj()->dof_damping[dof];
  a.mutableModel()->dof_damping[dof] = compiled + 50.0;  // [N m s/rad]
  EXPECT_EQ(a.model().mj()->dof_damping[dof], compiled);
  EXPECT_EQ(b.mj()->dof_damping[dof], compiled);
  EXPECT_EQ(c.mj()->dof_damping[dof], compiled);

  // a moves differently from b; c (its own untouched copy) as b, bit for bit.
  const long n = std::min<long>(2000, s->steps);
  b.advanceTo(n * b.timestep());
  c.advanceTo(n * c.timestep());
  a.advanceTo(n * a.timestep());
  ASSERT_EQ(b.stepIndex(), n);
  EXPECT_TRUE(bitIdentical(state(b), state(c)));
  EXPECT_GT(std::abs(a.qdot(0) - b.qdot(0)), 1e-3) << "the damping acted only on a";

  // reset() restores the copy's fields: a runs as b again.
  a.reset();
  b.reset();
  EXPECT_EQ(a.mj()->dof_damping[dof], compiled);
  EXPECT_EQ(firstDifference(a, b, 300), -1);
}

TEST(RunModel, AModelOfAnotherScenarioIsNotShared) {
  test::MujocoWarningGuard guard;
  const auto dir = test::sourceDir() / "scenarios";
  const auto ideal = std::make_shared<const Scenario>(loadScenario(dir / "default.yaml"));
  const auto contact = std::make_shared<const Scenario>(loadScenario(dir / "bearing_contact.yaml"));
  Simulation a(ideal);
  OpenOptions o;
  o.shared_model = a.modelPtr();
  try {
    Simulation b(contact, o);
    ADD_FAILURE() << "a model of another bearing model was shared";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("bearing model"), std::string::npos) << e.what();
  }
}

TEST(RunModel, ATestbedOfTheSameNameWithOtherFiguresIsNotShared) {
  test::MujocoWarningGuard guard;
  const auto dir = test::sourceDir() / "scenarios";
  const auto base = std::make_shared<const Scenario>(loadScenario(dir / "default.yaml"));
  Scenario heavier = *base;
  heavier.testbed.links[0].mass *= 1.5;  // same testbed name, another link mass
  ASSERT_EQ(heavier.testbed.name, base->testbed.name);
  Simulation a(base);
  OpenOptions o;
  o.shared_model = a.modelPtr();
  try {
    Simulation b(std::make_shared<const Scenario>(heavier), o);
    ADD_FAILURE() << "a model of another link mass was shared";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("testbed content"), std::string::npos) << e.what();
  }
  // The same figures are shared (the check is not a refusal of every second scenario).
  Simulation same(std::make_shared<const Scenario>(*base), o);
  EXPECT_EQ(same.modelPtr(), a.modelPtr());
}

}  // namespace
}  // namespace fssim
