// Thruster allocation (fssim/control/thruster_allocation.hpp) on the standard eight-thruster
// layout of the actuated FSS: feasible wrenches are met within the allocator's tolerance with
// every thrust in [0, force] and no opposing pair firing; the authority along each axis is the
// closed-form figure of the layout; demands beyond it are reported saturated with the thrusters
// at their bound; a layout that cannot push one way is refused.

#include "fssim/control/thruster_allocation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::control {
namespace {

// Met demands: the weighted residual is within the allocator's tolerance of the demand's size.
constexpr double kMetTol = ThrusterAllocation::kTolerance;
// Thrust bounds are enforced by projection: exact.
constexpr double kBoundTol = 0.0;
// Authority figures from the iteration: within 1e-6 of one thruster's force.
constexpr double kAuthorityTol = 1e-6;

ThrusterSet shippedThrusters() {
  return loadTestbed(test::modelPath("fss_marsman_actuated.yaml")).base.actuators.thrusters;
}

void expectWithinBounds(const Eigen::VectorXd& u, const Eigen::VectorXd& hi) {
  for (Eigen::Index k = 0; k < u.size(); ++k) {
    EXPECT_GE(u[k], -kBoundTol) << k;
    EXPECT_LE(u[k], hi[k] + kBoundTol) << k;
  }
}

TEST(ThrusterAllocation, ColumnsAreForceAndMomentOfEachThruster) {
  const ThrusterSet ts = shippedThrusters();
  const ThrusterAllocation a(ts);
  ASSERT_EQ(a.count(), ts.count());
  for (int k = 0; k < ts.count(); ++k) {
    const Thruster& t = ts.units[static_cast<std::size_t>(k)];
    const Eigen::Vector3d n = t.position.cross(t.direction);  // moment arm of a unit thrust
    EXPECT_EQ(a.matrix()(0, k), t.direction.x()) << t.name;
    EXPECT_EQ(a.matrix()(1, k), t.direction.y()) << t.name;
    EXPECT_NEAR(a.matrix()(2, k), n.z(), 1e-16) << t.name;
  }
}

TEST(ThrusterAllocation, FeasibleWrenchesAreMetWithinBoundsWithoutOpposingPairs) {
  const ThrusterSet ts = shippedThrusters();
  ThrusterAllocation a(ts);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(ts.count(), ts.force);
  Eigen::VectorXd u(ts.count());
  // Wrenches well inside the authority (0.3 N per axis, 0.096 N m): singles and mixtures.
  const std::vector<Eigen::Vector3d> demands = {
      {0.1, 0.0, 0.0},  {-0.1, 0.0, 0.0},  {0.0, 0.2, 0.0},     {0.0, -0.05, 0.0},
      {0.0, 0.0, 0.04}, {0.0, 0.0, -0.03}, {0.08, -0.06, 0.02}, {-0.12, 0.1, -0.01}};
  for (const Eigen::Vector3d& w : demands) {
    EXPECT_TRUE(a.solve(w, u)) << w.transpose();
    expectWithinBounds(u, hi);
    const Eigen::Vector3d got = a.wrench(u);
    const Eigen::Vector3d r = got - w;
    // Weighted as the allocator weighs (torque over the mean moment arm of 0.16 m).
    const double scale = std::hypot(std::hypot(w.x(), w.y()), w.z() / 0.16) + ts.force;
    EXPECT_LT(std::hypot(std::hypot(r.x(), r.y()), r.z() / 0.16), kMetTol * scale)
        << w.transpose() << " got " << got.transpose();
  }
  // A pure +x force fires only thrusters pushing +x (the gas price: no opposing pair).
  a.solve(Eigen::Vector3d(0.1, 0.0, 0.0), u);
  double gas = 0.0;
  for (int k = 0; k < ts.count(); ++k) {
    gas += u[k];
    if (ts.units[static_cast<std::size_t>(k)].direction.x() < 0.5) {
      EXPECT_LT(u[k], 1e-4 * ts.force) << ts.units[static_cast<std::size_t>(k)].name;
    }
  }
  EXPECT_NEAR(gas, 0.1, 1e-3 * ts.force);  // the least total thrust for 0.1 N: 0.1 N
}

TEST(ThrusterAllocation, AuthorityIsTheLayoutsClosedFormFigure) {
  const ThrusterSet ts = shippedThrusters();
  ThrusterAllocation a(ts);
  // Standard layout: two thrusters along each of +-x, +-y; four with moment +h and four -h
  // (h the half side of the footprint, 0.16 m), so the pure torque is 4 h force.
  double n_px = 0, n_py = 0, torque = 0.0;
  for (const Thruster& t : ts.units) {
    if (t.direction.x() > 0.5) ++n_px;
    if (t.direction.y() > 0.5) ++n_py;
    const double m = t.position.cross(t.direction).z();
    if (m > 0.0) torque += m * ts.force;
  }
  EXPECT_NEAR(a.authority(0), n_px * ts.force, kAuthorityTol * ts.force);
  EXPECT_NEAR(a.authority(1), n_py * ts.force, kAuthorityTol * ts.force);
  EXPECT_NEAR(a.authority(2), torque, kAuthorityTol * ts.force);
  EXPECT_NEAR(torque, 4 * 0.16 * 0.15, 1e-15);
  EXPECT_TRUE(a.fullyControllable());
}

TEST(ThrusterAllocation, DemandsBeyondTheAuthorityAreSaturatedAtTheBounds) {
  const ThrusterSet ts = shippedThrusters();
  ThrusterAllocation a(ts);
  const Eigen::VectorXd hi = Eigen::VectorXd::Constant(ts.count(), ts.force);
  Eigen::VectorXd u(ts.count());
  EXPECT_FALSE(a.solve(Eigen::Vector3d(1.0, 0.0, 0.0), u));  // 1 N > 0.3 N
  expectWithinBounds(u, hi);
  EXPECT_NEAR(a.wrench(u).x(), a.authority(0), kAuthorityTol * ts.force);
  EXPECT_FALSE(a.solve(Eigen::Vector3d(0.0, 0.0, -0.5), u));  // 0.5 N m > 0.096 N m
  expectWithinBounds(u, hi);
  // Lower per-thruster bounds (what an earlier stage left) are honoured and limit the result.
  const Eigen::VectorXd half = Eigen::VectorXd::Constant(ts.count(), 0.5 * ts.force);
  EXPECT_FALSE(a.solve(Eigen::Vector3d(0.2, 0.0, 0.0), u, &half));  // 2 x 0.075 N < 0.2 N
  expectWithinBounds(u, half);
  EXPECT_NEAR(a.wrench(u).x(), ts.force, 1e-3 * ts.force);
  EXPECT_TRUE(a.solve(Eigen::Vector3d(0.1, 0.0, 0.0), u, &half));  // 0.1 N < 0.15 N
  expectWithinBounds(u, half);
}

TEST(ThrusterAllocation, ALayoutThatCannotPushOneWayIsNotFullyControllable) {
  ThrusterSet ts = shippedThrusters();
  // Remove every thruster pushing -x.
  std::erase_if(ts.units, [](const Thruster& t) { return t.direction.x() < -0.5; });
  ASSERT_EQ(ts.count(), 6);
  ThrusterAllocation a(ts);
  EXPECT_FALSE(a.fullyControllable());
  EXPECT_EQ(a.authority(0), 0.0);
}

}  // namespace
}  // namespace fssim::control
