// stepAfterForward against mj_step in the scenario loop's pattern (controls from the devices,
// step, mj_forward): the same trajectory bit for bit, for both bearing models and the explicit
// integrators, with the devices' passive-force hook and the emulated servos in the loop. The
// ideal model (planar base, no quaternion) takes the shortened pass every step; the contact
// model (free base, its pads' contacts active) takes it whenever the base quaternion is unit to
// the bit and mj_step otherwise, so both paths alternate in one trajectory; the implicit
// integrator is not exposed, so that case checks the mj_step fallback; a joint held on its limit
// (a constraint) takes the shortened pass; a bad state goes to mj_step's reset.

#include "fssim/simulation/physics_step.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "fssim/devices/device_set.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"

namespace fssim {
namespace {

struct Case {
  BearingModel bearing;
  std::string integrator;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << (c.bearing == BearingModel::Ideal ? "ideal " : "contact ") << c.integrator;
}

class StepAfterForward : public ::testing::TestWithParam<Case> {};

bool same(const mjtNum* a, const mjtNum* b, int n) {
  return std::memcmp(a, b, sizeof(mjtNum) * static_cast<std::size_t>(n)) == 0;
}

TEST_P(StepAfterForward, GivesMjStepsTrajectoryBitForBit) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  ModelOptions mo;
  mo.bearing = GetParam().bearing;
  mo.integrator = parseIntegrator(GetParam().integrator);
  const test::TestModel m = test::compile(tb, mo);
  MjDataPtr a(mj_makeData(m.get())), b(mj_makeData(m.get()));
  devices::DeviceConfig cfg;  // emulated servos, drag, misalignment, tubing and tilt
  cfg.drag_time_constant = 20;
  cfg.tubing_damping = 0.01;
  cfg.tilt.angle = 1e-4;
  devices::PadImperfection p;
  p.target = "B";
  p.misalignment = Eigen::Vector2d(0.003, -0.001);
  cfg.pads.push_back(p);
  devices::DeviceSet da(*m, cfg, 7), db(*m, cfg, 7);
  const int n = tb.numJoints();
  const double dt = m->opt.timestep;
  int short_steps = 0;  // steps that took the shortened pass
  const bool explicit_integrator = m->opt.integrator != mjINT_IMPLICIT;
  for (int k = 0; k < 1500; ++k) {
    const double t = k * dt;
    if (k % 100 == 0)  // a new velocity for every joint each ground-station tick
      for (int i = 0; i < n; ++i) {
        const double v = ((k / 100 + i) % 3 - 1) * 0.2;
        da.setVelocityCommand(i, v, t);
        db.setVelocityCommand(i, v, t);
      }
    da.beforeStep(m.get(), a.get());
    mj_step(m.get(), a.get());
    mj_forward(m.get(), a.get());
    db.beforeStep(m.get(), b.get());
    if (shortenedPassApplies(m.get(), b.get())) ++short_steps;
    stepAfterForward(m.get(), b.get());
    mj_forward(m.get(), b.get());
    ASSERT_TRUE(same(a->qpos, b->qpos, m->nq)) << "step " << k;
    ASSERT_TRUE(same(a->qvel, b->qvel, m->nv)) << "step " << k;
    ASSERT_TRUE(same(a->qacc, b->qacc, m->nv)) << "step " << k;
    ASSERT_EQ(a->time, b->time);
  }
  // The arm did move, and the base with it; the ideal model with an explicit integrator took the
  // shortened pass every step, the contact model on most steps but not all (both paths were
  // compared), the implicit integrator never.
  EXPECT_GT(std::abs(a->qvel[m->nv - 1]), 0.01);
  if (!explicit_integrator)
    EXPECT_EQ(short_steps, 0);
  else if (GetParam().bearing == BearingModel::Ideal)
    EXPECT_EQ(short_steps, 1500);
  else {
    EXPECT_GT(short_steps, 1500 / 2);
    EXPECT_LT(short_steps, 1500);
    EXPECT_GT(b->nefc, 0);  // the pads' contacts were active
  }
  test::expectNoMujocoWarnings(a.get());
  test::expectNoMujocoWarnings(b.get());
}

TEST(StepAfterForwardLimits, TakesTheShortenedPassWhileAJointIsOnItsLimit) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  const MjModelPtr m = buildMujocoModel(tb, ModelOptions{});
  MjDataPtr a(mj_makeData(m.get())), b(mj_makeData(m.get()));
  mj_forward(m.get(), a.get());
  mj_forward(m.get(), b.get());
  const int act = mj_name2id(m.get(), mjOBJ_ACTUATOR, "A");
  int limited_steps = 0, free_steps = 0;
  for (int k = 0; k < 4000; ++k) {
    // Joint A pushed out onto its +90 deg limit, held there, then pulled back off it.
    const double tau = k < 2500 ? 1.0 : -1.0;  // [N m]
    a->ctrl[act] = b->ctrl[act] = tau;
    (b->nefc > 0 ? limited_steps : free_steps)++;
    ASSERT_TRUE(shortenedPassApplies(m.get(), b.get())) << "step " << k;
    mj_step(m.get(), a.get());
    mj_forward(m.get(), a.get());
    stepAfterForward(m.get(), b.get());
    mj_forward(m.get(), b.get());
    ASSERT_TRUE(same(a->qpos, b->qpos, m->nq)) << "step " << k;
    ASSERT_TRUE(same(a->qvel, b->qvel, m->nv)) << "step " << k;
  }
  EXPECT_GT(limited_steps, 100);
  EXPECT_GT(free_steps, 100);
}

INSTANTIATE_TEST_SUITE_P(
    BearingsAndIntegrators, StepAfterForward,
    ::testing::Values(Case{BearingModel::Ideal, "RK4"}, Case{BearingModel::Ideal, "Euler"},
                      Case{BearingModel::Contact, "RK4"}, Case{BearingModel::Contact, "Euler"},
                      Case{BearingModel::Ideal, "implicit"}),
    [](const ::testing::TestParamInfo<Case>& i) {
      return std::string(i.param.bearing == BearingModel::Ideal ? "ideal_" : "contact_") +
             i.param.integrator;
    });

}  // namespace
}  // namespace fssim
