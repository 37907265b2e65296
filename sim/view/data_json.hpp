#pragma once
// The page's data format on the wire (docs/VIEWER.md, "Data format"), shared by the static page
// (view_data.cpp) and the live feed (live_server.cpp): numeric arrays as base64 strings of
// little-endian float64 (times) or float32 (values), frames and plots as JSON objects.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/view/plots.hpp"
#include "fssim/view/scene.hpp"

namespace fssim::view {

/// Base64 (RFC 4648, padded) of `n` bytes.
std::string base64(const unsigned char* p, std::size_t n);
/// Little-endian float32 / float64 bytes of `v`, base64 (x86 and ARM are little-endian).
std::string f32(const std::vector<float>& v);
std::string f32(const std::vector<double>& v);  ///< rounded to float32
std::string f64(const std::vector<double>& v);

/// One plot: id, title, unit, source, shown, labels, source_rows, t (f64), y (f32 per label).
nlohmann::ordered_json plotJson(const Plot& p);
/// Frames: count, stride, source_rows, bodies, sites, camera_count, t, pose, site_pos,
/// camera_pose, ghost (null when there is none).
nlohmann::ordered_json framesJson(const FrameSet& f, int source_rows);

}  // namespace fssim::view
