// Base actuators in the testbed file and the generated MJCF: the standard thruster layout, the
// defaults, every bad input named by file, line and key, the MJCF of all three bearing models
// (thruster motors on sites, the wheel's body after the links), and a testbed without them
// generating exactly what it did before (the committed models/*.xml, mjcf_test.cpp).
#include "fssim/model/base_actuators.hpp"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <cmath>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "model/bad_testbeds.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/test_model.hpp"

namespace fssim {
namespace {

constexpr double kEps = 1e-15;

std::string actuatedText() { return test::readText(test::modelPath("fss_marsman_actuated.yaml")); }

Testbed parse(const std::string& text) { return parseTestbed(YAML::Load(text), "actuated.yaml"); }

// The line of `needle` (first occurrence) in `text`, 1-based.
int lineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + pos, '\n'));
}

TEST(BaseActuators, ShippedTestbedHasTheStandardLayoutAndTheDefaults) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_actuated.yaml"));
  const BaseActuators& a = tb.base.actuators;
  ASSERT_TRUE(a.thrusters.fitted());
  ASSERT_EQ(a.thrusters.count(), 8);
  const ThrusterSet defaults;
  EXPECT_EQ(a.thrusters.force, defaults.force);
  EXPECT_EQ(a.thrusters.isp, defaults.isp);
  EXPECT_EQ(a.thrusters.propellant, defaults.propellant);
  const ReactionWheel wd;
  EXPECT_TRUE(a.wheel.fitted);
  EXPECT_EQ(a.wheel.inertia, wd.inertia);
  EXPECT_NEAR(a.wheel.speed_limit, 6000 * 2 * M_PI / 60, 1e-12);
  // Pairs give pure forces and pure torques: the directions and moments of all eight sum to 0,
  // every nozzle sits on a corner of the footprint, and each direction is a unit axis.
  Eigen::Vector3d sum_f = Eigen::Vector3d::Zero();
  double sum_n = 0.0;
  const Eigen::Vector3d h = tb.base.footprint / 2;
  for (const Thruster& t : a.thrusters.units) {
    sum_f += t.direction;
    sum_n += t.position.x() * t.direction.y() - t.position.y() * t.direction.x();
    EXPECT_NEAR(std::abs(t.position.x()), h.x(), kEps);
    EXPECT_NEAR(std::abs(t.position.y()), h.y(), kEps);
    EXPECT_NEAR(t.direction.norm(), 1.0, kEps);
    // The force points back across the corner: toward the base's inside along its axis.
    EXPECT_LT(t.direction.dot(t.position), 0.0) << t.name;
  }
  EXPECT_LT(sum_f.norm(), kEps);
  EXPECT_LT(std::abs(sum_n), kEps);
  // Gas flow of one valve: force / (isp g0).
  EXPECT_NEAR(a.thrusters.massFlow(), 0.15 / (46 * 9.80665), 1e-18);
}

TEST(BaseActuators, EmptyMapsGiveTheDefaultSets) {
  const std::string text = test::edit(test::nominalText(), "  rgba: [0.78, 0.78, 0.80, 1.0]\n",
                                      "  rgba: [0.78, 0.78, 0.80, 1.0]\n  thrusters:\n  "
                                      "reaction_wheel: {}\n");
  const Testbed tb = parse(text);
  EXPECT_EQ(tb.base.actuators.thrusters.count(), 8);
  EXPECT_TRUE(tb.base.actuators.wheel.fitted);
  EXPECT_EQ(tb.base.actuators.wheel.torque_limit, ReactionWheel{}.torque_limit);
  // Without the keys nothing is fitted.
  EXPECT_FALSE(parse(test::nominalText()).base.actuators.any());
}

struct BadActuator {
  const char* label;
  const char* from;
  const char* to;
  const char* key;
  const char* message;
  const char* line_of = nullptr;  // text on the expected line (default: the edit's)
};

// Edits of the actuated testbed that must be refused, with the key and what the message says.
const BadActuator kBad[] = {
    {"pointing_into_base",
     "    count: 8                        # standard layout: two per corner, tangential",
     "    units: [{name: bad, position: [0.16, 0.0, 0.0], direction: [1, 0, 0]}]",
     "base.thrusters.units[0].direction", "points into the base"},
    {"inside_base",
     "    count: 8                        # standard layout: two per corner, tangential",
     "    units: [{name: in, position: [0.05, 0.0, 0.0], direction: [1, 0, 0]}]",
     "base.thrusters.units[0].position", "inside the base's footprint"},
    {"zero_direction",
     "    count: 8                        # standard layout: two per corner, tangential",
     "    units: [{position: [0.16, 0.16, 0.0], direction: [0, 0, 0]}]",
     "base.thrusters.units[0].direction", "must not be zero"},
    {"duplicate_name",
     "    count: 8                        # standard layout: two per corner, tangential",
     "    units: [{name: a, position: [0.16, 0.16, 0], direction: [-1, 0, 0]}, "
     "{name: a, position: [-0.16, 0.16, 0], direction: [1, 0, 0]}]",
     "base.thrusters.units[1].name", "unique"},
    {"wheel_torque_unlimited", "    torque_limit: 0.1 ", "    torque_limit: .inf ",
     "base.reaction_wheel.torque_limit", "needs a finite, positive torque limit"},
    {"wheel_torque_zero", "    torque_limit: 0.1 ", "    torque_limit: 0 ",
     "base.reaction_wheel.torque_limit", "needs a finite, positive torque limit"},
    {"wheel_speed_unlimited", "    speed_limit_rpm: 6000", "    speed_limit_rpm: ~",
     "base.reaction_wheel.speed_limit_rpm", "needs a finite, positive speed limit"},
    {"rotor_too_heavy", "    mass: 0.5                       # rotor",
     "    mass: 12.5                      # rotor", "base.reaction_wheel",
     "does not fit in the base", "    inertia: 1.0e-3"},
    {"rotor_unphysical", "    transverse_inertia: 5.1e-4 ", "    transverse_inertia: 1.0e-4 ",
     "base.reaction_wheel", "triangle inequality", "    inertia: 1.0e-3"},
    {"unknown_key", "    isp: 46 ", "    ips: 46 ", "base.thrusters.ips", "did you mean 'isp'"},
    {"min_on_beyond_period", "    min_on_time: 0.010 ", "    min_on_time: 0.2 ",
     "base.thrusters.min_on_time", "exceeds the pwm period"},
    {"open_delay_beyond_period", "    open_delay: 0.006 ", "    open_delay: 0.15 ",
     "base.thrusters.open_delay", "open delay 0.15 s exceeds the pwm period 0.1 s"},
    {"schmitt_inverted", "    pwm_period: 0.1 ",
     "    pwm_period: 0.1\n    schmitt: {on: 0.2, off: 0.5}", "base.thrusters.schmitt",
     "0 <= off < on <= 1", "    schmitt:"},
    // 12 kg base, 0.5 kg rotor: 11.5 kg of gas would leave a massless body.
    {"propellant_heavier_than_the_base",
     "    propellant: 0.1                 # [kg] of the tank's air set aside for the thrusters",
     "    propellant: 11.5", "base.thrusters.propellant", "part of the base's mass"},
};

class BadActuatorInput : public ::testing::TestWithParam<BadActuator> {};

TEST_P(BadActuatorInput, IsAnInputErrorAtItsKeyAndLine) {
  const BadActuator& c = GetParam();
  const std::string text = test::edit(actuatedText(), c.from, c.to);
  try {
    parse(text);
    FAIL() << c.label << ": accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), c.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << e.what();
    EXPECT_EQ(e.file(), "actuated.yaml");
    const std::string at = c.line_of ? c.line_of : std::string(c.to).substr(0, 12);
    EXPECT_EQ(e.line(), lineOf(text, at)) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, BadActuatorInput, ::testing::ValuesIn(kBad),
                         [](const auto& info) { return std::string(info.param.label); });

TEST(BaseActuators, NozzleOnAFaceExhaustingOutwardIsAccepted) {
  // On the +x face, exhausting +x (force -x): the exhaust leaves the base.
  const std::string text = test::edit(
      actuatedText(),
      "    count: 8                        # standard layout: two per corner, tangential",
      "    units: [{position: [0.16, 0.1, 0.0], direction: [-1, 0, 0]}]");
  EXPECT_EQ(parse(text).base.actuators.thrusters.count(), 1);
}

// The generated model of the actuated testbed for every bearing model: names, the wheel body
// after the links, mass and inertia split between base body and rotor.
class ActuatedMjcf : public ::testing::TestWithParam<BearingModel> {};

TEST_P(ActuatedMjcf, ThrustersOnSitesAndTheWheelAfterTheLinks) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_actuated.yaml"));
  ModelOptions opt;
  opt.bearing = GetParam();
  const test::TestModel m = test::compile(tb, opt);
  const ModelIndex& ix = m.cm->index();
  const int n = tb.numJoints();
  // Links stay MuJoCo bodies i + 2; the wheel is the last body, its hinge the last dof.
  for (int i = 0; i < n; ++i) EXPECT_EQ(ix.link_body[static_cast<std::size_t>(i)], i + 2);
  EXPECT_EQ(ix.wheel_body, m->nbody - 1);
  EXPECT_EQ(ix.wheel_dof, m->nv - 1);
  EXPECT_EQ(m->body_parentid[ix.wheel_body], ix.base_body);
  EXPECT_EQ(m->nu, n + 8 + 1);
  ASSERT_EQ(ix.thruster_actuator.size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    const int a = ix.thruster_actuator[k];
    const Thruster& t = tb.base.actuators.thrusters.units[k];
    EXPECT_EQ(m->actuator_trntype[a], mjTRN_SITE);
    EXPECT_EQ(m->actuator_trnid[2 * a], ix.thruster_site[k]);
    for (int j = 0; j < 3; ++j) EXPECT_EQ(m->actuator_gear[6 * a + j], t.direction[j]);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a], 0.0);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], 0.15);
    EXPECT_EQ(m->site_bodyid[ix.thruster_site[k]], ix.base_body);
  }
  // Base body + rotor = the testbed's base, exactly.
  const ReactionWheel& w = tb.base.actuators.wheel;
  EXPECT_EQ(m->body_mass[ix.base_body] + m->body_mass[ix.wheel_body], tb.base.mass);
  EXPECT_NEAR(m->body_inertia[3 * ix.base_body + 2] + m->body_inertia[3 * ix.wheel_body + 2],
              tb.base.inertia(2, 2), 1e-15);
  EXPECT_EQ(m->body_inertia[3 * ix.wheel_body + 2], w.inertia);
  double total = 0.0;
  for (int b = 1; b < m->nbody; ++b) total += m->body_mass[b];
  EXPECT_NEAR(total, tb.totalMass(), 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Bearings, ActuatedMjcf,
                         ::testing::Values(BearingModel::Ideal, BearingModel::Contact,
                                           BearingModel::Free),
                         [](const auto& info) { return std::string(toString(info.param)); });

TEST(ActuatedMjcf, OneThrustersForceActsAtItsNozzleAlongItsDirection) {
  // One thruster's motor at full thrust, everything else zero, free bearings from rest: the
  // generalized force equals J^T [f; (p - c) x f] of the force at the site (mj_applyFT).
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_actuated.yaml"));
  ModelOptions opt;
  opt.bearing = BearingModel::Free;
  const test::TestModel m = test::compile(tb, opt);
  const ModelIndex& ix = m.cm->index();
  MjDataPtr d(mj_makeData(m.get()));
  d->qpos[ix.base_qpos + 3] = std::cos(0.3);  // a yawed base: the force turns with it
  d->qpos[ix.base_qpos + 6] = std::sin(0.3);
  for (int k = 0; k < 8; ++k) {
    mj_resetData(m.get(), d.get());
    d->qpos[ix.base_qpos + 3] = std::cos(0.3);
    d->qpos[ix.base_qpos + 6] = std::sin(0.3);
    d->ctrl[ix.thruster_actuator[static_cast<std::size_t>(k)]] = 0.15;
    mj_forward(m.get(), d.get());
    const int s = ix.thruster_site[static_cast<std::size_t>(k)];
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d->site_xmat + 9 * s);
    const Eigen::Vector3d f =
        0.15 * (R * tb.base.actuators.thrusters.units[static_cast<std::size_t>(k)].direction);
    std::vector<mjtNum> expect(static_cast<std::size_t>(m->nv), 0.0);
    const mjtNum torque[3] = {0, 0, 0};
    mj_applyFT(m.get(), d.get(), f.data(), torque, d->site_xpos + 3 * s, ix.base_body,
               expect.data());
    for (int v = 0; v < m->nv; ++v)
      EXPECT_NEAR(d->qfrc_actuator[v], expect[static_cast<std::size_t>(v)], 1e-15) << k << " " << v;
  }
}

TEST(ActuatedMjcf, CommittedModelIsCurrent) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_actuated.yaml"));
  EXPECT_EQ(generateMjcf(tb, {}), test::readText(test::modelPath("fss_marsman_actuated.xml")))
      << "models/fss_marsman_actuated.xml is stale: regenerate with fssim model "
         "models/fss_marsman_actuated.yaml -o models/fss_marsman_actuated.xml";
}

}  // namespace
}  // namespace fssim
