// URDF export, read back by MuJoCo 2.2's own URDF loader: every shipped testbed's export (and
// random trees, and joint frames at rpy's gimbal lock) compiles in every base form without a
// warning, with the testbed's tree, joints, limits, base joints, mass properties (to 1e-12),
// link frames and shapes; names are XML-escaped; the output is deterministic. check_urdf and
// loading from disk: urdf_tools_test.cpp.
#include "fssim/model/urdf.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <string>
#include <vector>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "model/body_geometry.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;

constexpr double kPropTol = 1e-12;   // compiled mass properties vs the testbed (issue 20)
constexpr double kFrameTol = 1e-14;  // link frames through rpy and MuJoCo's quaternions
constexpr double kColourTol = 1e-6;  // MuJoCo stores colours as float

const UrdfBase kBases[] = {UrdfBase::Root, UrdfBase::Fixed, UrdfBase::Floating, UrdfBase::Planar};

Testbed load(const std::string& stem) { return loadTestbed(test::testbedPath(stem)); }

std::string urdfOf(const Testbed& tb, UrdfBase b) {
  UrdfOptions opt;
  opt.base = b;
  return generateUrdf(tb, opt);
}

Eigen::Matrix3d quatToR(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).toRotationMatrix();
}
Eigen::Vector3d vec3(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Inertia about the CoM in the body frame from MuJoCo's principal form (iquat, diagonal).
Eigen::Matrix3d bodyInertia(const mjModel* m, int b) {
  const Eigen::Matrix3d R = quatToR(m->body_iquat + 4 * b);
  return R * vec3(m->body_inertia + 3 * b).asDiagonal() * R.transpose();
}

// A testbed whose joint frames sit exactly at rpy's gimbal lock (pitch +-90 deg), with offsets.
Testbed gimbalLockTestbed() {
  Testbed tb = load("fss_marsman_branching");
  tb.name = "gimbal_lock";
  const double angles[] = {M_PI / 2, -M_PI / 2, M_PI / 2, -M_PI / 2};
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    Link& L = tb.links[i];
    const double k = static_cast<double>(i);
    L.T_parent_joint.R = (Eigen::AngleAxisd(0.7 + 0.1 * k, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(angles[i % 4], Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(0.3 * k - 1.1, Eigen::Vector3d::UnitX()))
                             .toRotationMatrix();
    L.offset = 0.1 * k;
  }
  return tb;
}

// Base joints and their dofs in the compiled model.
void expectBaseJoints(const mjModel* m, UrdfBase b) {
  auto type = [&](const char* name) {
    const int j = mj_name2id(m, mjOBJ_JOINT, name);
    EXPECT_GE(j, 0) << name;
    return j < 0 ? -1 : m->jnt_type[j];
  };
  if (b == UrdfBase::Floating) {
    EXPECT_EQ(type("base_free"), mjJNT_FREE);
  } else if (b == UrdfBase::Planar) {
    EXPECT_EQ(type("base_planar_TX"), mjJNT_SLIDE);
    EXPECT_EQ(type("base_planar_TY"), mjJNT_SLIDE);
    EXPECT_EQ(type("base_planar_RZ"), mjJNT_HINGE);
    for (int j = 0; j < 3; ++j)  // x, y in I, then yaw about I z
      EXPECT_LT((vec3(m->jnt_axis + 3 * j) - Eigen::Vector3d::Unit(j)).norm(), kFrameTol);
  }
  // The base joints (none for root and fixed) are the base body's, and come first.
  const int base_joints = b == UrdfBase::Floating ? 1 : b == UrdfBase::Planar ? 3 : 0;
  EXPECT_EQ(m->body_jntnum[1], base_joints);
  if (base_joints > 0) {
    EXPECT_EQ(m->body_jntadr[1], 0);
  }
}

// The compiled model against the testbed: tree, joints, limits, mass properties, frames.
void checkCompiled(const Testbed& tb, UrdfBase b) {
  SCOPED_TRACE(tb.name + " base " + toString(b));
  test::MujocoWarningGuard guard;
  const MjModelPtr mp = compileUrdf(urdfOf(tb, b));
  const mjModel* m = mp.get();
  // Bodies: world (URDF "world" is MuJoCo's world), base, one per link in testbed order.
  ASSERT_EQ(m->nbody, 2 + tb.numJoints());
  ASSERT_EQ(mj_name2id(m, mjOBJ_BODY, "base"), 1);
  expectBaseJoints(m, b);
  const int base_dofs = b == UrdfBase::Floating ? 6 : b == UrdfBase::Planar ? 3 : 0;
  ASSERT_EQ(m->nv, base_dofs + tb.numJoints());
  const double h = b == UrdfBase::Root ? 0.0 : tb.base.com_height;
  EXPECT_LT((vec3(m->body_pos + 3) - Eigen::Vector3d(0, 0, h)).norm(), kFrameTol);
  EXPECT_LT((quatToR(m->body_quat + 4) - Eigen::Matrix3d::Identity()).norm(), kFrameTol);
  EXPECT_NEAR(m->body_mass[1], tb.base.mass, kPropTol);
  EXPECT_LT(vec3(m->body_ipos + 3).norm(), kPropTol);
  EXPECT_LT((bodyInertia(m, 1) - tb.base.inertia).cwiseAbs().maxCoeff(), kPropTol);
  for (int i = 0; i < tb.numJoints(); ++i) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    const int bi = i + 2;
    ASSERT_EQ(mj_name2id(m, mjOBJ_BODY, L.name.c_str()), bi) << L.name;
    EXPECT_EQ(m->body_parentid[bi], L.parent < 0 ? 1 : L.parent + 2) << L.name;
    const int j = mj_name2id(m, mjOBJ_JOINT, L.name.c_str());
    ASSERT_GE(j, 0) << L.name;
    EXPECT_EQ(m->jnt_bodyid[j], bi);
    EXPECT_EQ(m->jnt_dofadr[j], base_dofs + i);
    EXPECT_EQ(m->jnt_type[j], L.joint == JointType::Revolute ? mjJNT_HINGE : mjJNT_SLIDE);
    EXPECT_LT((vec3(m->jnt_axis + 3 * j) - L.axis).norm(), kFrameTol) << L.name;
    EXPECT_TRUE(m->jnt_limited[j]);
    EXPECT_EQ(m->jnt_range[2 * j], L.lower);
    EXPECT_EQ(m->jnt_range[2 * j + 1], L.upper);
    // Link frame at q = 0 in the parent (offset folded into the joint origin).
    const Transform T0 = detail::linkZeroFrame(L);
    EXPECT_LT((vec3(m->body_pos + 3 * bi) - T0.p).norm(), kFrameTol) << L.name;
    EXPECT_LT((quatToR(m->body_quat + 4 * bi) - T0.R).norm(), kFrameTol) << L.name;
    // Mass properties round trip.
    EXPECT_NEAR(m->body_mass[bi], L.mass, kPropTol) << L.name;
    EXPECT_LT((vec3(m->body_ipos + 3 * bi) - L.com).cwiseAbs().maxCoeff(), kPropTol) << L.name;
    EXPECT_LT((bodyInertia(m, bi) - L.inertia).cwiseAbs().maxCoeff(), kPropTol) << L.name;
  }
  EXPECT_NEAR(mj_getTotalmass(m), tb.totalMass(), kPropTol);
}

TEST(Urdf, ShippedTestbedsCompileInMujocoWithTheirTreeAndMassProperties) {
  const auto names = test::shippedTestbeds();
  ASSERT_GE(names.size(), 4u);
  for (const std::string& n : names)
    for (UrdfBase b : kBases) checkCompiled(load(n), b);
}

TEST(Urdf, RandomTreesAndGimbalLockFramesRoundTrip) {
  // Random trees: 3-D axes and joint frames, full inertias (written in principal axes),
  // prismatic joints, mid-arm branches.
  for (unsigned seed = 1; seed <= 6; ++seed)
    for (UrdfBase b : kBases) checkCompiled(test::randomTestbed(seed, 8), b);
  checkCompiled(gimbalLockTestbed(), UrdfBase::Floating);
}

// Expected shapes of one body in writing order, with their colours.
struct ExpectedShape {
  detail::Shape shape;
  std::array<double, 4> rgba;
};

std::vector<ExpectedShape> expectedShapes(const Testbed& tb, int body) {
  std::vector<ExpectedShape> out;
  if (body == 1) {
    out.push_back({detail::baseBox(tb.base), tb.base.rgba});
    for (const AirPad& p : tb.base.pads) out.push_back({detail::padDisc(p), detail::kPadRgba});
    return out;
  }
  const Link& L = tb.links[static_cast<std::size_t>(body - 2)];
  if (L.length > 0) out.push_back({detail::linkBar(L), L.rgba});
  out.push_back({detail::linkHousing(), detail::kHousingRgba});
  out.push_back({detail::padDisc(L.pad), detail::kPadRgba});
  return out;
}

int mjGeomType(detail::Shape::Type t) {
  using T = detail::Shape::Type;
  return t == T::Box ? mjGEOM_BOX : t == T::Cylinder ? mjGEOM_CYLINDER : mjGEOM_SPHERE;
}

TEST(Urdf, VisualAndCollisionShapesOfBaseLinksAndPads) {
  test::MujocoWarningGuard guard;
  for (const std::string& n : test::shippedTestbeds()) {
    const Testbed tb = load(n);
    const MjModelPtr mp = compileUrdf(urdfOf(tb, UrdfBase::Floating));
    const mjModel* m = mp.get();
    for (int body = 1; body < m->nbody; ++body) {
      SCOPED_TRACE(n + " body " + mj_id2name(m, mjOBJ_BODY, body));
      const auto want = expectedShapes(tb, body);
      // MuJoCo keeps URDF visuals as geoms that do not collide (group 1) and collisions as
      // colliding geoms (group 0); each shape is written as one of each.
      std::vector<int> visual, collision;
      for (int g = m->body_geomadr[body]; g < m->body_geomadr[body] + m->body_geomnum[body]; ++g)
        (m->geom_contype[g] == 0 ? visual : collision).push_back(g);
      ASSERT_EQ(visual.size(), want.size());
      ASSERT_EQ(collision.size(), want.size());
      for (std::size_t k = 0; k < want.size(); ++k) {
        const detail::Shape& s = want[k].shape;
        for (const int g : {visual[k], collision[k]}) {
          EXPECT_EQ(m->geom_type[g], mjGeomType(s.type));
          EXPECT_EQ(m->geom_group[g], g == visual[k] ? 1 : 0);
          EXPECT_LT((vec3(m->geom_pos + 3 * g) - s.pos).norm(), kFrameTol);
          const int nsize = s.type == detail::Shape::Type::Box        ? 3
                            : s.type == detail::Shape::Type::Cylinder ? 2
                                                                      : 1;
          for (int c = 0; c < nsize; ++c)
            EXPECT_NEAR(m->geom_size[3 * g + c], s.half[c], kFrameTol);
        }
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(m->geom_rgba[4 * visual[k] + c], want[k].rgba[c], kColourTol);
      }
    }
  }
}

TEST(Urdf, NamesAreXmlEscapedAndReadBackUnchanged) {
  test::MujocoWarningGuard guard;
  Testbed tb = load("fss_marsman_branching");
  tb.name = "fss <\"&'> test";
  const std::vector<std::string> names = {"A&B", "<C>", "\"D\"", "E'", "F&amp;"};
  for (std::size_t i = 0; i < tb.links.size() && i < names.size(); ++i) tb.links[i].name = names[i];
  const std::string urdf = urdfOf(tb, UrdfBase::Floating);
  EXPECT_THAT(urdf, HasSubstr("<robot name=\"fss &lt;&quot;&amp;&apos;&gt; test\">"));
  EXPECT_THAT(urdf, HasSubstr("<link name=\"F&amp;amp;\">"));
  const MjModelPtr m = compileUrdf(urdf);
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    const std::string& n = tb.links[i].name;
    EXPECT_EQ(mj_name2id(m.get(), mjOBJ_BODY, n.c_str()), static_cast<int>(i) + 2) << n;
    EXPECT_GE(mj_name2id(m.get(), mjOBJ_JOINT, n.c_str()), 0) << n;
  }
}

TEST(Urdf, OutputIsDeterministicAndBasesDifferOnlyInTheBaseJoint) {
  const Testbed tb = load("fss_marsman_two_arm");
  const std::string root = urdfOf(tb, UrdfBase::Root);
  EXPECT_EQ(root, urdfOf(load("fss_marsman_two_arm"), UrdfBase::Root));
  EXPECT_EQ(root.find("<link name=\"world\"/>"), std::string::npos);
  for (UrdfBase b : {UrdfBase::Fixed, UrdfBase::Floating, UrdfBase::Planar}) {
    const std::string u = urdfOf(tb, b);
    const std::string body = u.substr(u.find("<link name=\"base\">"));
    EXPECT_EQ(body, root.substr(root.find("<link name=\"base\">"))) << toString(b);
    EXPECT_THAT(u, HasSubstr("<link name=\"world\"/>"));
  }
}

TEST(Urdf, ReservedLinkNamesAndUnknownBasesAreRefused) {
  for (const char* reserved : {"base", "world"}) {
    Testbed tb = load("fss_marsman_nominal");
    tb.links[1].name = reserved;
    EXPECT_THROW(generateUrdf(tb, {}), std::invalid_argument) << reserved;
  }
  for (UrdfBase b : kBases) EXPECT_EQ(parseUrdfBase(toString(b)), b);
  EXPECT_THROW(parseUrdfBase("free"), std::invalid_argument);
}

}  // namespace
}  // namespace fssim
