// No heap allocation in evaluation: Eigen's EIGEN_RUNTIME_NO_MALLOC guard (for the Eigen code
// in this translation unit) plus a process-wide count of malloc calls, which also covers the
// library's own translation units (compiled without the guard, and with NDEBUG in Release).
#define EIGEN_RUNTIME_NO_MALLOC
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdlib>

#include "dynamics/dyn_test_util.hpp"
#include "support/malloc_counter.hpp"
#include "fssim/dynamics/forward_dynamics.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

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

}  // namespace
}  // namespace fssim::dyn
