// Framing of the overlays (issue 31, item 4): at every resolution a shipped scenario renders at
// (stills, videos and a contact sheet's tiles; a scenario without `render:` gets the defaults),
// from the top camera (whose corners the findings were about: the perspective cameras see the
// guides far from their corners), the time label's box and the legend's box (when the frame is
// wide enough for one) do not overlap the box of the guides on the table (axes glyph, scale bar and their labels). Each box is found from
// pixels: the difference of two renders that differ by that overlay alone. Under ASan, the
// smallest size only.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <set>

#include "fssim/render/renderer.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/sanitizer.hpp"

namespace fssim {
namespace {

// A pixel belongs to an overlay when its colour changes by more than this (sum over RGB).
constexpr int kChangedRgb = 24;
// Under ASan+UBSan (about 8x slower) only sizes up to this many pixels are checked (a contact
// sheet's 320x240 tile, where the findings were).
constexpr long kSanitizerMaxPixels = 320L * 240L;
// Frames at least this wide carry the legend [px].
constexpr int kLegendMinWidth = 640;  // (overlay_2d.hpp: a quarter of the width at most)

struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;  // inclusive; empty when x1 < x0
  bool empty() const { return x1 < x0; }
  bool overlaps(const Box& o) const {
    return !empty() && !o.empty() && x0 <= o.x1 && o.x0 <= x1 && y0 <= o.y1 && o.y0 <= y1;
  }
};

bool changed(const Image& a, const Image& b, int x, int y) {
  const auto *p = a.pixel(x, y), *q = b.pixel(x, y);
  return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > kChangedRgb;
}

// Box of the pixels changed between a and b.
Box changedBox(const Image& a, const Image& b) {
  Box box;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (!changed(a, b, x, y)) continue;
      box.x0 = std::min(box.x0, x), box.x1 = std::max(box.x1, x);
      box.y0 = std::min(box.y0, y), box.y1 = std::max(box.y1, y);
    }
  return box;
}

Image render(const CompiledModel& cm, const mjData* d, int w, int h, const char* cam, bool time,
             bool guides, bool trails) {
  RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.samples = 0;
  ro.camera = CameraSpec::named(cam);
  ro.overlays.time = time;
  ro.overlays.guides = guides;
  ro.overlays.base_trail = ro.overlays.ee_trail = trails;  // the legend's entries
  ro.overlays.events = false;
  Renderer r(cm, ro);
  FrameOverlay ov;
  ov.time = 12.34;
  return r.renderFrame(d, ov);
}

TEST(Framing, TheTimeLabelAndTheLegendStayClearOfTheGuidesAtEveryShippedSize) {
  test::MujocoWarningGuard guard;
  std::set<std::pair<int, int>> sizes;
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "scenarios")) {
    if (e.path().extension() != ".yaml") continue;
    for (const RenderRequest& r : loadScenario(e.path()).render) {
      const bool sheet = r.kind == RenderKind::Sheet;
      const int w = sheet ? r.tileWidth() : r.width, h = sheet ? r.tileHeight() : r.height;
      if (!test::kAddressSanitizer || static_cast<long>(w) * h <= kSanitizerMaxPixels)
        sizes.emplace(w, h);
    }
  }
  ASSERT_GE(sizes.size(), test::kAddressSanitizer ? 1u : 2u);  // 640x480, 480x360, 320x240
  const Scenario s = loadScenario(test::sourceDir() / "scenarios" / "default.yaml");
  Simulation sim(std::make_shared<const Scenario>(s));
  const CompiledModel& cm = sim.model();
  MjDataPtr dp(mj_makeData(cm.mj()));  // the zero configuration
  mj_forward(cm.mj(), dp.get());
  const mjData* d = dp.get();
  for (const auto& [w, h] : sizes) {
    for (const char* cam : {"top"}) {
      SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h) + " " + cam);
      const Image none = render(cm, d, w, h, cam, false, false, false);
      const Image guides = render(cm, d, w, h, cam, false, true, false);
      const Image time = render(cm, d, w, h, cam, true, false, false);
      // With trails asked for, the legend; the trails themselves are empty (nothing recorded).
      const Image legend = render(cm, d, w, h, cam, false, true, true);
      const Box g = changedBox(guides, none), t = changedBox(time, none);
      const Box l = changedBox(legend, guides);
      ASSERT_FALSE(g.empty()) << "no guides drawn";
      ASSERT_FALSE(t.empty()) << "no time label drawn";
      // The legend is left out of frames too narrow for it.
      if (w >= kLegendMinWidth) {
        ASSERT_FALSE(l.empty()) << "no legend drawn";
      }
      EXPECT_FALSE(t.overlaps(g)) << "time label [" << t.x0 << ", " << t.x1 << "] x [" << t.y0
                                  << ", " << t.y1 << "] over the guides [" << g.x0 << ", "
                                  << g.x1 << "] x [" << g.y0 << ", " << g.y1 << "]";
      EXPECT_FALSE(l.overlaps(g)) << "legend [" << l.x0 << ", " << l.x1 << "] x [" << l.y0
                                  << ", " << l.y1 << "] over the guides [" << g.x0 << ", "
                                  << g.x1 << "] x [" << g.y0 << ", " << g.y1 << "]";
    }
  }
}

}  // namespace
}  // namespace fssim
