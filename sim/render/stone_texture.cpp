#include "fssim/render/stone_texture.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fssim {

namespace {

// 32-bit integer hash (lowbias32) of a few integers, as a value in [0, 1).
double hash01(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  std::uint32_t x = a * 0x9E3779B1u ^ (b + 0x7F4A7C15u) * 0x85EBCA77u ^ (c + 0x165667B1u);
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return static_cast<double>(x) / 4294967296.0;
}

// Periodic value noise of period `cells` lattice cells over [0, 1)^2, smoothstep-interpolated.
double valueNoise(double u, double v, int cells, std::uint32_t seed) {
  const double x = u * cells, y = v * cells;
  const int x0 = static_cast<int>(std::floor(x)), y0 = static_cast<int>(std::floor(y));
  const double fx = x - x0, fy = y - y0;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  auto lattice = [&](int i, int j) {
    const auto wi = static_cast<std::uint32_t>(((i % cells) + cells) % cells);
    const auto wj = static_cast<std::uint32_t>(((j % cells) + cells) % cells);
    return hash01(wi, wj, seed);
  };
  const double a = lattice(x0, y0), b = lattice(x0 + 1, y0);
  const double c = lattice(x0, y0 + 1), d = lattice(x0 + 1, y0 + 1);
  return (a + (b - a) * sx) + ((c + (d - c) * sx) - (a + (b - a) * sx)) * sy;
}

// Fractal sum of 4 octaves, normalised to [0, 1].
double fbm(double u, double v, std::uint32_t seed) {
  double sum = 0, amp = 1, norm = 0;
  for (int o = 0; o < 4; ++o) {
    sum += amp * valueNoise(u, v, kStoneCloudCells << o, seed + static_cast<std::uint32_t>(o));
    norm += amp;
    amp *= 0.5;
  }
  return sum / norm;
}

}  // namespace

void paintPolishedGranite(std::span<std::uint8_t> rgb, int w, int h, std::uint32_t seed) {
  if (w < 1 || h < 1 || rgb.size() != static_cast<std::size_t>(w) * h * 3)
    throw std::invalid_argument("paintPolishedGranite: bad texture size");
  const int gx = std::max(1, w / kStoneGrainTexels), gy = std::max(1, h / kStoneGrainTexels);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const double u = (x + 0.5) / w, v = (y + 0.5) / h;
      const double tone = fbm(u, v, seed);
      // Grain cell, with a jittered boundary so grains are not square.
      const double jx = (hash01(x, y, seed + 11) - 0.5) * 1.5;
      const double jy = (hash01(x, y, seed + 12) - 0.5) * 1.5;
      const int cx = ((static_cast<int>(std::floor((x + jx) / kStoneGrainTexels)) % gx) + gx) % gx;
      const int cy = ((static_cast<int>(std::floor((y + jy) / kStoneGrainTexels)) % gy) + gy) % gy;
      const double g = hash01(cx, cy, seed + 7);
      const double fleck = hash01(x, y, seed + 13);
      double grey;
      double warm = 0.0;  // feldspar is a little warm
      if (g > 0.96) {
        grey = 0.38 + 0.10 * fleck;
      } else if (g > 0.82) {
        grey = 0.21 + 0.05 * fleck;
        warm = 0.015;
      } else {
        grey = 0.10 + 0.03 * fleck;
      }
      grey *= 0.85 + 0.30 * tone;
      std::uint8_t* p = rgb.data() + (static_cast<std::size_t>(y) * w + x) * 3;
      auto to8 = [](double c) {
        return static_cast<std::uint8_t>(std::clamp(std::lround(c * 255.0), 0L, 255L));
      };
      p[0] = to8(grey + warm);
      p[1] = to8(grey);
      p[2] = to8(grey + 0.01);
    }
  }
}

}  // namespace fssim
