// Capture interfaces in the testbed and its model: a probe or a gripper at a leaf link's tip,
// a handle or a drogue on a vehicle, read with their stated defaults; the generated model has
// their contact geoms (servicer against target only, never the table), contacts switched on
// under the ideal bearing model only when they exist, the contact parameters of
// `capture_contact`, and one inactive weld per tool and fixture anchored at the capture point.
#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/compiled_model.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kExact = 1e-12;

// The nominal testbed with a tool on D, a target with a fixture, and `extra` top-level YAML.
Testbed testbed(const std::string& tool, const std::string& fixture, const std::string& extra) {
  YAML::Node doc = YAML::Clone(loadYamlFile(test::modelPath("fss_marsman_nominal.yaml").string()));
  doc["arms"][0]["links"][3]["tool"] = YAML::Load(tool);
  YAML::Node v = YAML::Load(
      "{name: target, mass: 6.0, inertia: [0.09, 0.09, 0.09], footprint: [0.3, 0.3, 0.3], "
      "com_height: 0.15, pose: {x: 1.0, y: 1.0}}");
  v["fixture"] = YAML::Load(fixture);
  doc["vehicles"].push_back(v);
  if (!extra.empty())
    for (const auto& kv : YAML::Load(extra)) doc[kv.first.as<std::string>()] = kv.second;
  return parseTestbed(doc, "capture.yaml");
}

bool collide(const mjModel* m, int g1, int g2) {
  return (m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
         (m->geom_contype[g2] & m->geom_conaffinity[g1]);
}

int geom(const mjModel* m, const std::string& n) { return mj_name2id(m, mjOBJ_GEOM, n.c_str()); }

TEST(CaptureModel, AProbeAndAHandleWithTheirDefaultsAndTheirContacts) {
  test::MujocoWarningGuard guard;
  const Testbed tb = testbed("{kind: probe}", "{kind: handle, mount: [-0.15, 0, -0.03], yaw_deg: 180}", "");
  const Link& D = tb.links[3];
  ASSERT_EQ(D.tool.kind, Tool::Kind::Probe);
  EXPECT_EQ(D.tool.length, 0.06);
  EXPECT_EQ(D.tool.radius, 0.008);
  EXPECT_EQ(D.tool.closing_time, 0.0);
  const Fixture& f = tb.vehicles[0].fixture;
  ASSERT_EQ(f.kind, Fixture::Kind::Handle);
  EXPECT_NEAR(f.T_V_C.p.x(), -0.2, kExact);  // mount - standoff (0.05) along V -x
  EXPECT_NEAR(f.T_V_C.R(0, 0), -1.0, kExact);
  EXPECT_TRUE(tb.hasCaptureGeometry());

  const auto cm = CompiledModel::build(tb, testbedModelOptions(tb));
  const mjModel* m = cm->mj();
  EXPECT_EQ(m->opt.disableflags & mjDSBL_CONTACT, 0) << "contacts on for the capture geometry";
  const int tool = geom(m, "D_tool"), bar = geom(m, "D_bar"), hull = geom(m, "target_box");
  const int handle = geom(m, "target_fixture"), table = geom(m, "table"), A = geom(m, "A_bar");
  for (int g : {tool, bar, hull, handle, table, A}) ASSERT_GE(g, 0);
  EXPECT_TRUE(collide(m, tool, handle));
  EXPECT_TRUE(collide(m, tool, hull));
  EXPECT_TRUE(collide(m, bar, hull));
  EXPECT_FALSE(collide(m, tool, A)) << "no contact within the servicer";
  EXPECT_FALSE(collide(m, hull, handle)) << "none within a vehicle";
  for (int g : {tool, bar, hull, handle}) EXPECT_FALSE(collide(m, g, table));
  // Stated defaults: MuJoCo's solref and solimp, critical damping (restitution 0), friction 0.5.
  EXPECT_EQ(m->geom_solref[2 * tool], 0.02);
  EXPECT_EQ(m->geom_solref[2 * tool + 1], 1.0);
  EXPECT_EQ(m->geom_solimp[mjNIMP * tool], 0.9);
  EXPECT_EQ(m->geom_friction[3 * hull], 0.5);
  // The tool's site at its tip; the weld inactive, anchored at the capture point in V.
  const ModelIndex& ix = cm->index();
  ASSERT_EQ(ix.tool_link, std::vector<int>{3});
  EXPECT_NEAR(m->site_pos[3 * ix.tool_site[0]], 0.39 + 0.06, kExact);
  const int w = ix.capture_weld[0];
  ASSERT_GE(w, 0);
  EXPECT_EQ(m->eq_type[w], mjEQ_WELD);
  EXPECT_EQ(m->eq_active[w], 0);
  EXPECT_EQ(m->eq_obj1id[w], ix.link_body[3]);
  EXPECT_EQ(m->eq_obj2id[w], ix.vehicle_body[0]);
  EXPECT_NEAR(m->eq_data[mjNEQDATA * w], -0.2, kExact);
  EXPECT_GE(ix.fixture_site[0], 0);
}

TEST(CaptureModel, AGripperADrogueAndOverriddenContactParameters) {
  test::MujocoWarningGuard guard;
  const Testbed tb = testbed("{kind: gripper, closing_time: 0.3}",
                             "{kind: drogue, mount: [-0.15, 0, 0], yaw_deg: 180, radius: 0.04}",
                             "{capture_contact: {restitution: 0.5, friction: [0.3, 0.01, 0.001]}}");
  EXPECT_EQ(tb.links[3].tool.finger_gap, 0.04);
  EXPECT_EQ(tb.links[3].tool.closing_time, 0.3);
  const auto cm = CompiledModel::build(tb, testbedModelOptions(tb));
  const mjModel* m = cm->mj();
  for (const char* n : {"D_tool_left", "D_tool_right", "target_fixture0", "target_fixture5"})
    EXPECT_GE(geom(m, n), 0) << n;
  const int g = geom(m, "D_tool_left");
  // zeta = -ln e / sqrt(pi^2 + ln^2 e) for e = 0.5.
  const double l = std::log(0.5);
  const double zeta = -l / std::sqrt(M_PI * M_PI + l * l);
  EXPECT_NEAR(m->geom_solref[2 * g + 1], zeta, 1e-15);
  // The stiffness of the default timeconst, whatever the restitution: solref0 = 0.02 / zeta.
  EXPECT_NEAR(m->geom_solref[2 * g], 0.02 / zeta, 1e-15);
  EXPECT_EQ(m->geom_friction[3 * g], 0.3);
  // The gripper's capture point: the middle of its jaws.
  EXPECT_NEAR(m->site_pos[3 * cm->index().tool_site[0]], 0.39 + 0.03, kExact);
}

TEST(CaptureModel, WithoutToolsAndFixturesTheIdealModelHasNoContacts) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  EXPECT_FALSE(tb.hasCaptureGeometry());
  const auto cm = CompiledModel::build(tb, testbedModelOptions(tb));
  EXPECT_NE(cm->mj()->opt.disableflags & mjDSBL_CONTACT, 0);
  EXPECT_EQ(cm->mj()->neq, 0);
  EXPECT_TRUE(cm->index().tool_link.empty());
}

TEST(CaptureModel, BadInterfacesAreRefusedAtTheirKeys) {
  struct Case {
    std::string tool, fixture, extra, key;
  };
  const std::vector<Case> cases = {
      {"{kind: hook}", "{kind: handle, mount: [-0.15, 0, 0]}", "", "arms[0].links[3].tool.kind"},
      {"{kind: probe, finger_gap: 0.02}", "{kind: handle, mount: [-0.15, 0, 0]}", "",
       "arms[0].links[3].tool.finger_gap"},
      {"{kind: probe}", "{kind: handle, mount: [-0.15, 0.2, 0]}", "", "vehicles[0].fixture.mount"},
      {"{kind: probe}", "{kind: handle, mount: [-0.15, 0, 0]}",
       "{capture_contact: {restitution: 1.0}}", "capture_contact.restitution"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.key);
    try {
      testbed(c.tool, c.fixture, c.extra);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), c.key) << e.what();
      EXPECT_EQ(e.file(), "capture.yaml");
      EXPECT_GT(e.line(), 0);
    }
  }
}

}  // namespace
}  // namespace fssim
