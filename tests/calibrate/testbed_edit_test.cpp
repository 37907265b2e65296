// Writing calibrated values back: the edited file loads, carries the new values (to the last
// bit), and everything else in the testbed is as it was.
#include "fssim/calibrate/testbed_edit.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kFrameTol = 1e-15;  // joint frames rebuilt from the same numbers

TEST(TestbedEdit, WritesCalibratedKeysAndKeepsEverythingElse) {
  const std::string file = test::modelPath("fss_marsman_nominal.yaml").string();
  const Testbed tb = loadTestbed(file);
  calib::TestbedEdits e;
  e.comment = {"test"};
  e.arms.push_back({"arm", 0.2058571234567891, 0.0155, 18.2 * kDeg});
  e.links.push_back({"A", 0.3825321234567891, {}, 0.0346341234, {}, {}});
  e.links.push_back({"B", 0.3825, 5.8 * kDeg, {}, 0.19, {}});
  e.links.push_back({"D", 0.3351, -1.39 * kDeg, {}, {}, 2.5});
  const std::string text = calib::editTestbedYaml(file, tb, e);
  EXPECT_EQ(text.rfind("# test", 0), 0u) << text.substr(0, 80);
  const Testbed out = parseTestbed(YAML::Load(text), "edited");
  // The edits, exactly.
  EXPECT_EQ(out.links[0].length, 0.3825321234567891);
  EXPECT_EQ(out.links[0].inertia(2, 2), 0.0346341234);
  EXPECT_EQ(out.links[1].com.x(), 0.19);
  EXPECT_EQ(out.links[3].mass, 2.5);
  EXPECT_NEAR(out.links[1].offset, 5.8 * kDeg, 1e-16);
  const Eigen::Vector3d p = out.arms[0].T_base_joint1.p;
  EXPECT_EQ(p.x(), 0.2058571234567891);
  EXPECT_EQ(p.z(), tb.arms[0].T_base_joint1.p.z());  // z kept
  // The child joints follow the new lengths.
  EXPECT_NEAR(out.links[1].T_parent_joint.p.x(), 0.3825321234567891, kFrameTol);
  // Everything else unchanged.
  EXPECT_EQ(out.name, tb.name);
  EXPECT_EQ(out.base.mass, tb.base.mass);
  EXPECT_EQ(out.base.marker, tb.base.marker);
  EXPECT_EQ(out.links.size(), tb.links.size());
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    SCOPED_TRACE(tb.links[i].name);
    EXPECT_EQ(out.links[i].name, tb.links[i].name);
    EXPECT_EQ(out.links[i].armature, tb.links[i].armature);
    EXPECT_EQ(out.links[i].pad.position, tb.links[i].pad.position);
    EXPECT_EQ(out.links[i].rgba, tb.links[i].rgba);
    EXPECT_EQ(out.links[i].lower, tb.links[i].lower);
    EXPECT_EQ(out.links[i].inertia(0, 0), tb.links[i].inertia(0, 0));
    if (i != 3) {
      EXPECT_EQ(out.links[i].mass, tb.links[i].mass);
    }
    if (i == 2) {
      EXPECT_EQ(out.links[i].length, tb.links[i].length);
      EXPECT_EQ(out.links[i].offset, tb.links[i].offset);
    }
  }
}

// An arm placed by its face's mount (no base_to_joint1) gets a complete base_to_joint1 and the
// face's mount goes: joint 1 may be placed once (docs/TESTBED_FORMAT.md).
TEST(TestbedEdit, FaceMountMovesIntoBaseToJoint1) {
  const std::string file = test::modelPath("fss_marsman_two_arm.yaml").string();
  const Testbed tb = loadTestbed(file);
  calib::TestbedEdits e;
  e.arms.push_back({"right", 0.21, 0.01, 2.0 * kDeg});
  const std::string text = calib::editTestbedYaml(file, tb, e);
  const YAML::Node doc = YAML::Load(text);
  EXPECT_FALSE(doc["base"]["faces"]["+x"]) << text;
  EXPECT_TRUE(doc["base"]["faces"]["-x"]["mount"]);
  const Testbed out = parseTestbed(doc, "edited");
  EXPECT_EQ(out.arms[0].T_base_joint1.p, Eigen::Vector3d(0.21, 0.01, -0.13));
  EXPECT_NEAR(std::atan2(out.arms[0].T_base_joint1.R(1, 0), out.arms[0].T_base_joint1.R(0, 0)),
              2.0 * kDeg, 1e-15);
  EXPECT_EQ(out.arms[1].T_base_joint1.p, tb.arms[1].T_base_joint1.p);
}

TEST(TestbedEdit, NonPhysicalResultIsRefused) {
  const std::string file = test::modelPath("fss_marsman_nominal.yaml").string();
  const Testbed tb = loadTestbed(file);
  calib::TestbedEdits e;
  e.links.push_back({"A", {}, {}, 0.5, {}, {}});  // Izz > Ixx + Iyy
  EXPECT_THROW(calib::editTestbedYaml(file, tb, e), InputError);
}

}  // namespace
}  // namespace fssim
