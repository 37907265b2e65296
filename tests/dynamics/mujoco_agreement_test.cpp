// Agreement with MuJoCo on the generated models: mass matrix (mj_fullM), bias forces
// (qfrc_bias) and forward dynamics under joint forces and body wrenches (qacc), after mapping
// coordinates with fssim/dynamics/mujoco_map.hpp; on the shipped testbeds and on random trees.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <string>
#include <vector>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/forward_dynamics.hpp"
#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/dynamics/mujoco_map.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/test_model.hpp"

namespace fssim::dyn {
namespace {

// Two independent O(N^2) recursions in double precision on O(1)-O(10) numbers; MJCF numbers
// are printed with shortest round-trip formatting, so nothing is lost in the file.
constexpr double kAgreeTol = 1e-10;

void checkAgreement(const Testbed& tb, BearingModel bearing, unsigned seed) {
  test::MujocoWarningGuard guard;
  ModelOptions opt;
  opt.bearing = bearing;
  const test::TestModel mj = test::compile(tb, opt);
  MjDataPtr d(mj_makeData(mj.get()));
  const Model m(tb, gravityFor(tb, bearing));
  Workspace ws(m);
  const ModelIndex& ix = mj.cm->index();
  std::mt19937 g(seed);
  const int nv = mj->nv;
  for (int trial = 0; trial < 3; ++trial) {
    const auto s = test::randomState(g, m, bearing == BearingModel::Ideal);
    mj_resetData(mj.get(), d.get());
    stateToMujoco(ix, s.pose, s.qm, s.t0, s.qmdot, d.get(), 0.0);
    // Joint forces and wrenches on every body.
    Eigen::VectorXd tau_mj(nv);
    for (int k = 0; k < nv; ++k) tau_mj[k] = test::uniform(g, -3, 3);
    Wrenches w = Wrenches::Zero(6, m.n + 1);
    for (int b = 0; b <= m.n; ++b)
      for (int k = 0; k < 6; ++k) w(k, b) = test::uniform(g, -2, 2);
    for (int k = 0; k < nv; ++k) d->qfrc_applied[k] = tau_mj[k];
    wrenchesToMujoco(ix, w, d.get());
    mj_forward(mj.get(), d.get());
    test::expectNoMujocoWarnings(d.get());

    // The state reads back unchanged.
    BasePose pose;
    Eigen::VectorXd qm(m.n), qmdot(m.n);
    Vec6 t0;
    stateFromMujoco(ix, d.get(), pose, qm, t0, qmdot);
    ASSERT_LT((pose.R_IB - s.pose.R_IB).norm(), 1e-14);
    ASSERT_LT((pose.p_I_B - s.pose.p_I_B).norm(), 1e-14);
    ASSERT_LT((t0 - s.t0).norm(), 1e-14);

    forwardKinematics(m, pose, qm, ws);
    twists(m, t0, qmdot, ws);
    massMatrix(m, ws);
    Eigen::VectorXd c(m.nv);
    biasForces(m, ws, nullptr, c);

    Eigen::MatrixXd M_ref(nv, nv);
    std::vector<mjtNum> dense(static_cast<std::size_t>(nv * nv));
    mj_fullM(mj.get(), dense.data(), d->qM);
    for (int r = 0; r < nv; ++r)
      for (int k = 0; k < nv; ++k) M_ref(r, k) = dense[static_cast<std::size_t>(r * nv + k)];
    const Eigen::VectorXd c_ref = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, nv);
    const Eigen::VectorXd qacc_ref = Eigen::Map<const Eigen::VectorXd>(d->qacc, nv);

    const Eigen::MatrixXd M = massMatrixToMujoco(ix, m, pose.R_IB, ws.H);
    const Eigen::VectorXd c_mj = forceToMujoco(ix, m, pose.R_IB, c);
    EXPECT_LT(test::relDiff(M, M_ref), kAgreeTol) << tb.name << " " << toString(bearing);
    EXPECT_LT(test::relDiff(c_mj, c_ref), kAgreeTol) << tb.name << " " << toString(bearing);

    // Forward dynamics with the same forces: our tau = A qfrc_applied (A^T A = 1, so the
    // MuJoCo generalized force A^T tau reproduces qfrc_applied; for the planar base the
    // out-of-plane parts are carried by the slide/hinge constraint and drop out).
    // Contact: pads may touch the table at random states and contact forces enter qacc, so
    // only M and the bias (gravity on a free joint) are compared there.
    if (bearing == BearingModel::Contact) continue;
    Eigen::MatrixXd A(m.nv, nv);
    velocityMap(ix, m, pose.R_IB, A);
    Eigen::VectorXd udot(m.nv), qacc(nv);
    if (bearing == BearingModel::Ideal) {
      // Planar: solve the reduced system A^T (H A qacc + c - J^T w) = qfrc_applied.
      Eigen::VectorXd cw(m.nv);
      biasForces(m, ws, &w, cw);
      const Eigen::MatrixXd Mr = A.transpose() * ws.H * A;
      qacc = Mr.llt().solve(tau_mj - A.transpose() * cw);
    } else {
      const Eigen::VectorXd tau = A * tau_mj;
      forwardDynamics(m, ws, tau, &w, udot);
      qacc = accelerationToMujoco(ix, m, pose.R_IB, udot);
    }
    EXPECT_LT(test::relDiff(qacc, qacc_ref), kAgreeTol) << tb.name << " " << toString(bearing);
  }
}

TEST(MujocoAgreement, ShippedTestbeds) {
  const auto names = test::shippedTestbeds();
  ASSERT_GE(names.size(), 4u);
  unsigned seed = 1;
  for (const std::string& name : names) {
    const Testbed tb = loadTestbed(test::testbedPath(name));
    // A reaction wheel is one more MuJoCo dof than the arm model's map: the actuated testbed's
    // agreement is tests/dynamics/actuated_drift_test.cpp (thrusters and wheel, to 1e-13 m).
    if (tb.base.actuators.wheel.fitted) continue;
    for (BearingModel b : {BearingModel::Ideal, BearingModel::Free, BearingModel::Contact}) {
      SCOPED_TRACE(name + " " + toString(b));
      checkAgreement(tb, b, seed++);
    }
  }
}

TEST(MujocoAgreement, RandomTreesWith3dAxesBranchesAndPrismaticJoints) {
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Testbed tb = test::randomTestbed(seed, 8);
    int prismatic = 0, mid_branch = 0;
    for (const Link& L : tb.links) {
      prismatic += L.joint == JointType::Prismatic;
      mid_branch += L.children.size() > 1;
    }
    SCOPED_TRACE(tb.name + " prismatic " + std::to_string(prismatic) + " branch points " +
                 std::to_string(mid_branch));
    checkAgreement(tb, BearingModel::Free, 100 + seed);
    checkAgreement(tb, BearingModel::Ideal, 200 + seed);
  }
}

TEST(MujocoAgreement, GeneratedModelKeepsFullInertiasExactly) {
  // A full (non-diagonal) inertia must reach MuJoCo to round-off: the 1e-10 agreement above
  // depends on it (MuJoCo 2.2's own fullinertia decomposition is good to only ~1e-7).
  constexpr double kInertiaTol = 1e-14;  // relative
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Testbed tb = test::randomTestbed(seed, 8);
    ModelOptions opt;
    opt.bearing = BearingModel::Free;
    const MjModelPtr mj = buildMujocoModel(tb, opt);
    for (const Link& L : tb.links) {
      const int b = mj_name2id(mj.get(), mjOBJ_BODY, L.name.c_str());
      ASSERT_GE(b, 0);
      const mjtNum* q = mj->body_iquat + 4 * b;
      const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
      const Eigen::Vector3d d(mj->body_inertia[3 * b], mj->body_inertia[3 * b + 1],
                              mj->body_inertia[3 * b + 2]);
      const Eigen::Matrix3d I = R * d.asDiagonal() * R.transpose();
      EXPECT_LT((I - L.inertia).norm(), kInertiaTol * L.inertia.norm()) << L.name;
    }
  }
}

TEST(MujocoAgreement, RandomTreesCoverBranchesAndPrismaticJoints) {
  // The random set above must actually contain what it claims to test.
  int prismatic = 0, branch_points = 0, non_serial = 0;
  for (unsigned seed = 1; seed <= 6; ++seed) {
    const Testbed tb = test::randomTestbed(seed, 8);
    for (std::size_t i = 0; i < tb.links.size(); ++i) {
      const Link& L = tb.links[i];
      prismatic += L.joint == JointType::Prismatic;
      branch_points += L.children.size() > 1;
      non_serial += L.parent >= 0 && L.parent != static_cast<int>(i) - 1;
    }
  }
  EXPECT_GT(prismatic, 3);
  EXPECT_GT(branch_points, 3);
  EXPECT_GT(non_serial, 3);
}

}  // namespace
}  // namespace fssim::dyn
