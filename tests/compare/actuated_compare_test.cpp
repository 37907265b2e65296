// `fssim compare` on an actuated base (issue 27, item 5): the analytic propagator is given the
// recorded thrusts and wheel torque, held over each physics step as MuJoCo holds them, and the
// base mass that falls as the gas is spent (the simulation's own mjModel loses it too). Every
// shipped scenario with thrusters or a wheel agrees to 1e-6 m; two closed forms pin the physics
// down: the rocket equation for a thrust through the centre of mass, and the base's turn under
// the wheel from the angular momentum of base and rotor.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fssim/compare/comparison.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/sanitizer.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

// The figure: analytic vs simulated drift on the actuated scenarios.
constexpr double kPosTol = 1e-6;  // [m]
// The yaw of the same comparison: the base turns by up to 0.7 rad on these runs; held to the
// same 1e-6 as the single-joint comparisons (comparison_test.cpp).
constexpr double kYawTol = 1e-6;  // [rad]
// Shipped scenarios are shortened to this span (their thrusters fire from the first valve
// period, the arm moves from 0.5 s or 1 s). Under ASan 1.5 s, still past the first move's start
// and the first firings (checked in Release with the shortened span).
constexpr double kSpan = test::kAddressSanitizer ? 1.5 : 4.0;  // [s]

double columnImpulse(const StateSamples& st, const std::string& prefix, double dt) {
  double sum = 0.0;
  for (int c = 0; c < st.cols(); ++c) {
    if (st.columns[static_cast<std::size_t>(c)].rfind(prefix, 0) != 0) continue;
    for (int k = 0; k + 1 < st.rows(); ++k) sum += std::abs(st.at(k, c)) * dt;
  }
  return sum;
}

TEST(ActuatedCompare, EveryShippedActuatedScenarioAgreesWithin1e6) {
  test::MujocoWarningGuard guard;
  int actuated = 0, fired = 0, spun = 0, spent = 0;
  for (const auto& e : fs::directory_iterator(fs::path(FSSIM_SOURCE_DIR) / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    const Scenario s = loadScenario(e.path().string());
    if (!s.testbed.base.actuators.any()) continue;
    ++actuated;
    const RunResult r = runForComparison(s, kSpan);
    ASSERT_TRUE(r.error.empty()) << e.path() << ": " << r.error;
    const Comparison c = compareRun(s, r);
    const Track& a = c.tracks[static_cast<std::size_t>(c.track("analytic"))];
    const double thrust = s.testbed.base.actuators.thrusters.fitted()
                              ? columnImpulse(r.state, "thrust_", s.timestep)
                              : 0.0;
    const double wheel = s.testbed.base.actuators.wheel.fitted
                             ? columnImpulse(r.state, "wheel_torque", s.timestep)
                             : 0.0;
    const double gas = s.testbed.base.actuators.thrusters.fitted()
                           ? r.state.series("propellant_used").back()
                           : 0.0;
    std::printf("[actuated compare] %-30s %.1f s: drift %.3g m, thrust impulse %.3g N s, wheel "
                "%.3g N m s, gas %.3g kg; analytic max %.3g m %.3g rad\n",
                s.name.c_str(), c.t_end, std::hypot(c.sim_drift.x(), c.sim_drift.y()), thrust,
                wheel, gas, a.error.max_pos, a.error.max_yaw);
    EXPECT_LE(a.error.final_pos, kPosTol) << s.name;
    EXPECT_LE(a.error.max_pos, kPosTol) << s.name;
    EXPECT_LE(a.error.max_yaw, kYawTol) << s.name;
    for (const Maneuver& m : c.maneuvers) {
      const ManeuverPrediction& p = m.predictions[static_cast<std::size_t>(c.track("analytic"))];
      EXPECT_LE(p.error.max_pos, kPosTol) << s.name << ": " << m.label;
      EXPECT_LE(p.error.max_yaw, kYawTol) << s.name << ": " << m.label;
    }
    fired += thrust > 0.0;
    spun += wheel > 0.0;
    spent += gas > 0.0;
  }
  // Not vacuous: several scenarios, and within the span the thrusters fired, the wheel was
  // torqued and gas was spent on some of them.
  EXPECT_GE(actuated, 3);
  EXPECT_GE(fired, 2);
  EXPECT_GE(spun, 2);
  EXPECT_GE(spent, 2);
}


// The actuated testbed with one change of `base` (a YAML map), on ideal bearings with ideal
// servos holding the arm straight along +x (q = 0), no commands.
Scenario closedFormScenario(const std::string& base_override, double duration) {
  const std::string yaml = "name: closed_form\n"
                           "testbed:\n"
                           "  file: models/fss_marsman_actuated.yaml\n"
                           "  overrides: {base: " + base_override + "}\n"
                           "bearing: ideal\n"
                           "integrator: RK4\n"
                           "timestep: 0.001\n"
                           "duration: " + std::to_string(duration) + "\n"
                           "devices: {servo: ideal}\n";
  return parseScenario(YAML::Load(yaml),
                       std::string(FSSIM_SOURCE_DIR) + "/tests/compare/inline_scenario.yaml");
}

// Rocket equation. One thruster on the -x face at the CoM height pushes along +x, its line of
// action through the centre of mass of base and straight arm (on the B x axis): the system
// translates without turning, and the arm's joints carry no torque. With the valve open from
// t = 0 (no open delay) the system of mass m(t) = M0 - mdot t, exhaust speed c = isp g0, moves
//
//     v(t) = c ln(M0 / m),   x(t) - x(0) = c (t - (m / mdot) ln(M0 / m))
//
// (Tsiolkovsky, integrated). isp 0.5 s makes the gas visible: over 3 s the mass falls by 0.4 %,
// and the rocket's x differs from the constant-mass F t^2 / (2 M0) by 1.3e-3 of it.
// The simulation releases each step's gas at its end (mass m_k = M0 - k mdot dt over step k):
// on average the mass is mdot dt / 2 = 6.5e-7 of M0 too high, and the discrete x keeps to the
// closed form within that (measured 6.51e-7 relative); held to 1e-5, 100 times below the mass
// fall's own effect.
constexpr double kRocketRelTol = 1e-5;
// The analytic propagator against MuJoCo on the same run (both hold thrust and mass per step).
constexpr double kClosedFormAgreement = 1e-9;  // [m] and [rad]
constexpr double kClosedFormSpan = test::kAddressSanitizer ? 1.0 : 3.0;  // [s]

TEST(ActuatedCompare, ThrustThroughTheCentreOfMassFollowsTheRocketEquation) {
  test::MujocoWarningGuard guard;
  const Scenario s = closedFormScenario(
      "{thrusters: {count: 1, units: [{name: R, position: [-0.16, 0, 0], direction: [1, 0, 0]}], "
      "isp: 0.5, open_delay: 0, propellant: 1.0}}",
      kClosedFormSpan);
  const ThrusterSet& ts = s.testbed.base.actuators.thrusters;
  Simulation sim(std::make_shared<const Scenario>(s));
  ASSERT_TRUE(sim.ownsModel());
  ASSERT_NE(sim.baseActuators(), nullptr);
  const std::vector<double> full = {ts.force};
  sim.baseActuators()->demandThrust(full);
  const RunResult r = runForComparison(sim);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const Comparison c = compareRun(s, r);
  const Track& a = c.tracks[static_cast<std::size_t>(c.track("analytic"))];

  const double M0 = s.testbed.totalMass(), mdot = ts.massFlow(),
               ce = ts.isp * kStandardGravity;
  const int cf = r.state.column("thrust_R");
  double worst_sim = 0.0, worst_an = 0.0, x_rocket = 0.0, x_const = 0.0;
  for (std::size_t k = 0; k < c.t.size(); ++k) {
    const double t = c.t[k], u = mdot * t / M0, m = M0 * (1.0 - u);
    if (k + 1 < c.t.size()) {
      ASSERT_EQ(r.state.at(static_cast<int>(k), cf), ts.force) << t;
    }
    x_rocket = ce * (t + m / mdot * std::log1p(-u));  // log1p: no cancellation at small t
    x_const = ts.force * t * t / (2.0 * M0);
    const double scale = std::max(x_rocket, 1e-12);
    worst_sim = std::max(worst_sim, std::abs(c.sim[k].x() - c.sim[0].x() - x_rocket) / scale);
    worst_an = std::max(worst_an, std::abs(a.pose[k].x() - c.sim[0].x() - x_rocket) / scale);
    EXPECT_LT(std::abs(c.sim[k].z()), kClosedFormAgreement) << "the base turned at " << t;
  }
  const double gas = r.state.series("propellant_used").back();
  std::printf("[rocket] %.1f s, gas %.4g kg of %.4g: x %.6g m (constant mass %.6g); worst relative "
              "error: MuJoCo %.3g, analytic %.3g; analytic vs MuJoCo %.3g m\n",
              c.t_end, gas, M0, x_rocket, x_const, worst_sim, worst_an, a.error.max_pos);
  // The last row's propellant_used includes the step that row opens (the gas up to t_k+1).
  EXPECT_NEAR(gas, mdot * (c.t_end + s.timestep), 1e-9 * gas);
  EXPECT_LT(worst_sim, kRocketRelTol);
  EXPECT_LT(worst_an, kRocketRelTol);
  EXPECT_LT(a.error.max_pos, kClosedFormAgreement);
  // The closed form tells the falling mass from a constant one.
  EXPECT_GT(std::abs(x_const - x_rocket) / x_rocket, 20.0 * kRocketRelTol);

  // The run's own model lost the gas (the subtree masses with it); the compiled one did not,
  // and reset() fills the tank again.
  const int b = sim.model().index().base_body;
  const double tank = sim.model().mj()->body_mass[b];
  EXPECT_NEAR(tank - sim.mj()->body_mass[b], gas - mdot * s.timestep, 1e-12);
  double total = 0.0;
  for (int i = 0; i < sim.mj()->nbody; ++i) total += sim.mj()->body_mass[i];
  EXPECT_NEAR(sim.mj()->body_subtreemass[0], total, 1e-12);
  sim.reset();
  EXPECT_EQ(sim.mj()->body_mass[b], tank);
  EXPECT_EQ(sim.mj()->body_subtreemass[0], sim.model().mj()->body_subtreemass[0]);
}

// Wheel alone. The wheel's motor turns the rotor with a constant torque (no lag); nothing acts
// from outside, so the angular momentum about the system's centre of mass stays zero. With the
// arm held straight (ideal servos) the system is a rigid body plus the rotor's spin Omega
// relative to the base: I_sys omega + J_w Omega = 0, I_sys the locked system's inertia about
// its CoM (read from the model's bodies at t = 0), so the base turns at
//
//     omega = -J_w Omega / I_sys,   yaw(T) = -(J_w / I_sys) int_0^T Omega dt,
//
// and the rotor's absolute spin J_w (omega + Omega) grows by exactly the motor's impulse. The
// ideal servos' deadbeat loop meets the wheel's reaction one step late (over the first step the
// arm lags the base by 5e-8 rad and stays so), so the closed form holds from the second row on:
// measured 5e-14 relative there; held to 1e-6.
constexpr double kWheelRelTol = 1e-6;
constexpr std::size_t kServoReactionRows = 2;

double lockedInertiaZ(const mjModel* m, const mjData* d) {
  double M = 0.0, cx = 0.0, cy = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    M += m->body_mass[b];
    cx += m->body_mass[b] * d->xipos[3 * b];
    cy += m->body_mass[b] * d->xipos[3 * b + 1];
  }
  cx /= M;
  cy /= M;
  double I = 0.0;
  for (int b = 1; b < m->nbody; ++b) {
    const double* R = d->ximat + 9 * b;  // principal frame in I, row-major
    for (int j = 0; j < 3; ++j) I += R[6 + j] * R[6 + j] * m->body_inertia[3 * b + j];
    const double dx = d->xipos[3 * b] - cx, dy = d->xipos[3 * b + 1] - cy;
    I += m->body_mass[b] * (dx * dx + dy * dy);
  }
  return I;
}

TEST(ActuatedCompare, WheelTurnsTheBaseByAngularMomentumConservation) {
  test::MujocoWarningGuard guard;
  const Scenario s = closedFormScenario("{reaction_wheel: {time_constant: 0}}", kClosedFormSpan);
  const double J = s.testbed.base.actuators.wheel.inertia, tau = 0.02;  // [N m]
  Simulation sim(std::make_shared<const Scenario>(s));
  const double I_sys = lockedInertiaZ(sim.mj(), sim.data());
  ASSERT_NE(sim.baseActuators(), nullptr);
  sim.baseActuators()->demandWheelTorque(tau);
  const RunResult r = runForComparison(sim);
  ASSERT_TRUE(r.error.empty()) << r.error;
  const Comparison c = compareRun(s, r);
  const Track& a = c.tracks[static_cast<std::size_t>(c.track("analytic"))];

  const std::vector<double> Om = r.state.series("wheel_speed"), w = r.state.series("base_wz"),
                            tq = r.state.series("wheel_torque");
  double worst_rate = 0.0, turned = 0.0, impulse = 0.0;
  const std::size_t k0 = kServoReactionRows;
  for (std::size_t k = 1; k < Om.size(); ++k) {
    impulse += tq[k - 1] * s.timestep;
    if (k <= k0) continue;
    turned += -J / I_sys * 0.5 * (Om[k] + Om[k - 1]) * s.timestep;  // Omega piecewise linear
    worst_rate = std::max(worst_rate, std::abs(w[k] + J * Om[k] / I_sys));
  }
  const double w_end = -J * Om.back() / I_sys;
  const double yaw_sim = c.sim.back().z() - c.sim[k0].z();
  const double yaw_an = a.pose.back().z() - a.pose[k0].z();
  std::printf("[wheel] %.1f s: rotor %.4g rad/s, base %.4g rad/s (closed form %.4g, worst rate "
              "error %.3g); yaw %.6g rad, closed form %.6g, analytic %.6g; analytic vs MuJoCo "
              "%.3g m %.3g rad\n",
              c.t_end, Om.back(), w.back(), w_end, worst_rate, yaw_sim, turned, yaw_an,
              a.error.max_pos, a.error.max_yaw);
  EXPECT_NEAR(impulse, tau * c.t_end, 1e-9 * tau * c.t_end);
  EXPECT_NEAR(J * (w.back() + Om.back()), impulse, 1e-9 * impulse);
  EXPECT_LT(worst_rate, kWheelRelTol * std::abs(w_end));
  EXPECT_NEAR(yaw_sim, turned, kWheelRelTol * std::abs(turned));
  EXPECT_NEAR(yaw_an, turned, kWheelRelTol * std::abs(turned));
  EXPECT_LT(a.error.max_pos, kClosedFormAgreement);
  EXPECT_LT(a.error.max_yaw, kClosedFormAgreement);
}

}  // namespace
}  // namespace fssim::compare
