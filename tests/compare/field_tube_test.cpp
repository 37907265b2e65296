// The table height field and the air tube (docs/DEVICES.md, "Table height field", "Air tube")
// against closed forms in the analytic propagator, and MuJoCo (fssim run's path) against the
// informed analytic model under both: a bowl z = a r^2 makes the system CoM oscillate at
// omega = sqrt(2 g a) whatever the joints do; the tube on a point-like (rigid, attached through
// its CoM) system is a damped oscillator omega = sqrt(k / M), zeta = c / (2 sqrt(k M)); a plane
// map gives the table tilt's run.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "fssim/compare/comparison.hpp"
#include "fssim/compare/disturbance_wrenches.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::compare {
namespace {

// The propagator at rtol 1e-12 over a few seconds (as disturbance_wrenches_test.cpp).
constexpr double kIntegrationTol = 1e-9;  // [m], [rad]
// MuJoCo (RK4, 1 ms, the hook in every stage) against the informed model: comparison_test.cpp's.
constexpr double kInformedTol = 1e-9;     // [m], [rad]
// A plane map against the tilt: the wrenches differ at round-off (1e-17 N), the runs by far less
// than a nanometre.
constexpr double kPlaneVsTiltTol = 1e-12;  // [m], [rad]

Testbed nominal() { return loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string()); }

std::vector<double> times(double T, int k) {
  std::vector<double> t;
  for (int i = 1; i <= k; ++i) t.push_back(T * i / k);
  return t;
}

Eigen::Vector3d comAt(const dyn::Model& m, const dyn::JointTrajectory& traj, double t,
                      const dyn::BasePose& pose) {
  dyn::Workspace ws(m);
  Eigen::VectorXd q(m.n), qd(m.n);
  traj.evaluate(t, q, qd);
  dyn::forwardKinematics(m, pose, q, ws);
  return dyn::systemCom(m, ws);
}

TEST(FieldClosedForm, BowlMakesTheSystemCoMOscillateAtSqrt2ga) {
  const Testbed tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  const double omega = 1.5, a = omega * omega / (2.0 * tb.gravity);  // z = a |p - x0|^2
  const Eigen::Vector2d x0(0.9, -0.3);
  devices::DeviceConfig cfg;
  cfg.table.origin = x0;
  cfg.table.terms = {{2, 0, a}, {0, 2, a}};
  const devices::DisturbanceModel dist(tb, cfg);
  const dyn::FunctionTrajectory traj(
      m.n, [n = m.n](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        for (int i = 0; i < n; ++i) {  // the arm waves: the CoM's motion must not care
          q[i] = 0.4 / (1 + i) * std::sin((0.7 + 0.3 * i) * t);
          qd[i] = 0.4 / (1 + i) * (0.7 + 0.3 * i) * std::cos((0.7 + 0.3 * i) * t);
        }
      });
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  DisturbanceWrenches w(dist, m);
  dyn::DriftPropagator p(m, traj, o, dyn::DriftTerms{{&w}, nullptr});
  const dyn::BasePose pose0 = dyn::planarPose(0.0, 0.0, 0.0, tb.base.com_height);
  const Eigen::Vector2d c0 = comAt(m, traj, 0.0, pose0).head<2>() - x0;
  const double T = 2.0 * M_PI / omega;
  const auto out = p.run(0.0, pose0, 0.0, dyn::Vec6::Zero(), times(T, 8));
  for (const auto& s : out) {
    const Eigen::Vector2d c = comAt(m, traj, s.t, s.pose).head<2>() - x0;
    EXPECT_LT((c - c0 * std::cos(omega * s.t)).norm(), kIntegrationTol) << "t = " << s.t;
  }
  EXPECT_GT(c0.norm(), 0.5);  // a real swing: half a metre
}

TEST(TubeClosedForm, PointLikeSystemIsADampedOscillator) {
  const Testbed tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  const dyn::FunctionTrajectory held(
      m.n, [](double, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        q.setConstant(0.2);
        qd.setZero();
      });
  const dyn::BasePose pose0 = dyn::planarPose(0.0, 0.0, 0.0, tb.base.com_height);
  const Eigen::Vector2d c_sys = comAt(m, held, 0.0, pose0).head<2>();
  const double M = m.total_mass, k = 2.0, zeta = 0.1, c = 2.0 * zeta * std::sqrt(k * M);
  const Eigen::Vector2d x0(0.12, -0.05);  // CoM minus anchor at t = 0
  devices::DeviceConfig cfg;
  cfg.tube = {k, c, c_sys - x0, c_sys};  // attached through the system CoM (base at the origin)
  const devices::DisturbanceModel dist(tb, cfg);
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  DisturbanceWrenches w(dist, m);
  dyn::DriftPropagator p(m, held, o, dyn::DriftTerms{{&w}, nullptr});
  const double wn = std::sqrt(k / M), wd = wn * std::sqrt(1.0 - zeta * zeta);
  const auto out = p.run(0.0, pose0, 0.0, dyn::Vec6::Zero(), times(2.5 * 2 * M_PI / wn, 10));
  for (const auto& s : out) {
    const double e = std::exp(-zeta * wn * s.t);
    const Eigen::Vector2d expect =
        e * (x0 * std::cos(wd * s.t) + x0 * (zeta * wn / wd) * std::sin(wd * s.t));
    const Eigen::Vector2d got = comAt(m, held, s.t, s.pose).head<2>() - (c_sys - x0);
    EXPECT_LT((got - expect).norm(), kIntegrationTol) << "t = " << s.t;
    EXPECT_NEAR(s.yaw, 0.0, kIntegrationTol) << "t = " << s.t;  // the pull is through the CoM
  }
}

// MuJoCo against the informed model, and a plane map against the tilt, through fssim run's path.
class FieldScenario : public ::testing::Test {
 protected:
  test::TempDir dir{"field_compare"};
  std::string writeMap(const std::string& terms) {
    const auto p = dir.path() / ("map" + std::to_string(n_++) + ".yaml");
    std::ofstream(p) << "format: fssim-table-map\nversion: 1\norigin: [0.4, -0.6]\nscale: 2.0\n"
                     << "terms: " << terms << "\n";
    return p.string();
  }
  Comparison compare(const std::string& devices, double duration) {
    test::MujocoWarningGuard guard;
    const std::string yaml = R"(
name: field_compare
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
integrator: RK4
timestep: 0.001
duration: )" + std::to_string(duration) + R"(
devices: )" + devices + R"(
commands:
  - {type: move, link: A, to_deg: 30, duration: 1.5, profile: cosine, start: 0.3}
  - {type: move, link: C, to_deg: -30, duration: 1.5, profile: cosine, delay: 0.3}
)";
    const Scenario s = parseScenario(YAML::Load(yaml), (dir.path() / "inline.yaml").string());
    const RunResult r = runForComparison(s);
    EXPECT_TRUE(r.complete) << r.error;
    return compareRun(s, r);
  }
  int n_ = 0;
};

const Track& track(const Comparison& c, const std::string& name) {
  const int k = c.track(name);
  EXPECT_GE(k, 0) << name;
  return c.tracks[static_cast<std::size_t>(std::max(k, 0))];
}

TEST_F(FieldScenario, InformedModelAgreesWithMujocoUnderACurvedFieldAndTheTube) {
  const std::string map = writeMap("{x1y0: -30, x0y1: 12, x2y0: 400, x1y1: -150, x0y2: 250, "
                                   "x3y0: 80, x1y2: -60}");
  const Comparison c = compare("{table_map: " + map +
                                   ", tube: {stiffness: 0.4, damping: 0.3, anchor: [0.5, 1.5], "
                                   "attach: [-0.16, 0.05]}, bearings: {drag_time_constant: 80}}",
                               4.0);
  ASSERT_TRUE(c.disturbances);
  const ErrorStats& ideal = track(c, "analytic").error;
  const ErrorStats& told = track(c, "informed").error;
  EXPECT_GT(ideal.max_pos, 1e-4);  // the field and the tube move the base visibly
  EXPECT_LE(told.max_pos, kInformedTol);
  EXPECT_LE(told.max_yaw, kInformedTol);
  std::printf("analytic max %.3g m, informed max %.3g m / %.3g rad\n", ideal.max_pos,
              told.max_pos, told.max_yaw);
}

TEST_F(FieldScenario, PlaneMapRunsAsTheTableTilt) {
  const double angle = 80e-6, dir_deg = 30.0;
  const devices::TableField plane = devices::tiltPlane(angle, dir_deg * M_PI / 180.0);
  const std::string map = writeMap(fmt::format("{{x1y0: {}, x0y1: {}}}",
                                               plane.terms[0].c * 2e6, plane.terms[1].c * 2e6));
  // (scale 2: the map's u = x / 2, so its coefficients are twice the slope's)
  const Comparison a = compare("{table_tilt: {angle_urad: 80, direction_deg: 30}}", 4.0);
  const Comparison b = compare("{table_map: " + map + "}", 4.0);
  ASSERT_EQ(a.sim.size(), b.sim.size());
  double dmax = 0.0;
  for (std::size_t i = 0; i < a.sim.size(); ++i) dmax = std::max(dmax, (a.sim[i] - b.sim[i]).norm());
  EXPECT_LT(dmax, kPlaneVsTiltTol);
  std::printf("plane map vs tilt: max %.3g\n", dmax);
  EXPECT_GT(a.sim_drift.head<2>().norm(), 1e-4);  // the tilt drove the base
}

}  // namespace
}  // namespace fssim::compare
