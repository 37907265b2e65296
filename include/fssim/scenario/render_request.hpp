#pragma once
/// @file render_request.hpp
/// @brief A render request as written (pure description: no MuJoCo; the render part carries it
/// out) in a scenario's `render:` list (or built by the CLI):
///
///     render:
///       - kind: still                 # still | video | sheet
///         name: start                 # output stem (default: kind_camera)
///         times: [0.0, 5.0]           # still: simulated times [s], or `auto`: each
///                                     # maneuver's largest excursion and end, the run's end,
///                                     # chosen from the recorded rows (render/still_times.hpp)
///         camera: top                 # top | oblique | track | any model camera, or
///                                     # {lookat: [x,y,z], distance: d, azimuth_deg: a,
///                                     #  elevation_deg: e}
///         width: 640                  # [px]
///         height: 480
///       - kind: video
///         span: [0.0, 10.0]           # video: simulated time span [s] (default: whole run)
///         fps: 30
///         pip: track                  # a second model camera, inset at the bottom right
///         samples: 4                  # multisampling 0..16 (default 0, or fssim render's
///                                     # --video-samples); 4: the stills' anti-aliased look
///         overlays: {time: true, base_trail: true, ee_trail: true, ghost: false,
///                    events: true, guides: true}
///       - kind: sheet                 # contact sheet: one PNG `<name>.png` of `frames` frames
///         frames: 8                   # evenly spaced over the span (default: whole run),
///         columns: 4                  # tiled row by row, each with its time; width and
///         width: 1280                 # height are the whole sheet's
///         height: 480
///
/// A scenario without a `render:` key gets defaultRenderRequests() (`render: []` asks for none).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"

namespace fssim {

/// A camera: one of the model's (the generated model has `top`, `oblique`, `track`), or a free
/// camera orbiting `lookat`.
struct CameraSpec {
  std::string name = "top";  ///< model camera; empty = free camera from the fields below
  Eigen::Vector3d lookat = Eigen::Vector3d(0, 0, 0.2);  ///< [m], in I
  double distance = 3.0;                                ///< [m]
  double azimuth_deg = 90.0;                            ///< MuJoCo's azimuth [deg]
  double elevation_deg = -45.0;                         ///< [deg], negative looks down

  static CameraSpec named(std::string name);
  static CameraSpec free(const Eigen::Vector3d& lookat, double distance, double azimuth_deg,
                         double elevation_deg);
  bool isFree() const { return name.empty(); }
  /// "top", or "free(lookat 0 0 0.2, distance 3, azimuth 90, elevation -45)".
  std::string describe() const;
};

/// Which overlays are drawn.
struct OverlayOptions {
  bool time = true;        ///< simulated time in the top-left corner
  bool base_trail = true;  ///< path of the base CoM projected on the table
  bool ee_trail = true;    ///< path of every end effector (`<leaf>_ee` sites)
  bool ghost = false;      ///< translucent base at FrameOverlay::ghost
  /// Events from the recorded rows: plumes of firing thrusters (length by thrust), a red ring
  /// at every pad off the table, the wheel's speed among the figures at the bottom left.
  bool events = true;
  /// Guides: a 0.5 m scale bar and an x/y/z axes glyph on the table, a legend of the trails and
  /// the ghost (top right).
  bool guides = true;
};

enum class RenderKind { Still, Video, Sheet };

/// The most multisamples a video may ask for (`samples`, `fssim render --video-samples`).
inline constexpr int kMaxVideoSamples = 16;

struct RenderRequest {
  RenderKind kind = RenderKind::Still;
  std::string name;           ///< output stem: `<name>_t<time>.png` or `<name>.mp4`
  std::vector<double> times;  ///< still: simulated times [s]
  bool auto_times = false;    ///< still: `times: auto` (times chosen when rendering)
  int frames = 8;             ///< sheet: number of frames
  int columns = 4;            ///< sheet: frames per row
  double t_begin = 0.0;       ///< video, sheet: span [s]; t_end < 0 = the end of the run
  double t_end = -1.0;
  int width = 640;  ///< [px]; videos need even sizes
  int height = 480;
  double fps = 30.0;  ///< video frame rate [1/s]
  CameraSpec camera;
  /// Picture-in-picture: a second model camera's view (empty: none) in the bottom-right
  /// corner, a quarter of the width (stills and videos).
  std::string pip;
  /// Video: multisamples per pixel, 0..kMaxVideoSamples; -1: the job's default
  /// (RenderJobOptions::video_samples).
  int samples = -1;
  OverlayOptions overlays;
  std::string file;  ///< where the request was written, for later errors
  int line = 0;

  /// Number of frames of a video over [t_begin, t_end]: floor(span * fps + 1e-9) + 1.
  int frameCount(double t_end_resolved) const;
  /// Rows of a sheet's tiles, ceil(frames / columns), and a tile's size [px].
  int sheetRows() const { return (frames + columns - 1) / columns; }
  int tileWidth() const { return width / columns; }
  int tileHeight() const { return height / sheetRows(); }
};

inline constexpr int kMaxSheetFrames = 64;

/// The requests of a scenario without a `render:` key, attributed to `file`: stills of the
/// oblique camera at `times: auto` (name `oblique`, 640x480) and a contact sheet of 8 frames
/// over the whole run (name `sheet`, 1280x480).
std::vector<RenderRequest> defaultRenderRequests(const std::string& file);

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
