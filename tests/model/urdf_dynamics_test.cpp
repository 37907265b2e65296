// URDF export vs the analytic model: the mass matrix of the model MuJoCo's own URDF loader
// compiles from the exported file equals fssim's H (fssim/dynamics) mapped to MuJoCo's
// coordinates, for every base form, on every shipped testbed and on random trees (3-D axes,
// mid-arm branches, prismatic joints, full inertias). URDF has no rotor inertia, so the analytic
// model is built from the same testbed with the armature set to zero, and the MJCF model (which
// has it) differs from the URDF one by exactly diag(armature) on the joint dofs.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/dynamics/mujoco_map.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/urdf.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

// Two independent O(N^2) computations in double precision on O(1)-O(10) numbers; the URDF holds
// shortest round-trip numbers, and full inertias in their principal axes, so nothing is lost in
// the file (issue 20).
constexpr double kAgreeTol = 1e-10;
constexpr int kStatesPerModel = 3;

const UrdfBase kBases[] = {UrdfBase::Root, UrdfBase::Fixed, UrdfBase::Floating, UrdfBase::Planar};

Testbed withoutArmature(Testbed tb) {
  for (Link& L : tb.links) L.armature = 0.0;
  return tb;
}

int jointDof(const mjModel* mj, const std::string& name) {
  const int j = mj_name2id(mj, mjOBJ_JOINT, name.c_str());
  EXPECT_GE(j, 0) << name;
  return j < 0 ? -1 : mj->jnt_dofadr[j];
}

// Where our coordinates sit in the MuJoCo model of a planar URDF: MuJoCo turns the planar joint
// `base_planar` into slide _TX, slide _TY, hinge _RZ (x, y, yaw in I, as the MJCF's base_x,
// base_y, base_yaw), the link joints keep the links' names.
ModelIndex planarIndex(const mjModel* mj, const dyn::Model& m) {
  ModelIndex ix;
  ix.nv = mj->nv;
  ix.base_body = mj_name2id(mj, mjOBJ_BODY, "base");
  EXPECT_GE(ix.base_body, 0);
  for (int k = 0; k < 3; ++k) ix.base_pos0[k] = mj->body_pos[3 * ix.base_body + k];
  const int tx = mj_name2id(mj, mjOBJ_JOINT, "base_planar_TX");
  EXPECT_EQ(mj_name2id(mj, mjOBJ_JOINT, "base_planar_TY"), tx + 1);
  EXPECT_EQ(mj_name2id(mj, mjOBJ_JOINT, "base_planar_RZ"), tx + 2);
  EXPECT_EQ(mj->jnt_type[tx + 2], mjJNT_HINGE);
  ix.base_qpos = mj->jnt_qposadr[tx];
  ix.base_dof = mj->jnt_dofadr[tx];
  for (const dyn::LinkModel& L : m.links) {
    const int j = mj_name2id(mj, mjOBJ_JOINT, L.name.c_str());
    ix.link_qpos.push_back(mj->jnt_qposadr[j]);
    ix.link_dof.push_back(mj->jnt_dofadr[j]);
    ix.link_body.push_back(mj_name2id(mj, mjOBJ_BODY, L.name.c_str()));
  }
  return ix;
}

Eigen::MatrixXd fullM(const mjModel* mj, const mjData* d) {
  std::vector<mjtNum> dense(static_cast<std::size_t>(mj->nv * mj->nv));
  mj_fullM(mj, dense.data(), d->qM);
  return Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      dense.data(), mj->nv, mj->nv);
}

// MuJoCo's model of the URDF export of `tb`, and the analytic model of `tb` without armature.
struct ModelPair {
  ModelPair(const Testbed& tb, UrdfBase base)
      : mj(compileUrdf(generateUrdf(tb, UrdfOptions{base}))),
        d(mj_makeData(mj.get())),
        m(withoutArmature(tb), Eigen::Vector3d::Zero()),
        ws(m) {}
  MjModelPtr mj;
  MjDataPtr d;
  const dyn::Model m;
  dyn::Workspace ws;
};

// Floating and planar bases: M_mj = A^T H A at random states written through our map.
// Both return the largest relative difference seen.
double checkMovingBase(const Testbed& tb, UrdfBase base, unsigned seed) {
  test::MujocoWarningGuard guard;
  ModelPair p(tb, base);
  const auto& [mj, d, m, ws] = std::tie(p.mj, p.d, p.m, p.ws);
  const bool planar = base == UrdfBase::Planar;
  const ModelIndex ix = planar ? planarIndex(mj.get(), m) : jointIndex(tb, mj.get());
  EXPECT_EQ(ix.free_base, !planar);
  double worst = 0.0;
  std::mt19937 g(seed);
  for (int trial = 0; trial < kStatesPerModel; ++trial) {
    const auto s = test::randomState(g, m, planar);
    mj_resetData(mj.get(), d.get());
    dyn::stateToMujoco(ix, s.pose, s.qm, s.t0, s.qmdot, d.get());
    mj_forward(mj.get(), d.get());
    test::expectNoMujocoWarnings(d.get());
    dyn::forwardKinematics(m, s.pose, s.qm, ws);
    dyn::massMatrix(m, ws);
    const Eigen::MatrixXd M = dyn::massMatrixToMujoco(ix, m, s.pose.R_IB, ws.H);
    const double diff = test::relDiff(M, fullM(mj.get(), d.get()));
    EXPECT_LT(diff, kAgreeTol) << tb.name << " " << toString(base) << " state " << trial;
    worst = std::max(worst, diff);
  }
  return worst;
}

// Root and fixed bases: MuJoCo welds the base to its world, so its mass matrix is the joint
// block Hm (which does not depend on the base pose).
double checkFixedBase(const Testbed& tb, UrdfBase base, unsigned seed) {
  test::MujocoWarningGuard guard;
  ModelPair p(tb, base);
  const auto& [mj, d, m, ws] = std::tie(p.mj, p.d, p.m, p.ws);
  if (mj->nv != m.n) {
    ADD_FAILURE() << "MuJoCo has " << mj->nv << " dofs, the joints " << m.n;
    return 1.0;
  }
  double worst = 0.0;
  std::vector<int> dof;
  for (const dyn::LinkModel& L : m.links) dof.push_back(jointDof(mj.get(), L.name));
  std::mt19937 g(seed);
  for (int trial = 0; trial < kStatesPerModel; ++trial) {
    const auto s = test::randomState(g, m, false);
    mj_resetData(mj.get(), d.get());
    for (int i = 0; i < m.n; ++i)
      d->qpos[mj->jnt_qposadr[mj->dof_jntid[dof[static_cast<std::size_t>(i)]]]] = s.qm[i];
    mj_forward(mj.get(), d.get());
    test::expectNoMujocoWarnings(d.get());
    dyn::forwardKinematics(m, s.pose, s.qm, ws);
    dyn::massMatrix(m, ws);
    const Eigen::MatrixXd M_ref = fullM(mj.get(), d.get());
    Eigen::MatrixXd M(m.n, m.n);
    for (int r = 0; r < m.n; ++r)
      for (int c = 0; c < m.n; ++c)
        M(dof[static_cast<std::size_t>(r)], dof[static_cast<std::size_t>(c)]) = dyn::Hm(ws)(r, c);
    const double diff = test::relDiff(M, M_ref);
    EXPECT_LT(diff, kAgreeTol) << tb.name << " " << toString(base);
    worst = std::max(worst, diff);
  }
  return worst;
}

double checkEveryBase(const Testbed& tb, unsigned seed) {
  double worst = 0.0;
  for (UrdfBase b : kBases) {
    SCOPED_TRACE(tb.name + " base " + toString(b));
    const bool moving = b == UrdfBase::Floating || b == UrdfBase::Planar;
    worst = std::max(worst, moving ? checkMovingBase(tb, b, seed) : checkFixedBase(tb, b, seed));
    seed += 1000;
  }
  return worst;
}

TEST(UrdfDynamics, ShippedTestbedsMassMatrixEqualsAnalyticH) {
  const auto names = test::shippedTestbeds();
  ASSERT_GE(names.size(), 4u);
  unsigned seed = 1;
  double worst = 0.0;
  for (const std::string& name : names)
    worst = std::max(worst, checkEveryBase(loadTestbed(test::testbedPath(name)), seed++));
  std::printf("[URDF vs analytic H] shipped testbeds, 4 bases x %d states: max rel. diff %.3g\n",
              kStatesPerModel, worst);
}

TEST(UrdfDynamics, RandomTreesMassMatrixEqualsAnalyticH) {
  double worst = 0.0;
  for (unsigned seed = 1; seed <= 6; ++seed)
    worst = std::max(worst, checkEveryBase(test::randomTestbed(seed, 8), 50 + seed));
  std::printf("[URDF vs analytic H] 6 random trees, 4 bases x %d states: max rel. diff %.3g\n",
              kStatesPerModel, worst);
}

TEST(UrdfDynamics, MjcfModelAddsExactlyTheArmatureThatUrdfCannotHold) {
  // Same testbed, same free-base state: MJCF (with armature) - URDF = diag(armature) on the
  // joint dofs, zero elsewhere.
  test::MujocoWarningGuard guard;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    const Testbed tb = test::randomTestbed(seed, 8);
    ModelOptions mo;
    mo.bearing = BearingModel::Free;
    UrdfOptions uo;
    uo.base = UrdfBase::Floating;
    const MjModelPtr mj_x = buildMujocoModel(tb, mo);
    const MjModelPtr mj_u = compileUrdf(generateUrdf(tb, uo));
    ASSERT_EQ(mj_x->nv, mj_u->nv);
    MjDataPtr dx(mj_makeData(mj_x.get())), du(mj_makeData(mj_u.get()));
    const dyn::Model m(tb, Eigen::Vector3d::Zero());
    const ModelIndex ix = buildModelIndex(tb, mj_x.get());
    const ModelIndex iu = jointIndex(tb, mj_u.get());
    std::mt19937 g(seed);
    const auto s = test::randomState(g, m, false);
    dyn::stateToMujoco(ix, s.pose, s.qm, s.t0, s.qmdot, dx.get());
    dyn::stateToMujoco(iu, s.pose, s.qm, s.t0, s.qmdot, du.get());
    mj_forward(mj_x.get(), dx.get());
    mj_forward(mj_u.get(), du.get());
    Eigen::MatrixXd expected = Eigen::MatrixXd::Zero(mj_x->nv, mj_x->nv);
    for (int i = 0; i < m.n; ++i)
      expected(iu.link_dof[static_cast<std::size_t>(i)],
               iu.link_dof[static_cast<std::size_t>(i)]) =
          tb.links[static_cast<std::size_t>(i)].armature;
    ASSERT_EQ(ix.link_dof, iu.link_dof);
    const Eigen::MatrixXd diff = fullM(mj_x.get(), dx.get()) - fullM(mj_u.get(), du.get());
    EXPECT_LT((diff - expected).cwiseAbs().maxCoeff(), kAgreeTol) << tb.name;
    EXPECT_GT(expected.maxCoeff(), 0.0) << "the random trees must have armature";
  }
}

}  // namespace
}  // namespace fssim
