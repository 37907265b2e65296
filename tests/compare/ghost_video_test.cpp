// The ghost video: the predicted base poses as a render state table, and a short rendered video.
#include "fssim/compare/ghost_video.hpp"
#include "fssim/sections/builtin_sections.hpp"

#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>

#include "support/mujoco_guard.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

TEST(GhostVideo, PredictedStatesCarryTheTrackPoseAsAYawRotation) {
  Comparison c;
  c.scenario = "unit";
  Track tr;
  tr.name = "analytic";
  tr.pose = {Eigen::Vector3d(0.1, 0.2, 0.0), Eigen::Vector3d(0.3, -0.1, 1.0)};
  c.tracks.push_back(tr);
  StateTable sim;
  sim.t = {0.0, 1.0};
  sim.base = {{0, 0, 0.25, 1, 0, 0, 0}, {0, 0, 0.26, 1, 0, 0, 0}};
  const StateTable g = predictedStates(c, sim, "analytic");
  ASSERT_EQ(g.rows(), 2);
  EXPECT_DOUBLE_EQ(g.base[1][0], 0.3);
  EXPECT_DOUBLE_EQ(g.base[1][1], -0.1);
  EXPECT_DOUBLE_EQ(g.base[1][2], 0.26);  // the simulated height
  // 2 atan2(qz, qw) gives the yaw back.
  EXPECT_NEAR(2.0 * std::atan2(g.base[1][6], g.base[1][3]), 1.0, 1e-15);
  EXPECT_THROW(predictedStates(c, sim, "informed"), std::invalid_argument);
}

TEST(GhostVideo, RendersAShortRunWithTheAnalyticGhost) {
  test::MujocoWarningGuard guard;
  const Scenario s = parseScenario(YAML::Load(R"(
name: cmp_ghost
testbed: models/fss_marsman_nominal.yaml
integrator: RK4
duration: 0.5
commands:
  - {type: move, link: A, to_deg: 10, duration: 0.4, profile: cosine, start: 0.05}
)"),
                                   std::string(FSSIM_SOURCE_DIR) + "/tests/compare/inline.yaml");
  Simulation sim(std::make_shared<const Scenario>(s));
  const RunResult r = runForComparison(sim);
  const Comparison c = compareRun(s, r);
  const fs::path dir =
      fs::temp_directory_path() / ("fssim_ghost_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  GhostVideoOptions o;
  o.width = 160;
  o.height = 120;
  o.fps = 10.0;
  const RenderResult rr = renderGhostVideo(sim.model(), s, r, c, dir, o);
  EXPECT_EQ(rr.frames, 6);  // 0.5 s at 10 fps, both ends
  ASSERT_FALSE(rr.files.empty()) << rr.notice;
  for (const auto& f : rr.files) EXPECT_TRUE(fs::exists(f)) << f;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fssim::compare
