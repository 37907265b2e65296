// The scene comes from the compiled model, and the frames MuJoCo computes from state.csv give
// back the recorded base pose, the runner's end-effector pose and the cameras' own rules.
#include "fssim/view/scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/render/palette.hpp"
#include "support/mujoco_guard.hpp"
#include "support/test_model.hpp"
#include "view/view_fixture.hpp"

namespace fssim::view {
namespace {

// Poses cross the page as float32: values of order 1 m keep ~6e-8 relative.
constexpr double kF32Tol = 1e-6;

class SceneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("view_scene");
    run_ = new RunResult(test::writeRun(dir_->path(), 4.0));
  }
  static void TearDownTestSuite() {
    delete run_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static RunResult* run_;
};
test::TempDir* SceneTest::dir_ = nullptr;
RunResult* SceneTest::run_ = nullptr;

test::TestModel nominalModel() {
  return test::compile(loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string()));
}

TEST_F(SceneTest, GeomsAreTheModelsWithMujocosColourRule) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = nominalModel();
  const nlohmann::ordered_json s = sceneJson(*m);
  ASSERT_EQ(static_cast<int>(s["geoms"].size()), m->ngeom);  // boxes, cylinders, the plane
  EXPECT_TRUE(s["skipped"].empty());
  for (int g = 0; g < m->ngeom; ++g) {
    const auto& j = s["geoms"][static_cast<std::size_t>(g)];
    EXPECT_EQ(j["body"].get<int>(), m->geom_bodyid[g]);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(j["size"][k].get<double>(), m->geom_size[3 * g + k], kF32Tol);
      EXPECT_NEAR(j["pos"][k].get<double>(), m->geom_pos[3 * g + k], kF32Tol);
    }
  }
  // The geoms by their names in the scene (entry g is geom g, checked above).
  const auto geomId = [&](const char* name) {
    for (std::size_t g = 0; g < s["geoms"].size(); ++g)
      if (s["geoms"][g]["name"] == name) return static_cast<int>(g);
    ADD_FAILURE() << "no geom " << name;
    return 0;
  };
  const auto geom = [&](const char* name) {
    return s["geoms"][static_cast<std::size_t>(geomId(name))];
  };
  // base_deck_top: default geom rgba, so the material's; A_bar: its own rgba over the material.
  EXPECT_EQ(m->geom_bodyid[geomId("base_deck_top")], m.cm->index().base_body);
  const int mat = m->geom_matid[geomId("base_deck_top")];
  EXPECT_FLOAT_EQ(geom("base_deck_top")["rgba"][0].get<float>(), m->mat_rgba[4 * mat]);
  EXPECT_FLOAT_EQ(geom("A_bar")["rgba"][2].get<float>(), 0.75f);
  EXPECT_EQ(geom("table")["type"], "plane");
  EXPECT_EQ(s["cameras"].size(), 3u);
  EXPECT_EQ(s["cameras"][0]["name"], "top");
  EXPECT_EQ(s["trail_sites"], nlohmann::ordered_json::array({"D_ee"}));
  EXPECT_EQ(s["bodies"][static_cast<std::size_t>(s["base"].get<int>())]["name"], "base");
  // The sun's direction is the model's (normalised).
  const auto& sun = s["lights"][0];
  EXPECT_TRUE(sun["directional"].get<bool>());
  const double n = std::sqrt(0.3 * 0.3 + 0.4 * 0.4 + 1.0);
  EXPECT_NEAR(sun["dir"][0].get<double>(), -0.3 / n, kF32Tol);
  EXPECT_NEAR(sun["dir"][2].get<double>(), -1.0 / n, kF32Tol);
}

// The page draws trails, ghost and events in the offscreen renders' colours: the scene carries
// their one table (render/palette.hpp), every entry, exactly (float32 values).
TEST(ScenePalette, IsTheRendersColourTable) {
  test::MujocoWarningGuard guard;
  const nlohmann::ordered_json s = sceneJson(*nominalModel());
  ASSERT_TRUE(s.contains("palette"));
  EXPECT_EQ(s["palette"].size(), palette::kAll.size());
  for (const palette::Named& c : palette::kAll) {
    ASSERT_TRUE(s["palette"].contains(c.name)) << c.name;
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_EQ(s["palette"][c.name][k].get<double>(), static_cast<double>((*c.rgba)[k]))
          << c.name << " " << k;
  }
}

TEST_F(SceneTest, FramesGiveBackTheRecordedBaseAndTheRunnersEndEffector) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = nominalModel();
  const StateTable st = loadStateCsv(dir_->path() / "state.csv");
  const FrameSet f = computeFrames(*m, st, 7, nullptr);
  const int base = m.cm->index().base_body;
  ASSERT_EQ(f.bodies.front(), base);
  ASSERT_EQ(f.t.back(), st.tEnd());  // the last row is always a frame
  ASSERT_EQ(f.t.size(), static_cast<std::size_t>((st.rows() - 1 + 6) / 7 + 1));
  const std::size_t nb = f.bodies.size();
  for (std::size_t i = 0; i < f.t.size(); ++i) {
    const int row = std::min(static_cast<int>(i) * 7, st.rows() - 1);
    for (int k = 0; k < 7; ++k)  // x y z qw qx qy qz as recorded (same sign convention)
      EXPECT_NEAR(f.body_pose[i * nb * 7 + k], st.base[static_cast<std::size_t>(row)][k], kF32Tol)
          << "frame " << i << " component " << k;
  }
  // End effector at t_end: the runner's true pose (summary end_effectors).
  ASSERT_EQ(f.sites.size(), 1u);
  const std::size_t last = f.t.size() - 1;
  EXPECT_NEAR(f.site_pos[last * 3 + 0], run_->ee_end[0].x, kF32Tol);
  EXPECT_NEAR(f.site_pos[last * 3 + 1], run_->ee_end[0].y, kF32Tol);
}

TEST_F(SceneTest, CamerasFollowTheirModes) {
  test::MujocoWarningGuard guard;
  const test::TestModel m = nominalModel();
  const StateTable st = loadStateCsv(dir_->path() / "state.csv");
  const FrameSet f = computeFrames(*m, st, 10, nullptr);
  const int top = m.cm->index().camera_top;
  const int track = m.cm->index().camera_track;
  const std::size_t nc = static_cast<std::size_t>(m->ncam), last = f.t.size() - 1;
  const auto cam = [&](std::size_t i, int c, int k) { return f.camera_pose[(i * nc + c) * 7 + k]; };
  // top: fixed in the world; track (trackcom): a fixed offset from the system CoM, fixed axes.
  const MjDataPtr d(mj_makeData(m.get()));
  const StatePoser poser(*m, st);
  double com0[3], com1[3];
  for (int pass = 0; pass < 2; ++pass) {
    poser.setRow(pass == 0 ? 0 : st.rows() - 1, d.get());
    mj_kinematics(m.get(), d.get());
    mj_comPos(m.get(), d.get());
    const int b = m->cam_bodyid[track];
    for (int k = 0; k < 3; ++k) (pass == 0 ? com0 : com1)[k] = d->subtree_com[3 * b + k];
  }
  for (int k = 0; k < 7; ++k) {
    EXPECT_EQ(cam(0, top, k), cam(last, top, k));
    if (k >= 3) {
      EXPECT_NEAR(cam(0, track, k), cam(last, track, k), kF32Tol);
    }
  }
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(cam(last, track, k) - cam(0, track, k), com1[k] - com0[k], kF32Tol);
}

TEST(FrameStride, LongRunsStayWithinTheBudget) {
  EXPECT_EQ(frameStride(2001, 12000), 1);
  // Frames from `rows` rows at stride k: every k-th row and the last one.
  const auto frames = [](int rows, int k) { return (rows - 1 + k - 1) / k + 1; };
  for (int rows : {12001, 12002, 60001, 123457}) {
    const int k = frameStride(rows, 12000);
    EXPECT_LE(frames(rows, k), 12000) << rows;
    EXPECT_GT(frames(rows, k - 1), 12000) << rows;  // no smaller stride would do
  }
}

}  // namespace
}  // namespace fssim::view
