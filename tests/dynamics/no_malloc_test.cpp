// No heap allocation in evaluation: Eigen's EIGEN_RUNTIME_NO_MALLOC guard (for the Eigen code
// in this translation unit) plus a process-wide count of malloc calls, which also covers the
// library's own translation units (compiled without the guard, and with NDEBUG in Release).
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/forward_dynamics.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "support/malloc_counter.hpp"

namespace fssim::dyn {
namespace {

class NoMalloc {
 public:
  NoMalloc() {
    Eigen::internal::set_is_malloc_allowed(false);
    fssim::test::startCountingAllocations();
  }
  ~NoMalloc() {
    fssim::test::stopCountingAllocations();
    Eigen::internal::set_is_malloc_allowed(true);
  }
  long count() const { return fssim::test::allocationsSoFar(); }
};

TEST(NoMalloc, CountingHookSeesAllocations) {
  // The hook must be live, or the test below could not fail.
  long n = 0;
  {
    NoMalloc guard;
    void* volatile p = std::malloc(64);
    n = guard.count();
    std::free(p);
  }
  EXPECT_GE(n, 1);
}

TEST(NoMalloc, EvaluationDoesNotAllocate) {
  const Testbed tb = test::randomTestbed(3, 8);
  const Model m(tb, Eigen::Vector3d(0, 0, -9.81));
  Workspace ws(m);
  std::mt19937 g(3);
  const auto s = test::randomState(g, m, false);
  Eigen::VectorXd tau(m.nv), udot(m.nv), c(m.nv);
  Eigen::MatrixXd J(6, m.nv), Js(6, m.n);
  Wrenches w = Wrenches::Zero(6, m.n + 1);
  w(3, 2) = 1.0;
  Vec6 h, t0;
  long count = -1;
  {
    NoMalloc guard;
    forwardKinematics(m, s.pose, s.qm, ws);
    twists(m, s.t0, s.qmdot, ws);
    massMatrix(m, ws);
    biasForces(m, ws, &w, c);
    coriolisMatrix(m, ws);
    inverseDynamics(m, ws, s.t0dot, s.qmddot, &w, tau);
    forwardDynamics(m, ws, tau, &w, udot);
    pointJacobian(m, ws, 4, Eigen::Vector3d(0.1, 0, 0), J);
    generalizedJacobian(m, ws, 4, Eigen::Vector3d(0.1, 0, 0), Js);
    h = momentumAbout(m, ws, Eigen::Vector3d::Zero());
    t0 = baseTwistFromMomentum(ws, s.qmdot, h);
    count = guard.count();
  }
  EXPECT_EQ(count, 0);
  // The calls did real work.
  EXPECT_LT((t0 - baseTwistFromMomentum(ws, s.qmdot, h)).norm(), 1e-12);
  EXPECT_GT(ws.H.norm(), 0.0);
}

// A constant wrench on every body (the propagator's wrench term, without any other library).
class ConstantWrenches final : public ExternalWrenches {
 public:
  void wrenches(double, const Workspace& ws, std::span<Vec6> w) override {
    for (std::size_t b = 0; b < w.size(); ++b)
      w[b] << 0.0, 0.0, 0.01, 0.1 * ws.body[b].v.x(), 0.02, 0.0;
  }
};

TEST(NoMalloc, DriftPropagatorStepsDoNotAllocate) {
  // start() and advance() over many integration steps, with and without the optional terms,
  // planar and 6-DOF: no allocation at all (run() allocates its output vector only).
  const Testbed tb = test::randomTestbed(5, 6);
  const Model m(tb, Eigen::Vector3d(0, 0, -9.81));
  const FunctionTrajectory traj(
      m.n, [](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        for (Eigen::Index i = 0; i < q.size(); ++i) {
          const double w = 1.0 + 0.2 * static_cast<double>(i);
          q[i] = 0.3 * std::sin(w * t);
          qd[i] = 0.3 * w * std::cos(w * t);
        }
      });
  ConstantWrenches wrench;
  const BaseWheel wheel([](double t) { return 0.01 * t; });
  for (const BaseDof dof : {BaseDof::Planar, BaseDof::Full}) {
    for (const bool terms : {false, true}) {
      DriftOptions opt;
      opt.dof = dof;
      DriftPropagator prop(m, traj, opt, terms ? DriftTerms{{&wrench}, &wheel} : DriftTerms{});
      const BasePose pose0 = planarPose(0.1, 0.2, 0.3, tb.base.com_height);
      DriftSample s;
      long count = -1;
      {
        NoMalloc guard;
        prop.start(0.0, pose0, 0.3, Vec6::Zero());
        s = prop.advance(1.0);
        s = prop.advance(3.0);
        count = guard.count();
      }
      EXPECT_EQ(count, 0) << (terms ? "with terms" : "conserved");
      EXPECT_GT(prop.stats().accepted, 20);                  // many steps were taken
      EXPECT_GT((s.pose.p_I_B - pose0.p_I_B).norm(), 1e-4);  // and the base moved
    }
  }
}

}  // namespace
}  // namespace fssim::dyn
