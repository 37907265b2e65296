// The per-mjData passive-force hook: a handler acts only on its own mjData, in every evaluation
// of the dynamics (each RK4 stage), a callback installed before it keeps running, and the global
// callback is handed back when the last hook goes.

#include "fssim/devices/passive_hook.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::devices {
namespace {

// Relative size of the neglected O(dt) terms in a one-step displacement from rest.
constexpr double kFirstOrderRelTol = 1e-6;

struct Counter {
  int calls = 0;
  double force = 0.0;  // added to dof 0
};

void addForce(void* ctx, const mjModel*, mjData* d) {
  Counter& c = *static_cast<Counter*>(ctx);
  ++c.calls;
  d->qfrc_passive[0] += c.force;
}

int g_previous_calls = 0;
void previousCallback(const mjModel*, mjData*) { ++g_previous_calls; }

MjModelPtr model(const std::string& integrator) {
  ModelOptions opt;
  opt.bearing = BearingModel::Ideal;
  opt.integrator = parseIntegrator(integrator);
  return buildMujocoModel(loadTestbed(test::modelPath("fss_marsman_nominal.yaml")), opt);
}

TEST(PassiveForceHook, ActsOnItsOwnDataInEveryRk4Stage) {
  test::MujocoWarningGuard guard;
  const MjModelPtr m = model("RK4");
  MjDataPtr a(mj_makeData(m.get())), b(mj_makeData(m.get()));
  Counter ca, cb;
  ca.force = 2.0;  // [N] along the base's x slide
  cb.force = -1.0;
  {
    PassiveForceHook ha, hb;
    ha.attach(a.get(), addForce, &ca);
    hb.attach(b.get(), addForce, &cb);
    EXPECT_THROW(PassiveForceHook().attach(a.get(), addForce, &cb), std::logic_error);
    mj_step(m.get(), a.get());
    EXPECT_EQ(ca.calls, 4);  // mj_forward and three further RK4 stages
    EXPECT_EQ(cb.calls, 0);
    mj_forward(m.get(), b.get());
    EXPECT_EQ(cb.calls, 1);
    EXPECT_DOUBLE_EQ(b->qfrc_passive[0], -1.0);
    // From rest, x(dt) = (M^-1)_00 F dt^2 / 2: the force was there in all four stages (had it
    // been in the first stage only, RK4 would give a third of that). Velocity terms enter at
    // O(dt^3), orders below the tolerance.
    std::vector<mjtNum> e(m->nv, 0.0), x(m->nv, 0.0);
    e[0] = 1.0;
    mj_solveM(m.get(), b.get(), x.data(), e.data(), 1);
    const double dt = m->opt.timestep;
    const double expected = 0.5 * x[0] * ca.force * dt * dt;
    EXPECT_NEAR(a->qpos[0], expected, kFirstOrderRelTol * expected);
  }
  EXPECT_EQ(mjcb_passive, nullptr);  // handed back
  mj_forward(m.get(), a.get());
  EXPECT_EQ(ca.calls, 4);
  EXPECT_DOUBLE_EQ(a->qfrc_passive[0], 0.0);
}

TEST(PassiveForceHook, KeepsACallbackInstalledBeforeIt) {
  test::MujocoWarningGuard guard;
  const MjModelPtr m = model("Euler");
  MjDataPtr d(mj_makeData(m.get()));
  g_previous_calls = 0;
  mjcb_passive = previousCallback;
  Counter c;
  {
    PassiveForceHook h;
    h.attach(d.get(), addForce, &c);
    mj_forward(m.get(), d.get());
    EXPECT_EQ(g_previous_calls, 1);
    EXPECT_EQ(c.calls, 1);
    h.detach();
    EXPECT_FALSE(h.attached());
    EXPECT_EQ(mjcb_passive, previousCallback);
  }
  mjcb_passive = nullptr;
}

TEST(PassiveForceHook, SurvivesTheDispatcherBeingSavedAndPutBack) {
  test::MujocoWarningGuard guard;
  const MjModelPtr m = model("Euler");
  MjDataPtr d(mj_makeData(m.get()));
  Counter c;
  c.force = 1.0;
  mjfGeneric saved = nullptr;
  {
    PassiveForceHook h;
    h.attach(d.get(), addForce, &c);
    EXPECT_TRUE(PassiveForceHook::dispatching());
    saved = mjcb_passive;  // somebody saves the callback, sets their own ...
    mjcb_passive = previousCallback;
    EXPECT_FALSE(PassiveForceHook::dispatching());
  }
  mjcb_passive = saved;  // ... and puts the saved one (the dispatcher) back after the hooks went
  {
    PassiveForceHook h;
    h.attach(d.get(), addForce, &c);  // must not chain the dispatcher to itself
    mj_forward(m.get(), d.get());
    EXPECT_EQ(c.calls, 1);
    EXPECT_DOUBLE_EQ(d->qfrc_passive[0], 1.0);
  }
  mjcb_passive = nullptr;
}

TEST(PassiveForceHook, AFailedAttachKeepsThePreviousAttachment) {
  const MjModelPtr m = model("Euler");
  MjDataPtr a(mj_makeData(m.get())), b(mj_makeData(m.get()));
  Counter ca, cb;
  ca.force = 1.0;
  cb.force = 2.0;
  PassiveForceHook ha, hb;
  ha.attach(a.get(), addForce, &ca);
  hb.attach(b.get(), addForce, &cb);
  EXPECT_THROW(hb.attach(a.get(), addForce, &cb), std::logic_error);
  mj_forward(m.get(), b.get());
  EXPECT_EQ(cb.calls, 1);
  EXPECT_DOUBLE_EQ(b->qfrc_passive[0], 2.0);
}

}  // namespace
}  // namespace fssim::devices
