#pragma once
// Text drawn over a rendered frame (renderer.hpp): the simulated time (top left), key figures
// (bottom left: the wheel's speed, pads off the table), and the legend of what the trails, the
// ghost and the plumes mean (top right). Drawn with MuJoCo's 2D helpers into the current
// buffer; nothing is allocated.
#include <mujoco/mujoco.h>

#include "fssim/scenario/render_request.hpp"

namespace fssim::render_detail {

// One legend entry: a colour swatch and its meaning.
struct LegendEntry {
  const float* rgba = nullptr;
  const char* text = "";
};

// "t = 12.34 s" in one column (two columns overlap in a dark seam).
void drawTime(const mjrContext* con, const mjrRect& vp, double time);

// Key figures of a frame.
struct Figures {
  bool have_base = false;
  double base_x = 0, base_y = 0;  // base CoM in I [m]
  double base_yaw = 0;            // [rad]
  double wheel_speed = 0;         // [rad/s], shown when finite
  int pads_off = 0;               // pads off the table
};

// The figures' lines for a frame `width_px` wide (font advances `char_width[c]` [px], ASCII): each
// line in its full form, else a compact one ("+373, -118 mm  +1.2 deg", "wheel +118 rpm") when
// the full one would be cut at the frame's edge (a contact sheet's tile, a picture-in-picture
// inset), else left out.
struct FigureLines {
  char line[3][96];
  int n = 0;
};
FigureLines figureLines(const Figures& f, int width_px, const int* char_width);

// The figures at the bottom left, one per line (figureLines): "base x +12.3 mm  y -4.5 mm  yaw
// +1.23 deg", "wheel +12.3 rad/s (+118 rpm)" when the wheel speed is finite, "1 pad off the
// table" when pads are off. Nothing when none applies.
void drawFigures(const mjrContext* con, const mjrRect& vp, const Figures& f);

// A box at the top right listing `n` entries, each a swatch and its text; left out when it
// would take more than a quarter of the frame's width (a contact sheet's 320 or 480 px tile).
void drawLegend(const mjrContext* con, const mjrRect& vp, const LegendEntry* entries, int n);

}  // namespace fssim::render_detail
