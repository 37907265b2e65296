// Every shipped scenario's render requests (its own, or the defaults of a scenario without a
// `render:` key) include stills that show its maneuver: in a shortened run, the arm's pixels at
// the still of the largest excursion differ from those at t = 0. The arm's pixels are found by
// a segmentation render (each pixel names the scene geom seen there): pixels of geoms whose body
// is a link (neither the world nor the base).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/render/renderer.hpp"
#include "fssim/render/still_times.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

// Shortened runs keep the test fast; every shipped scenario moves within this [s].
constexpr double kShortRun = 3.0;
// Segmentation renders are small: the arm covers hundreds of pixels at this size [px].
constexpr int kSegWidth = 240;
constexpr int kSegHeight = 180;
// The arm (or the base carrying it) must have moved by at least this many pixels [px]
// (segmentation is exact: the same pose gives 0). The slowest shipped maneuvers (reactionless
// travel, the tilted table's drift) change 8-10 pixels in the shortened run.
constexpr int kMinChangedPixels = 5;

// 1 where a link's geom is seen, else 0, per pixel.
RenderOptions segmentationOf(const CameraSpec& cam) {
  RenderOptions ro;
  ro.width = kSegWidth;
  ro.height = kSegHeight;
  ro.camera = cam;
  ro.segmentation = true;
  ro.overlays.time = ro.overlays.base_trail = ro.overlays.ee_trail = false;
  return ro;
}

std::vector<std::uint8_t> armMask(const CompiledModel& cm, Renderer& r, const StateTable& table,
                                  double t) {
  const StatePoser poser(cm, table);
  MjDataPtr d(mj_makeData(cm.mj()));
  poser.poseAt(t, d.get());
  const Image img = r.renderFrame(d.get(), FrameOverlay{});
  const mjModel* m = cm.mj();
  const int base = cm.index().base_body;
  std::vector<int> arm_seg;
  for (int g = 0; g < m->ngeom; ++g) {
    const int b = m->geom_bodyid[g];
    if (b != 0 && b != base && r.segmentOfGeom(g) >= 0) arm_seg.push_back(r.segmentOfGeom(g));
  }
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(kSegWidth) * kSegHeight, 0);
  for (int y = 0; y < kSegHeight; ++y)
    for (int x = 0; x < kSegWidth; ++x) {
      const int id = Renderer::segmentId(img.pixel(x, y));
      mask[static_cast<std::size_t>(y) * kSegWidth + x] =
          std::find(arm_seg.begin(), arm_seg.end(), id) != arm_seg.end();
    }
  return mask;
}

TEST(DefaultStills, EveryShippedScenarioHasAStillThatShowsItsManeuver) {
  test::MujocoWarningGuard guard;
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    ++count;
    SCOPED_TRACE(e.path().filename().string());
    const Scenario s = loadScenario(e.path());
    Simulation sim(std::make_shared<const Scenario>(s));
    RunOptions o;
    o.write_files = false;
    o.progress = false;
    o.max_duration = std::min(kShortRun, s.duration);
    const RunResult run = runSimulation(sim, o);
    ASSERT_TRUE(run.complete) << run.error;
    const StateTable table = stateTableOf(run.state, s.testbed, "state.csv");
    // The stills the scenario asks for, resolved against the shortened recording.
    std::vector<std::pair<CameraSpec, double>> stills;
    for (const RenderRequest& req : s.render) {
      if (req.kind != RenderKind::Still) continue;
      for (double t : resolveRenderTimes(req, table).times)
        if (t <= run.t_end + 1e-9) stills.emplace_back(req.camera, t);
    }
    ASSERT_FALSE(stills.empty()) << "no still within the first " << o.max_duration << " s";
    // The largest excursion is among them, and there the arm is not where it started.
    const std::vector<Maneuver> mv = findManeuvers(table);
    ASSERT_FALSE(mv.empty());
    const Maneuver peak = *std::max_element(
        mv.begin(), mv.end(), [](const Maneuver& a, const Maneuver& b) { return a.peak < b.peak; });
    const auto at = std::find_if(stills.begin(), stills.end(),
                                 [&](const auto& st) { return st.second == peak.t_peak; });
    ASSERT_NE(at, stills.end()) << "no still at the largest excursion, t = " << peak.t_peak;
    Renderer seg(sim.model(), segmentationOf(at->first));
    const auto m0 = armMask(sim.model(), seg, table, 0.0);
    const auto m1 = armMask(sim.model(), seg, table, at->second);
    const long on = std::count(m0.begin(), m0.end(), 1);
    long changed = 0;
    for (std::size_t i = 0; i < m0.size(); ++i) changed += m0[i] != m1[i];
    EXPECT_GT(on, 4 * kMinChangedPixels) << "the arm is hardly visible from " << at->first.name;
    EXPECT_GE(changed, kMinChangedPixels)
        << "arm pixels at t = " << at->second << " s barely differ from t = 0";
  }
  EXPECT_GE(count, 20);
}

}  // namespace
}  // namespace fssim
