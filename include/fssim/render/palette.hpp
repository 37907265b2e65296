#pragma once
/// @file palette.hpp
/// @brief The one colour table of what fssim draws besides the model's own geoms (whose colours
/// and materials come from the testbed file through the generated MJCF): trails, the analytic
/// ghost, events (plumes, pads off the table, the joint-limit rule) and guides. The offscreen
/// renderer (sim/render) draws with it; the viewer page reads it from its scene JSON
/// (`palette`, fssim/view/scene.hpp), so stills, videos and the page agree.
///
/// Each entry is RGBA in [0, 1] (alpha < 1: translucent).

#include <array>

namespace fssim::palette {

using Rgba = std::array<float, 4>;

inline constexpr Rgba kBaseTrail = {0.98f, 0.78f, 0.18f, 1.0f};    ///< base CoM path (amber)
inline constexpr Rgba kEeTrail = {0.20f, 0.92f, 0.40f, 1.0f};      ///< end-effector path (green)
inline constexpr Rgba kGhost = {0.35f, 0.75f, 1.0f, 0.35f};        ///< analytic model (blue)
inline constexpr Rgba kPlumeSheath = {0.55f, 0.80f, 1.0f, 0.35f};  ///< thruster plume, outside
inline constexpr Rgba kPlumeCore = {0.95f, 0.98f, 1.0f, 0.85f};    ///< thruster plume, core
inline constexpr Rgba kPadOff = {0.95f, 0.10f, 0.10f, 0.9f};       ///< ring: pad off the table
inline constexpr Rgba kRule = {1.0f, 0.15f, 0.75f, 0.95f};         ///< ball: 85 deg rule acted

/// Every entry with its name in the scene JSON, in this order.
struct Named {
  const char* name;
  const Rgba* rgba;
};
inline constexpr std::array<Named, 7> kAll = {{{"base_trail", &kBaseTrail},
                                               {"ee_trail", &kEeTrail},
                                               {"ghost", &kGhost},
                                               {"plume_sheath", &kPlumeSheath},
                                               {"plume_core", &kPlumeCore},
                                               {"pad_off", &kPadOff},
                                               {"rule", &kRule}}};

}  // namespace fssim::palette
