#include "render/overlay_2d.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fssim::render_detail {

namespace {

constexpr double kRadPerSecToRpm = 60.0 / (2.0 * M_PI);
// Margin of the legend box and gap between its lines [px].
constexpr int kPad = 6;

// Width of `s` in a font of advances `char_width` [px].
int textWidth(const int* char_width, const char* s) {
  int w = 0;
  for (const char* c = s; *c; ++c) w += char_width[static_cast<unsigned char>(*c)];
  return w;
}
int textWidth(const mjrContext* con, const char* s) { return textWidth(con->charWidth, s); }

}  // namespace

void drawTime(const mjrContext* con, const mjrRect& vp, double time) {
  char text[48];
  std::snprintf(text, sizeof(text), "t = %.2f s", time);
  mjr_overlay(mjFONT_BIG, mjGRID_TOPLEFT, vp, text, nullptr, con);
}

FigureLines figureLines(const Figures& f, int width_px, const int* char_width) {
  FigureLines out;
  auto fits = [&](const char* s) { return 2 * kPad + textWidth(char_width, s) <= width_px; };
  auto add = [&](const char* full, const char* compact) {
    const char* pick = fits(full) ? full : compact != nullptr && fits(compact) ? compact : nullptr;
    if (pick != nullptr) std::snprintf(out.line[out.n++], sizeof out.line[0], "%s", pick);
  };
  char full[sizeof out.line[0]], compact[sizeof out.line[0]];
  if (f.have_base) {
    const double x = 1e3 * f.base_x, y = 1e3 * f.base_y, yaw = f.base_yaw * 180.0 / M_PI;
    std::snprintf(full, sizeof full, "base x %+.1f mm  y %+.1f mm  yaw %+.2f deg", x, y, yaw);
    std::snprintf(compact, sizeof compact, "%+.0f, %+.0f mm  %+.1f deg", x, y, yaw);
    add(full, compact);
  }
  if (std::isfinite(f.wheel_speed)) {
    std::snprintf(full, sizeof full, "wheel %+.1f rad/s (%+.0f rpm)", f.wheel_speed,
                  f.wheel_speed * kRadPerSecToRpm);
    std::snprintf(compact, sizeof compact, "wheel %+.0f rpm", f.wheel_speed * kRadPerSecToRpm);
    add(full, compact);
  }
  if (f.pads_off > 0) {
    std::snprintf(full, sizeof full, "%d pad%s off the table", f.pads_off,
                  f.pads_off == 1 ? "" : "s");
    add(full, nullptr);
  }
  return out;
}

void drawFigures(const mjrContext* con, const mjrRect& vp, const Figures& f) {
  const FigureLines fl = figureLines(f, vp.width, con->charWidth);
  char text[sizeof fl.line + 3];
  int len = 0;
  for (int i = 0; i < fl.n; ++i)
    len += std::snprintf(text + len, sizeof text - static_cast<std::size_t>(len), "%s%s",
                         i > 0 ? "\n" : "", fl.line[i]);
  if (len > 0) mjr_overlay(mjFONT_NORMAL, mjGRID_BOTTOMLEFT, vp, text, nullptr, con);
}

void drawLegend(const mjrContext* con, const mjrRect& vp, const LegendEntry* entries, int n) {
  if (n <= 0) return;
  const int ch = con->charHeight;
  const int swatch = std::max(4, ch * 2 / 3);
  int text_w = 0;
  for (int i = 0; i < n; ++i) text_w = std::max(text_w, textWidth(con, entries[i].text));
  const int W = kPad + swatch + kPad + text_w + kPad;
  const int H = kPad + n * (ch + kPad);
  const mjrRect box{vp.left + vp.width - W - kPad, vp.bottom + vp.height - H - kPad, W, H};
  // A frame too small for it (a contact sheet's tile): the legend would cover more than a
  // quarter of the width, over the guides; full-size stills carry it.
  if (box.left < vp.left || box.bottom < vp.bottom || 4 * W > vp.width) return;
  mjr_rectangle(box, 0.0f, 0.0f, 0.0f, 0.55f);
  for (int i = 0; i < n; ++i) {
    const int y = box.bottom + H - (i + 1) * (ch + kPad);  // bottom of line i [px]
    const float* c = entries[i].rgba;
    const mjrRect sw{box.left + kPad, y + (ch - swatch) / 2, swatch, swatch};
    mjr_rectangle(sw, c[0], c[1], c[2], 1.0f);
    // Text relative to the line's own rectangle (mjr_text's coordinates are the viewport's).
    const mjrRect line{box.left + kPad + swatch + kPad, y, text_w + kPad, ch};
    mjr_rectangle(line, 0.0f, 0.0f, 0.0f, 0.0f);
    mjr_text(mjFONT_NORMAL, entries[i].text, con, 0.0f, 0.2f, 0.95f, 0.95f, 0.95f);
  }
}

}  // namespace fssim::render_detail
