// MJCF generator: every shipped testbed compiles and steps without warnings in every bearing
// model; masses, CoM and inertias in the compiled mjModel equal the YAML values; the tree
// structure matches; the ideal and contact bearing models agree on the base motion.
#include "fssim/model/mjcf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "model/bad_testbeds.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kPropTol = 1e-12;  // compiled mass properties vs YAML (issue 2)

const char* const kTestbeds[] = {"fss_marsman_nominal.yaml", "fss_marsman_calibrated.yaml",
                                 "fss_marsman_two_arm.yaml", "fss_marsman_branching.yaml"};
const BearingModel kBearings[] = {BearingModel::Ideal, BearingModel::Contact, BearingModel::Free};

Testbed load(const std::string& f) { return loadTestbed(test::modelPath(f)); }

// World pose of every link frame at q = 0 from the testbed alone (base at rest at the origin).
std::vector<Transform> zeroFrames(const Testbed& tb) {
  std::vector<Transform> T_IL(tb.links.size());
  Transform T_IB;
  T_IB.p = Eigen::Vector3d(0, 0, tb.base.com_height);
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    const Link& L = tb.links[i];
    const Transform& P = L.parent < 0 ? T_IB : T_IL[L.parent];
    Transform J;
    J.R = P.R * L.T_parent_joint.R;
    J.p = P.p + P.R * L.T_parent_joint.p;
    if (L.joint == JointType::Revolute) {
      J.R = J.R * Eigen::AngleAxisd(L.offset, L.axis).toRotationMatrix();
    } else {
      J.p += J.R * L.axis * L.offset;
    }
    T_IL[i] = J;
  }
  return T_IL;
}

class EveryTestbed : public ::testing::TestWithParam<std::tuple<const char*, BearingModel>> {};

TEST_P(EveryTestbed, CompilesAndStepsWithoutWarnings) {
  test::MujocoWarningGuard guard;
  const auto [file, bearing] = GetParam();
  const Testbed tb = load(file);
  ModelOptions opt;
  opt.bearing = bearing;
  MjModelPtr m = buildMujocoModel(tb, opt);
  MjDataPtr d(mj_makeData(m.get()));
  for (int k = 0; k < 500; ++k) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 0.5 * std::sin(0.01 * k + a);
    mj_step(m.get(), d.get());
  }
  test::expectNoMujocoWarnings(d.get());
  for (int i = 0; i < m->nq; ++i) EXPECT_TRUE(std::isfinite(d->qpos[i]));
}

TEST_P(EveryTestbed, MassPropertiesAndTreeMatchTheYaml) {
  test::MujocoWarningGuard guard;
  const auto [file, bearing] = GetParam();
  const Testbed tb = load(file);
  ModelOptions opt;
  opt.bearing = bearing;
  MjModelPtr m = buildMujocoModel(tb, opt);
  MjDataPtr d(mj_makeData(m.get()));
  mj_forward(m.get(), d.get());

  // Structure: world, base, then one body per link in the testbed's order.
  ASSERT_EQ(m->nbody, 2 + tb.numJoints());
  const int base_dofs = bearing == BearingModel::Ideal ? 3 : 6;
  EXPECT_EQ(m->nv, base_dofs + tb.numJoints());
  EXPECT_EQ(m->nu, tb.numJoints());
  EXPECT_EQ(mj_name2id(m.get(), mjOBJ_BODY, "base"), 1);
  for (int i = 0; i < tb.numJoints(); ++i) {
    const Link& L = tb.links[i];
    const int b = mj_name2id(m.get(), mjOBJ_BODY, L.name.c_str());
    ASSERT_EQ(b, i + 2) << L.name;
    EXPECT_EQ(m->body_parentid[b], L.parent < 0 ? 1 : L.parent + 2) << L.name;
    const int j = mj_name2id(m.get(), mjOBJ_JOINT, L.name.c_str());
    EXPECT_EQ(m->jnt_bodyid[j], b);
    EXPECT_EQ(m->jnt_dofadr[j], base_dofs + i);
    EXPECT_EQ(m->jnt_type[j], L.joint == JointType::Revolute ? mjJNT_HINGE : mjJNT_SLIDE);
    EXPECT_NEAR(m->dof_armature[m->jnt_dofadr[j]], L.armature, kPropTol);
    if (L.isLeaf()) {
      EXPECT_GE(mj_name2id(m.get(), mjOBJ_SITE, (L.name + "_ee").c_str()), 0);
    }
  }

  // Mass, inertia about the CoM in the body frame, CoM position.
  auto bodyInertia = [&](int b) {
    const Eigen::Quaterniond q(m->body_iquat[4 * b], m->body_iquat[4 * b + 1],
                               m->body_iquat[4 * b + 2], m->body_iquat[4 * b + 3]);
    const Eigen::Matrix3d R = q.toRotationMatrix();
    const Eigen::Vector3d I(m->body_inertia[3 * b], m->body_inertia[3 * b + 1],
                            m->body_inertia[3 * b + 2]);
    return Eigen::Matrix3d(R * I.asDiagonal() * R.transpose());
  };
  EXPECT_NEAR(m->body_mass[1], tb.base.mass, kPropTol);
  EXPECT_LT((bodyInertia(1) - tb.base.inertia).cwiseAbs().maxCoeff(), kPropTol);
  for (int i = 0; i < tb.numJoints(); ++i) {
    const Link& L = tb.links[i];
    EXPECT_NEAR(m->body_mass[i + 2], L.mass, kPropTol) << L.name;
    EXPECT_LT((bodyInertia(i + 2) - L.inertia).cwiseAbs().maxCoeff(), kPropTol) << L.name;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(m->body_ipos[3 * (i + 2) + k], L.com[k], kPropTol);
  }
  EXPECT_NEAR(mj_getTotalmass(m.get()), tb.totalMass(), kPropTol);

  // System CoM at q = 0: MuJoCo's subtree CoM of the base vs the testbed's own kinematics.
  const auto T_IL = zeroFrames(tb);
  Eigen::Vector3d c = tb.base.mass * Eigen::Vector3d(0, 0, tb.base.com_height);
  for (int i = 0; i < tb.numJoints(); ++i)
    c += tb.links[i].mass * (T_IL[i].p + T_IL[i].R * tb.links[i].com);
  c /= tb.totalMass();
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(d->subtree_com[3 + k], c[k], kPropTol);
  // Link frames: MuJoCo's body poses at q = 0 equal the testbed's.
  for (int i = 0; i < tb.numJoints(); ++i) {
    const int b = i + 2;
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(d->xpos[3 * b + k], T_IL[i].p[k], kPropTol);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(d->xmat[9 * b + 3 * r + k], T_IL[i].R(r, k), kPropTol);
  }
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryTestbed,
                         ::testing::Combine(::testing::ValuesIn(kTestbeds),
                                            ::testing::ValuesIn(kBearings)),
                         [](const auto& info) {
                           std::string n = std::get<0>(info.param);
                           n = n.substr(0, n.find('.'));
                           return n + "_" + toString(std::get<1>(info.param));
                         });

TEST(Mjcf, GenerationIsDeterministicAndCommittedModelsAreCurrent) {
  for (const char* f : kTestbeds) {
    const Testbed tb = load(f);
    const std::string a = generateMjcf(tb, {});
    EXPECT_EQ(a, generateMjcf(load(f), {}));
    std::string xml = std::string(f);
    xml = xml.substr(0, xml.size() - 5) + ".xml";
    EXPECT_EQ(a, test::readText(test::modelPath(xml)))
        << "models/" << xml << " is stale: regenerate with fssim model models/" << f
        << " -o models/" << xml;
  }
}

TEST(Mjcf, GeneratedFilesLoadInMujocosOwnTools) {
  // mujoco-compile (from libmujoco-samples) loads the file from disk exactly as
  // mujoco-simulate does and prints any compiler warning.
  test::TempDir dir("compile");
  for (const char* f : kTestbeds) {
    for (BearingModel b : kBearings) {
      ModelOptions opt;
      opt.bearing = b;
      const std::string stem = std::string(f) + "_" + toString(b);
      const auto xml = dir / (stem + ".xml");
      test::writeText(xml, generateMjcf(load(f), opt));
      const std::string cmd = "mujoco-compile '" + xml.string() + "' '" +
                              (dir / (stem + ".mjb")).string() + "' 2>&1 < /dev/null";
      FILE* p = popen(cmd.c_str(), "r");
      ASSERT_NE(p, nullptr);
      std::string out;
      char buf[512];
      while (fgets(buf, sizeof buf, p)) out += buf;
      EXPECT_EQ(pclose(p), 0) << f << " " << toString(b) << ": " << out;
      EXPECT_EQ(out.find("arning"), std::string::npos) << f << " " << toString(b) << ": " << out;
      EXPECT_NE(out.find("Done"), std::string::npos) << out;
    }
  }
}

TEST(Mjcf, ContactModelRefusesPadsOffTheTable) {
  Testbed tb = load("fss_marsman_nominal.yaml");
  tb.links[2].pad.position.z() += 0.01;
  ModelOptions opt;
  opt.bearing = BearingModel::Contact;
  // Bad input (CLI exit 2), naming the testbed file and the key the pad came from: the type's
  // pad entry, line 41 of the nominal file.
  try {
    generateMjcf(tb, opt);
    FAIL() << "a pad 1 cm above the table was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), tb.source);
    EXPECT_EQ(e.key(), "link_types.marsman.pad");
    EXPECT_EQ(e.line(), 41);
    EXPECT_THAT(e.what(), ::testing::HasSubstr("pad of link C is 0.01"));
  }
  opt.bearing = BearingModel::Ideal;  // pads are only visual there
  EXPECT_NO_THROW(generateMjcf(tb, opt));
}

// Defence in depth: a testbed built in code skips the loader's name check, and every name the
// writer emits is escaped; MuJoCo reads the names back unchanged and nothing else is injected.
TEST(Mjcf, NamesAreEscaped) {
  test::MujocoWarningGuard guard;
  Testbed tb = load("fss_marsman_nominal.yaml");
  const std::string injected = R"(t"><default><joint damping="50"/></default><!-- )";
  tb.name = injected;
  tb.links[1].name = R"(B"&<'>)";
  tb.source = "x--y.yaml";
  const std::string xml = generateMjcf(tb, ModelOptions{});
  EXPECT_EQ(xml.find("<default>"), std::string::npos) << xml.substr(0, 200);
  MjModelPtr m = compileMjcf(xml);
  EXPECT_EQ(m->njnt, 3 + tb.numJoints());
  for (int j = 0; j < m->njnt; ++j) EXPECT_EQ(m->dof_damping[m->jnt_dofadr[j]], 0.0);
  EXPECT_STREQ(m->names + m->name_bodyadr[0], "world");
  EXPECT_EQ(mj_name2id(m.get(), mjOBJ_BODY, tb.links[1].name.c_str()), 3);
  EXPECT_EQ(mj_name2id(m.get(), mjOBJ_SENSOR, (tb.links[1].name + "_q").c_str()) >= 0, true);
  EXPECT_THROW(validateTestbed(tb), std::invalid_argument);
}

// The deepest chain the loader accepts compiles in MuJoCo (its XML parser's nesting limit is
// what bounds the depth: fssim::detail::kMaxTreeDepth).
TEST(Mjcf, DeepestAcceptedChainCompiles) {
  test::MujocoWarningGuard guard;
  std::string text = test::nominalText();
  std::string chain;
  for (int i = 0; i < 95; ++i)
    chain += "      - {name: L" + std::to_string(i) + ", type: marsman}\n";
  const auto at = text.find("      - {name: A, type: marsman}");
  text = text.substr(0, at) + chain;
  const Testbed tb = parseTestbed(YAML::Load(text), "deep.yaml");
  ASSERT_EQ(tb.numJoints(), 95);
  EXPECT_NO_THROW(buildMujocoModel(tb, ModelOptions{}));
}

// Base pose (x, y, yaw) of a model of either kind.
Eigen::Vector3d basePose(const mjModel* m, const mjData* d) {
  if (m->jnt_type[0] == mjJNT_FREE) {
    const double* q = d->qpos + 3;
    const double yaw =
        std::atan2(2 * (q[0] * q[3] + q[1] * q[2]), 1 - 2 * (q[2] * q[2] + q[3] * q[3]));
    return {d->qpos[0], d->qpos[1], yaw};
  }
  return {d->qpos[0], d->qpos[1], d->qpos[2]};
}

TEST(Mjcf, IdealAndContactBearingsAgreeUnderTheSameTorques) {
  test::MujocoWarningGuard guard;
  constexpr double kPosTol = 1e-3;   // [m], issue 2
  constexpr double kYawTol = 1e-3;   // [rad]
  constexpr double kDuration = 5.0;  // [s]
  const Testbed tb = load("fss_marsman_nominal.yaml");
  ModelOptions ideal_opt, contact_opt;
  contact_opt.bearing = BearingModel::Contact;
  MjModelPtr mi = buildMujocoModel(tb, ideal_opt);
  MjModelPtr mc = buildMujocoModel(tb, contact_opt);
  MjDataPtr di(mj_makeData(mi.get())), dc(mj_makeData(mc.get()));
  // Let the contact model settle onto its pads first, so both start at rest.
  for (int k = 0; k < 1000; ++k) mj_step(mc.get(), dc.get());
  for (int i = 0; i < mc->nv; ++i) dc->qvel[i] = 0;
  dc->time = 0;
  const Eigen::Vector3d c0 = basePose(mc.get(), dc.get());
  double max_dp = 0, max_dyaw = 0, travel = 0, q_max = 0;
  const int steps = static_cast<int>(kDuration / mi->opt.timestep);
  for (int k = 0; k < steps; ++k) {
    const double t = k * mi->opt.timestep;
    for (int a = 0; a < mi->nu; ++a) {
      // Smooth torques, joint by joint: the arm swings by tens of degrees without reaching the
      // joint limits (whose soft constraints would test MuJoCo's solver, not the bearings).
      const double tau = 0.1 * std::cos(2 * M_PI * t / kDuration * (a + 1)) / ((a + 1) * (a + 1));
      di->ctrl[a] = tau;
      dc->ctrl[a] = tau;
    }
    mj_step(mi.get(), di.get());
    mj_step(mc.get(), dc.get());
    const Eigen::Vector3d pi = basePose(mi.get(), di.get());
    const Eigen::Vector3d pc = basePose(mc.get(), dc.get()) - c0;
    max_dp = std::max(max_dp, (pi.head<2>() - pc.head<2>()).norm());
    max_dyaw = std::max(max_dyaw, std::abs(pi.z() - pc.z()));
    travel = std::max(travel, pi.head<2>().norm());
    for (int j = 0; j < tb.numJoints(); ++j) q_max = std::max(q_max, std::abs(di->qpos[3 + j]));
  }
  EXPECT_LT(q_max, tb.links[0].upper);
  test::expectNoMujocoWarnings(di.get());
  test::expectNoMujocoWarnings(dc.get());
  EXPECT_GT(travel, 0.02) << "the test must move the base noticeably";
  EXPECT_LT(max_dp, kPosTol);
  EXPECT_LT(max_dyaw, kYawTol);
}

}  // namespace
}  // namespace fssim
