// The figures' text (overlay_2d.hpp, figureLines) never runs past the frame's edge: over random
// figures (seeded) and frame widths from a contact sheet's tile to 1920 px, every line drawn fits
// the width, the full form is used whenever it fits, and a frame too narrow even for the compact
// form draws no line (a picture-in-picture inset repeated the full-size label, cut off).

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>

#include "render/overlay_2d.hpp"

namespace fssim::render_detail {
namespace {

constexpr int kPad = 6;  // [px] overlay_2d.cpp's margin

int widthOf(const char* s, const int* cw) {
  int w = 2 * kPad;
  for (const char* c = s; *c; ++c) w += cw[static_cast<unsigned char>(*c)];
  return w;
}

TEST(FigureLines, EveryLineFitsItsFrameAndTheFullFormIsKeptWhereItFits) {
  // A monospaced font of 8 px per character, as MuJoCo's normal font at scale 100 roughly is.
  int cw[128];
  for (int& w : cw) w = 8;
  std::mt19937 rng(20261222);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), yaw(-3.2, 3.2), wheel(-700.0, 700.0);
  std::uniform_int_distribution<int> width(60, 1920), pads(0, 3);
  int compact = 0, full = 0, dropped = 0;
  for (int k = 0; k < 2000; ++k) {
    Figures f;
    f.have_base = true;
    f.base_x = pos(rng);
    f.base_y = pos(rng);
    f.base_yaw = yaw(rng);
    f.wheel_speed = k % 2 ? wheel(rng) : std::nan("");
    f.pads_off = pads(rng);
    const int w = width(rng);
    const FigureLines fl = figureLines(f, w, cw);
    for (int i = 0; i < fl.n; ++i) {
      EXPECT_LE(widthOf(fl.line[i], cw), w) << fl.line[i] << " in " << w << " px";
      const bool is_full = std::strncmp(fl.line[i], "base x", 6) == 0;
      if (std::strncmp(fl.line[i], "base", 4) == 0 || fl.line[i][0] == '+' ||
          fl.line[i][0] == '-')
        (is_full ? full : compact) += 1;
    }
    // The base line's full form at this width: present exactly when it fits.
    char base_full[96];
    std::snprintf(base_full, sizeof base_full, "base x %+.1f mm  y %+.1f mm  yaw %+.2f deg",
                  1e3 * f.base_x, 1e3 * f.base_y, f.base_yaw * 180.0 / M_PI);
    const bool fits = widthOf(base_full, cw) <= w;
    EXPECT_EQ(fl.n > 0 && std::strcmp(fl.line[0], base_full) == 0, fits) << w << " px";
    if (fl.n == 0) ++dropped;
  }
  // The draw covered all three outcomes.
  EXPECT_GT(full, 0);
  EXPECT_GT(compact, 0);
  EXPECT_GT(dropped, 0);
}

}  // namespace
}  // namespace fssim::render_detail
