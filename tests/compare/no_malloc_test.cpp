// The drift propagator under the scenario disturbances (DisturbanceWrenches) does not allocate
// per integration step: a run over many steps makes exactly as many heap allocations as a run
// over a few (the output vector only).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include "fssim/compare/disturbance_wrenches.hpp"
#include "fssim/devices/device_config.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/malloc_counter.hpp"

namespace fssim::compare {
namespace {

long allocationsOfRun(dyn::DriftPropagator& p, const dyn::BasePose& pose0, double t_end) {
  const std::vector<double> times = {t_end};
  fssim::test::startCountingAllocations();
  const auto out = p.run(0.0, pose0, 0.0, dyn::Vec6::Zero(), times);
  const long n = fssim::test::stopCountingAllocations();
  EXPECT_EQ(out.size(), 1u);
  return n;
}

TEST(DisturbedDriftNoMalloc, StepsDoNotAllocate) {
  const Testbed tb =
      loadTestbed(std::string(FSSIM_SOURCE_DIR) + "/models/fss_marsman_nominal.yaml");
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  devices::DeviceConfig cfg;
  cfg.drag_time_constant = 30.0;
  cfg.tubing_damping = 0.01;
  cfg.tilt.angle = 1e-4;
  cfg.table = devices::TableField{"", {0.3, -0.2}, 2.0, {{1, 0, 3e-5}, {2, 0, 8e-5}, {1, 2, -4e-5}}};
  cfg.tube = {0.2, 0.1, {0.5, 1.0}, {-0.16, 0.0}};  // the field and tube run every step too
  const devices::DisturbanceModel dist(tb, cfg);
  const dyn::FunctionTrajectory traj(
      m.n, [](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        for (Eigen::Index i = 0; i < q.size(); ++i) {
          q[i] = 0.3 * std::sin((1.0 + 0.2 * i) * t);
          qd[i] = 0.3 * (1.0 + 0.2 * i) * std::cos((1.0 + 0.2 * i) * t);
        }
      });
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  DisturbanceWrenches w(dist, m);
  dyn::DriftPropagator p(m, traj, o, dyn::DriftTerms{{&w}, nullptr});
  const dyn::BasePose pose0 = dyn::planarPose(0, 0, 0, tb.base.com_height);
  const long few = allocationsOfRun(p, pose0, 0.01);
  const long steps_few = p.stats().accepted;
  const long many = allocationsOfRun(p, pose0, 3.0);
  EXPECT_GT(p.stats().accepted, 20 * steps_few);  // many more steps ...
  EXPECT_EQ(many, few);                           // ... no more allocations
  EXPECT_GE(few, 1);                              // the counting hook is live (the output vector)
}

}  // namespace
}  // namespace fssim::compare
