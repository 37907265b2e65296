#pragma once
/// @file renderer.hpp
/// @brief Offscreen frames of a MuJoCo model with overlays that make the physics visible: the
/// simulated time, the paths of the base and of the end effectors as trails on the table, and
/// a translucent ghost of a second base pose (the analytic model's, for the compare tool);
/// events (plumes of firing thrusters, pads off the table, the wheel's speed, the joint-limit
/// rule refusing a command) and guides (scale
/// bar, axes glyph, legend).
///
/// Uses MuJoCo's renderer (mjv_updateScene, mjr_render, mjr_readPixels) on the shared OSMesa
/// context (fssim/render/gl_context.hpp). The ghost is extra geoms added to the abstract scene;
/// trails are ribbons of constant width in pixels, drawn with OpenGL after mjr_render into the
/// same buffer over the geometry (never hidden by it). Plumes, pad markers, the scale bar and the
/// axes glyph are scene geoms (sim/render/scene_decor.hpp); text and legend are drawn last.

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/render/gl_context.hpp"
#include "fssim/render/image.hpp"
#include "fssim/scenario/render_request.hpp"

namespace fssim {

struct RenderOptions {
  int width = 640;
  int height = 480;
  CameraSpec camera;
  OverlayOptions overlays;
  /// Segmentation colours instead of shading: pixel (r + 256 g + 65536 b) - 1 is the index of
  /// the scene geom seen there, -1 for background (see Renderer::segmentId). For tests/masks.
  bool segmentation = false;
  /// Multisamples (anti-aliasing) of the offscreen buffer: -1 = the model's
  /// `visual/quality/offsamples`, else 0..16, capped at what the GL offers. Costs frame time in
  /// software rendering (4 samples about doubles it). Segmentation always uses 0.
  int samples = -1;
  int trail_capacity = 2048;      ///< points kept per trail; when full, every other is dropped
  double trail_min_step = 0.004;  ///< [m] a trail point is added once the point moved this far
};

/// A base pose in I (the ghost): position of the base body and its orientation.
struct BasePose {
  Eigen::Vector3d p_I_B = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_IB = Eigen::Quaterniond::Identity();
};

/// What changes from frame to frame besides the mjData.
struct FrameOverlay {
  double time = 0.0;              ///< [s] shown when OverlayOptions::time
  std::optional<BasePose> ghost;  ///< drawn when OverlayOptions::ghost and set
  /// Thrust per thruster of the testbed (its order) [N], drawn as plumes when
  /// OverlayOptions::events; empty: none firing. Not owned.
  std::span<const double> thrust;
  /// Reaction wheel speed relative to the base [rad/s], shown when OverlayOptions::events and
  /// finite.
  double wheel_speed = std::numeric_limits<double>::quiet_NaN();
  /// Per link of the testbed (its order): nonzero where the firmware's joint-limit rule (85 deg)
  /// has just refused a command or stopped the link, drawn as a ball over that joint when
  /// OverlayOptions::events. Non-empty also puts the rule in the legend. Not owned.
  std::span<const std::uint8_t> rule_marks;
};

/// Renders frames of one model with one camera at one size. Construction makes the MuJoCo
/// scene and GL resources (not cheap: fonts, textures, shadow map); renderFrame is the hot path
/// and allocates nothing when given an Image of the right size.
class Renderer {
 public:
  /// Renders `cm` (which must outlive the Renderer). Throws std::invalid_argument for an
  /// unknown camera, a bad size or sample count, std::runtime_error when GL fails. `gl`
  /// defaults to OffscreenGl::shared().
  Renderer(const CompiledModel& cm, RenderOptions opt, std::shared_ptr<OffscreenGl> gl = nullptr);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Renders the state in `d` (kinematics and camera poses must be current: mj_forward or
  /// mj_kinematics + mj_comPos + mj_camlight).
  Image renderFrame(const mjData* d, const FrameOverlay& overlay);
  /// As above into `out`, reusing its storage.
  void renderFrame(const mjData* d, const FrameOverlay& overlay, Image& out);

  /// Appends the current base and end-effector positions (kinematics current in `d`) to the
  /// trails. Call it for every recorded sample, also between rendered frames.
  void recordTrail(const mjData* d);
  void clearTrails();
  /// Number of points in the base trail, and in end-effector trail k.
  int baseTrailSize() const;
  int eeTrailSize(int k) const;
  int numEeTrails() const;
  /// Multisamples of the offscreen buffer in use (RenderOptions::samples resolved and capped).
  int samples() const;

  /// Scene geom index drawn at a segmentation colour (see RenderOptions::segmentation), or -1.
  static int segmentId(const std::uint8_t* rgb);
  /// The segmentation index of model geom `geom_id` in the last rendered frame, or -1.
  int segmentOfGeom(int geom_id) const;

  const RenderOptions& options() const { return opt_; }
  const mjModel* model() const { return m_; }

 private:
  struct Impl;
  const mjModel* m_;
  RenderOptions opt_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fssim
