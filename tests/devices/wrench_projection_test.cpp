// The backward-pass projection of body wrenches against MuJoCo's own J^T F (mj_applyFT, one
// Jacobian per body), and the body velocities read from cvel against mj_objectVelocity, on every
// shipped testbed (branches, two arms) under every bearing model (the free base makes the trees
// fully 3-D), at random states.

#include "fssim/devices/wrench_projection.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <limits>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim::devices {
namespace {

// Algebra on O(1) quantities through a few dozen operations: a few hundred machine epsilons.
constexpr double kAlgTol = 512 * std::numeric_limits<double>::epsilon();

struct Case {
  std::string testbed;
  BearingModel bearing;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.testbed
      << (c.bearing == BearingModel::Ideal     ? " ideal"
          : c.bearing == BearingModel::Contact ? " contact"
                                               : " free");
}

class WrenchProjection : public ::testing::TestWithParam<Case> {};

// Random configuration and velocity within the joint limits (free joint: a random unit quaternion).
void randomState(const mjModel* m, mjData* d, std::mt19937_64& gen) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int j = 0; j < m->njnt; ++j) {
    const int a = m->jnt_qposadr[j];
    switch (m->jnt_type[j]) {
      case mjJNT_FREE: {
        for (int k = 0; k < 3; ++k) d->qpos[a + k] = 0.3 * u(gen);
        Eigen::Quaterniond q(u(gen), u(gen), u(gen), u(gen));
        q.normalize();
        d->qpos[a + 3] = q.w();
        d->qpos[a + 4] = q.x();
        d->qpos[a + 5] = q.y();
        d->qpos[a + 6] = q.z();
        break;
      }
      case mjJNT_BALL: {
        Eigen::Quaterniond q(u(gen), u(gen), u(gen), u(gen));
        q.normalize();
        d->qpos[a] = q.w();
        d->qpos[a + 1] = q.x();
        d->qpos[a + 2] = q.y();
        d->qpos[a + 3] = q.z();
        break;
      }
      default:
        d->qpos[a] = 1.2 * u(gen);
    }
  }
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0.5 * u(gen);
}

TEST_P(WrenchProjection, EqualsJacobianTransposeAndMujocoVelocities) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath(GetParam().testbed));
  ModelOptions opt;
  opt.bearing = GetParam().bearing;
  const MjModelPtr m = buildMujocoModel(tb, opt);
  MjDataPtr d(mj_makeData(m.get()));
  std::mt19937_64 gen(20261214);
  std::uniform_real_distribution<double> u(-1.0, 1.0);

  // Every body but the world carries a wrench.
  std::vector<int> ids;
  for (int b = 1; b < m->nbody; ++b) ids.push_back(b);
  std::vector<Wrench> w(ids.size());
  std::vector<mjtNum> cfrc(6 * m->nbody), tau(m->nv), tau_ref(m->nv);

  for (int trial = 0; trial < 20; ++trial) {
    randomState(m.get(), d.get(), gen);
    mj_forward(m.get(), d.get());
    for (Wrench& wk : w)
      for (int k = 0; k < 6; ++k) wk[k] = u(gen);

    std::fill(tau.begin(), tau.end(), 0.0);
    addBodyWrenches(m.get(), d.get(), ids, w, cfrc, tau.data());
    // Reference: MuJoCo's mj_applyFT per body (force, torque, point = CoM).
    std::fill(tau_ref.begin(), tau_ref.end(), 0.0);
    for (std::size_t k = 0; k < ids.size(); ++k) {
      mjtNum f[3] = {w[k][3], w[k][4], w[k][5]}, n[3] = {w[k][0], w[k][1], w[k][2]};
      mj_applyFT(m.get(), d.get(), f, n, d->xipos + 3 * ids[k], ids[k], tau_ref.data());
    }
    for (int i = 0; i < m->nv; ++i) EXPECT_NEAR(tau[i], tau_ref[i], kAlgTol) << "dof " << i;

    for (int b : ids) {
      const BodyKinematics k = bodyKinematics(m.get(), d.get(), b);
      mjtNum v[6];  // at the CoM, world axes: [omega; v]
      mj_objectVelocity(m.get(), d.get(), mjOBJ_BODY, b, v, 0);
      EXPECT_LT((k.omega_I - Eigen::Vector3d(v[0], v[1], v[2])).norm(), kAlgTol) << b;
      EXPECT_LT((k.v_I_com - Eigen::Vector3d(v[3], v[4], v[5])).norm(), kAlgTol) << b;
    }
  }
  test::expectNoMujocoWarnings(d.get());
}

TEST_P(WrenchProjection, WrenchesOfBodiesNotListedAreNotApplied) {
  const Testbed tb = loadTestbed(test::modelPath(GetParam().testbed));
  ModelOptions opt;
  opt.bearing = GetParam().bearing;
  const MjModelPtr m = buildMujocoModel(tb, opt);
  MjDataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());
  // A pure moment about z on the last body only: its own joint and the base yaw feel it.
  const int last = m->nbody - 1;
  const std::vector<int> ids{last};
  const std::vector<Wrench> w{(Wrench() << 0, 0, 1, 0, 0, 0).finished()};
  std::vector<mjtNum> cfrc(6 * m->nbody), tau(m->nv, 0.0), tau_ref(m->nv, 0.0);
  addBodyWrenches(m.get(), d.get(), ids, w, cfrc, tau.data());
  const mjtNum f[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  mj_applyFT(m.get(), d.get(), f, n, d->xipos + 3 * last, last, tau_ref.data());
  for (int i = 0; i < m->nv; ++i) EXPECT_NEAR(tau[i], tau_ref[i], kAlgTol) << "dof " << i;
  // Joints that are not ancestors of the last body get nothing.
  for (int i = 0; i < m->nv; ++i) {
    bool ancestor = false;
    for (int b = last; b > 0; b = m->body_parentid[b]) ancestor |= m->dof_bodyid[i] == b;
    if (!ancestor) {
      EXPECT_EQ(tau[i], 0.0) << "dof " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, WrenchProjection,
                         ::testing::Values(Case{"fss_marsman_nominal.yaml", BearingModel::Ideal},
                                           Case{"fss_marsman_nominal.yaml", BearingModel::Contact},
                                           Case{"fss_marsman_branching.yaml", BearingModel::Free},
                                           Case{"fss_marsman_two_arm.yaml", BearingModel::Free},
                                           Case{"fss_marsman_two_arm.yaml", BearingModel::Ideal}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           std::string name = i.param.testbed.substr(0, i.param.testbed.find('.'));
                           name += i.param.bearing == BearingModel::Ideal     ? "_ideal"
                                   : i.param.bearing == BearingModel::Contact ? "_contact"
                                                                              : "_free";
                           return name;
                         });

}  // namespace
}  // namespace fssim::devices
