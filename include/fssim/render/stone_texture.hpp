#pragma once
/// @file stone_texture.hpp
/// @brief The polished granite of the table as texels, made by the project (no image assets):
/// black granite with grey and white feldspar and quartz grains and a faint cloudy tone.
///
/// Texel (x, y) of a w x h texture: a tone field T = fBm of periodic value noise (4 octaves,
/// base period kStoneCloudCells cells) and a grain field: the texture is cut into cells of
/// kStoneGrainTexels texels, each cell's grain value g in [0, 1) is a hash of (cell, seed) and
/// sets its mineral: g > 0.96 pale quartz, g > 0.82 grey feldspar, else the dark matrix;
/// the grain's grey level is modulated by T and a per-texel hash. The field is periodic in x
/// and y (tiles seamlessly). Same (w, h, seed) -> same bytes.

#include <cstdint>
#include <span>

namespace fssim {

inline constexpr int kStoneGrainTexels = 3;  ///< [texels] grain cell size
inline constexpr int kStoneCloudCells = 4;   ///< cloud period: cells across the texture

/// Fills `rgb` (w * h * 3 bytes, row-major) with the stone. Throws std::invalid_argument when
/// the span has the wrong size or w, h < 1.
void paintPolishedGranite(std::span<std::uint8_t> rgb, int w, int h, std::uint32_t seed);

}  // namespace fssim
