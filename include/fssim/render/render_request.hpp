#pragma once
/// @file render_request.hpp
/// @brief A render request as written in a scenario's `render:` list (or built by the CLI):
///
///     render:
///       - kind: still                 # still | video
///         name: start                 # output stem (default: kind_camera)
///         times: [0.0, 5.0]           # still: simulated times [s]
///         camera: top                 # top | oblique | track | any model camera, or
///                                     # {lookat: [x,y,z], distance: d, azimuth_deg: a,
///                                     #  elevation_deg: e}
///         width: 640                  # [px]
///         height: 480
///       - kind: video
///         span: [0.0, 10.0]           # video: simulated time span [s] (default: whole run)
///         fps: 30
///         overlays: {time: true, base_trail: true, ee_trail: true, ghost: false}

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "fssim/render/renderer.hpp"

namespace fssim {

enum class RenderKind { Still, Video };

struct RenderRequest {
  RenderKind kind = RenderKind::Still;
  std::string name;           ///< output stem: `<name>_t<time>.png` or `<name>.mp4`
  std::vector<double> times;  ///< still: simulated times [s]
  double t_begin = 0.0;       ///< video: span [s]; t_end < 0 = the end of the run
  double t_end = -1.0;
  int width = 640;  ///< [px]; videos need even sizes
  int height = 480;
  double fps = 30.0;  ///< video frame rate [1/s]
  CameraSpec camera;
  OverlayOptions overlays;
  std::string file;  ///< where the request was written, for later errors
  int line = 0;

  /// Number of frames of a video over [t_begin, t_end]: floor(span * fps + 1e-9) + 1.
  int frameCount(double t_end_resolved) const;
};

/// Size limits [px].
inline constexpr int kMinRenderSize = 16;
inline constexpr int kMaxRenderSize = 4096;
inline constexpr double kMaxFps = 240.0;

/// One request from its YAML map; every problem is an InputError naming file, line and key.
RenderRequest parseRenderRequest(const YAML::Node& n, const YamlCtx& ctx);
/// A `render:` sequence.
std::vector<RenderRequest> parseRenderRequests(const YAML::Node& n, const YamlCtx& ctx);

/// Checks the rules parseRenderRequest enforces, for a request built in code (CLI); throws
/// InputError attributed to the request's file and line.
void validateRenderRequest(const RenderRequest& r);

}  // namespace fssim
