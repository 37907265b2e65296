#pragma once
// Synthetic coasting floats for the table identification's tests, made by the simulator's own
// run path (fssim::Simulation: MuJoCo, the devices, the disturbance hook) and seen through the
// VICON emulation (devices::Mocap, the thesis's 0.5 mm / 0.05 deg): a truth drawn at random
// (seeded) - a curved table field with a tilt, pad drags, the air tube - written as a table map
// and a devices: map; each float releases the base at rest somewhere on the table with the arm
// held in some pose, and records the base marker at `rate_hz`.

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fssim/calibrate/table_ident.hpp"
#include "fssim/devices/mocap.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::test {

struct FloatTruth {
  calib::TableIdentParams p;
  std::string map_file;
};

// Figures from AIR_BEARING_FACTS.md (other laboratories): tables flat to +-18..46 um over
// metres, so quadratic terms of 10-40 um over L = 2 m; slopes of a few urad to 20 urad (1
// arcsec = 4.8 urad); residual accelerations well below 1e-3 g. Drags and the tube are chosen
// so the 60-s floats feel them (time constants of minutes, tube periods of several minutes,
// pulls of 1e-3 N: accelerations below 1e-5 g).
inline FloatTruth drawTruth(std::mt19937_64& rng, const std::filesystem::path& dir, int degree) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), pos(0.0, 1.0);
  FloatTruth t;
  t.p.field.scale = 2.0;
  // Degree 1: a tilt of 10-20 urad (18-35 cm of drift in 60 s alone): c = slope * L [um].
  const double slope = 10e-6 + 10e-6 * pos(rng), dir_ang = M_PI * u(rng);
  t.p.field.terms.push_back({1, 0, -slope * std::cos(dir_ang) * 2.0});
  t.p.field.terms.push_back({0, 1, -slope * std::sin(dir_ang) * 2.0});
  for (int d = 2; d <= degree; ++d)
    for (int i = d; i >= 0; --i) t.p.field.terms.push_back({i, d - i, (d == 2 ? 30e-6 : 10e-6) * u(rng)});
  t.p.drag_base = 0.03 + 0.05 * pos(rng);
  t.p.drag_link = 0.01 + 0.03 * pos(rng);
  t.p.tube.stiffness = 0.5e-3 + 1.5e-3 * pos(rng);  // 1.5e-3 N at 1 m: 6e-5 m/s^2 on 23.5 kg
  t.p.tube.damping = 0.05 + 0.1 * pos(rng);
  t.p.tube.anchor = Eigen::Vector2d(1.5 * u(rng), 1.5 * u(rng));
  t.p.tube.attach = Eigen::Vector2d(-0.16, 0.0);
  t.p.base_izz = 0.22 * (0.8 + 0.4 * pos(rng));
  t.map_file = (dir / "truth_map.yaml").string();
  std::ofstream(t.map_file) << devices::formatTableMap(t.p.field);
  return t;
}

struct FloatPlan {
  double x = 0, y = 0, yaw = 0;
  std::vector<double> q_deg;
};

inline FloatPlan drawRelease(std::mt19937_64& rng, int links) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  FloatPlan f{1.1 * u(rng), 1.1 * u(rng), M_PI * u(rng), {}};
  for (int i = 0; i < links; ++i) f.q_deg.push_back(50.0 * u(rng));
  return f;
}

// One float of `duration` s: the simulation of the truth, the base marker at `rate_hz` with
// VICON noise (stream `seed`).
inline calib::CoastingRun simulateFloat(const std::filesystem::path& dir, const Testbed& tb,
                                        const FloatTruth& truth, const FloatPlan& f,
                                        double duration, double rate_hz, uint64_t seed) {
  std::string q;
  for (std::size_t i = 0; i < f.q_deg.size(); ++i)
    q += fmt::format("{}{}: {}", i ? ", " : "", tb.links[i].name, f.q_deg[i]);
  std::string pads;
  for (std::size_t k = 0; k < tb.base.pads.size(); ++k)
    pads += fmt::format("base_pad{}: {{drag: {}}}, ", k, truth.p.drag_base);
  for (const Link& L : tb.links) pads += fmt::format("{}_pad: {{drag: {}}}, ", L.name, truth.p.drag_link);
  const auto& tu = truth.p.tube;
  const std::string yaml = fmt::format(R"(
name: coasting_float
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.004
duration: {}
seed: {}
initial: {{base: {{x: {}, y: {}, yaw: {}}}, q_deg: {{{}}}}}
devices:
  servo: ideal
  table_map: {}
  bearings: {{pads: {{{}}}}}
  tube: {{stiffness: {}, damping: {}, anchor: [{}, {}], attach: [{}, {}]}}
)",
                                       duration, seed, f.x, f.y, f.yaw, q, truth.map_file, pads,
                                       tu.stiffness, tu.damping, tu.anchor.x(), tu.anchor.y(),
                                       tu.attach.x(), tu.attach.y());
  auto s = std::make_shared<Scenario>(parseScenario(YAML::Load(yaml), (dir / "float.yaml").string()));
  // The truth's base Izz: the simulated testbed carries it.
  s->testbed.base.inertia(2, 2) = truth.p.base_izz;
  Simulation sim(s);
  devices::MocapConfig mc{0.5e-3, 0.05 * M_PI / 180.0};
  devices::Mocap vicon(sim.model(), mc, seed);
  calib::CoastingRun run;
  run.label = fmt::format("float at ({:.2f}, {:.2f})", f.x, f.y);
  run.q = Eigen::VectorXd(static_cast<Eigen::Index>(f.q_deg.size()));
  for (std::size_t i = 0; i < f.q_deg.size(); ++i) run.q[static_cast<Eigen::Index>(i)] = f.q_deg[i] * M_PI / 180.0;
  const long every = std::lround(1.0 / (rate_hz * sim.timestep()));
  devices::MocapSample cap;
  for (long k = 0;; ++k) {
    if (k % every == 0) {
      vicon.capture(sim.mj(), sim.data(), cap);
      run.t.push_back(sim.time());
      run.marker.emplace_back(cap.base.x, cap.base.y, cap.base.theta);
    }
    if (sim.finished()) break;
    sim.step();
  }
  return run;
}

}  // namespace fssim::test
