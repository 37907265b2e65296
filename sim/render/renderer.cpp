#include "fssim/render/renderer.hpp"

#include "fssim/render/stone_texture.hpp"
#include "render/overlay_2d.hpp"
#include "render/scene_decor.hpp"

#include <GL/gl.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>

namespace fssim {

namespace {

// Extra scene geoms beyond the model's own (sites, joints, decor) [count].
constexpr int kSceneMargin = 256;
// Trails float this far above the table so they are not z-fighting with it [m].
constexpr double kTrailLift = 0.01;
// Seed of the granite's texels: the same stone in every render.
constexpr std::uint32_t kGraniteSeed = 20160601;
// Largest multisample count accepted in RenderOptions (GL_MAX_SAMPLES may cap it lower).
constexpr int kMaxSamples = 16;
using render_detail::kBaseTrailRgba;
using render_detail::kEeTrailRgba;

int fontScaleFor(int height) {
  if (height >= 1000) return mjFONTSCALE_200;
  if (height >= 600) return mjFONTSCALE_150;
  return mjFONTSCALE_100;
}

// A polyline whose points are at least `min_step` apart, holding at most `capacity` points:
// when full, every other point is dropped, so the whole path stays, at half the resolution.
struct Trail {
  std::vector<Eigen::Vector3d> pts;
  double min_step = 0.0;
  std::size_t capacity = 0;

  void init(std::size_t cap, double step) {
    capacity = std::max<std::size_t>(cap, 2);
    min_step = step;
    pts.clear();
    pts.reserve(capacity);
  }
  void add(const Eigen::Vector3d& p) {
    if (!pts.empty() && (p - pts.back()).norm() < min_step) return;
    if (pts.size() == capacity) {
      // Decimate in place: keep points 0, 2, 4, ... (no allocation: capacity is reserved).
      std::size_t k = 0;
      for (std::size_t i = 0; i < pts.size(); i += 2) pts[k++] = pts[i];
      pts.resize(k);
    }
    pts.push_back(p);
  }
};

// The model's `granite` 2D texture, if any, painted as polished stone.
void paintStoneTextures(mjModel* m) {
  const int id = mj_name2id(m, mjOBJ_TEXTURE, "granite");
  if (id < 0 || m->tex_type[id] != mjTEXTURE_2D) return;
  const int w = m->tex_width[id], h = m->tex_height[id];
  // Painted once per size (every renderer of a run shares the stone).
  static std::mutex mu;
  static std::map<std::pair<int, int>, std::vector<std::uint8_t>> cache;
  std::lock_guard<std::mutex> lock(mu);
  std::vector<std::uint8_t>& texels = cache[{w, h}];
  if (texels.empty()) {
    texels.resize(static_cast<std::size_t>(w) * h * 3);
    paintPolishedGranite(texels, w, h, kGraniteSeed);
  }
  std::copy(texels.begin(), texels.end(), m->tex_rgb + m->tex_adr[id]);
}

}  // namespace

struct Renderer::Impl {
  void findOverlayTargets(const CompiledModel& cm, const RenderOptions& opt);
  void makeGlContext(const mjModel* m, const RenderOptions& opt);

  std::shared_ptr<OffscreenGl> gl;
  mjvScene scn;
  mjvCamera cam;
  mjvOption vopt;
  mjrContext con;
  mjrRect viewport{0, 0, 0, 0};
  std::vector<unsigned char> bottom_up;  // mjr_readPixels output: row 0 at the bottom
  explicit Impl(const CompiledModel& cm) : decor(cm) {}
  render_detail::DecorTargets decor;
  std::vector<int> ee_sites;
  Trail base_trail;
  std::vector<Trail> ee_trails;
  bool scene_made = false;
  bool context_made = false;
  int samples = 0;  // multisamples of the offscreen buffer

  ~Impl() {
    if (context_made) mjr_freeContext(&con);
    if (scene_made) mjv_freeScene(&scn);
  }

  // Trails are drawn with OpenGL directly, one strip each, after mjr_render and into the same
  // (depth-tested) framebuffer: as scene geoms every segment would be a separate draw in each
  // of MuJoCo's passes (shadow, main), which the software rasteriser pays dearly for. The
  // projection and view are rebuilt from the scene's camera as mjr_render does.
  //
  // A strip is a ribbon of triangles of constant width in pixels, built in clip space (each
  // point offset across the trail's on-screen direction, at the point's own depth): it covers
  // the pixels a wide line would, but is multisampled like any triangle. (Mesa's software
  // rasteriser draws multisampled strips of short line segments as dashes, and its smooth
  // lines never reach full opacity on segments a pixel long.)
  void drawTrails(const RenderOptions& opt) {
    const mjvGLCamera cam = mjv_averageCamera(scn.camera, scn.camera + 1);
    const Eigen::Matrix4d clip_of_world = clipOfWorld(cam, viewport);
    const double half_px = 0.5 * std::max(2.0, opt.height / 160.0);
    glPushAttrib(GL_ALL_ATTRIB_BITS);
    glMatrixMode(GL_PROJECTION);
    glPushMatrix();
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glPushMatrix();
    glLoadIdentity();
    glViewport(viewport.left, viewport.bottom, viewport.width, viewport.height);
    glDisable(GL_LIGHTING);
    glDisable(GL_TEXTURE_2D);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    // Over the geometry: a base trail under the base box, an end-effector path behind a link
    // stay visible.
    glDisable(GL_DEPTH_TEST);
    glDepthMask(GL_FALSE);
    const double near = cam.frustum_near;
    if (opt.overlays.base_trail)
      drawStrip(base_trail, kBaseTrailRgba, clip_of_world, viewport, near, half_px);
    if (opt.overlays.ee_trail) {
      for (const Trail& tr : ee_trails)
        drawStrip(tr, kEeTrailRgba, clip_of_world, viewport, near, half_px);
    }
    glPopMatrix();
    glMatrixMode(GL_PROJECTION);
    glPopMatrix();
    glMatrixMode(GL_MODELVIEW);
    glPopAttrib();
  }

  // Time, figures and legend (overlay_2d.hpp), over everything else.
  void drawText(const mjData* d, const RenderOptions& opt, const FrameOverlay& ov,
                int pads_off) {
    const OverlayOptions& o = opt.overlays;
    if (o.time) render_detail::drawTime(&con, viewport, ov.time);
    if (o.events) {
      render_detail::Figures f;
      const int b = decor.base_body;
      if (b >= 0) {
        f.have_base = true;
        f.base_x = d->xipos[3 * b];
        f.base_y = d->xipos[3 * b + 1];
        f.base_yaw = std::atan2(d->xmat[9 * b + 3], d->xmat[9 * b]);
      }
      f.wheel_speed = ov.wheel_speed;
      f.pads_off = pads_off;
      render_detail::drawFigures(&con, viewport, f);
    }
    if (!o.guides) return;
    render_detail::LegendEntry e[5];
    int n = 0;
    if (o.base_trail && decor.base_body >= 0) e[n++] = {kBaseTrailRgba, "base CoM path"};
    if (o.ee_trail && !ee_sites.empty()) e[n++] = {kEeTrailRgba, "end-effector path"};
    if (o.ghost) e[n++] = {render_detail::kGhostRgba, "analytic model (ghost)"};
    if (o.events && !decor.thruster_sites.empty())
      e[n++] = {render_detail::kPlumeSheathRgba, "thruster plume"};
    if (o.events && !ov.rule_marks.empty())
      e[n++] = {render_detail::kRuleRgba, "joint-limit rule acted"};
    render_detail::drawLegend(&con, viewport, e, n);
  }

  // World -> clip space of the scene's camera: glFrustum's projection times the view (rows s,
  // u, -fwd and translation -R pos), as mjr_render builds them.
  static Eigen::Matrix4d clipOfWorld(const mjvGLCamera& cam, const mjrRect& vp) {
    const double W = vp.width, H = vp.height;
    const double n = cam.frustum_near, f = cam.frustum_far;
    const double t = cam.frustum_top, b = cam.frustum_bottom;
    const double half_w = 0.5 * (t - b) * W / H;
    const double l = cam.frustum_center - half_w, r = cam.frustum_center + half_w;
    const Eigen::Vector3d fwd =
        Eigen::Vector3d(cam.forward[0], cam.forward[1], cam.forward[2]).normalized();
    const Eigen::Vector3d up(cam.up[0], cam.up[1], cam.up[2]);
    const Eigen::Vector3d sv = fwd.cross(up).normalized();
    const Eigen::Vector3d uv = sv.cross(fwd);
    const Eigen::Vector3d pos(cam.pos[0], cam.pos[1], cam.pos[2]);
    Eigen::Matrix4d view = Eigen::Matrix4d::Identity();
    view.block<1, 3>(0, 0) = sv.transpose();
    view.block<1, 3>(1, 0) = uv.transpose();
    view.block<1, 3>(2, 0) = -fwd.transpose();
    view.block<3, 1>(0, 3) = -view.block<3, 3>(0, 0) * pos;
    Eigen::Matrix4d proj = Eigen::Matrix4d::Zero();
    proj(0, 0) = 2 * n / (r - l);
    proj(0, 2) = (r + l) / (r - l);
    proj(1, 1) = 2 * n / (t - b);
    proj(1, 2) = (t + b) / (t - b);
    proj(2, 2) = -(f + n) / (f - n);
    proj(2, 3) = -2 * f * n / (f - n);
    proj(3, 2) = -1;
    return proj * view;
  }

  // One trail as a ribbon `half_px` pixels either side of its on-screen path. Points at or
  // behind the near plane end the ribbon; it resumes in front again.
  static void drawStrip(const Trail& tr, const float rgba[4], const Eigen::Matrix4d& clip_of_world,
                        const mjrRect& vp, double near, double half_px) {
    const std::size_t np = tr.pts.size();
    if (np < 2) return;
    const double W = vp.width, H = vp.height;
    glColor4fv(rgba);
    auto clip = [&](std::size_t i) {
      return Eigen::Vector4d(clip_of_world * tr.pts[i].homogeneous());
    };
    // On-screen position [px] of a clip-space point in front of the camera.
    auto screen = [&](const Eigen::Vector4d& c) {
      return Eigen::Vector2d(0.5 * W * c.x() / c.w(), 0.5 * H * c.y() / c.w());
    };
    Eigen::Vector2d across(0, 1);  // unit normal of the trail on screen, last good one
    bool open = false;
    for (std::size_t i = 0; i < np; ++i) {
      const Eigen::Vector4d c = clip(i);
      const Eigen::Vector4d c0 = clip(i > 0 ? i - 1 : i), c1 = clip(i + 1 < np ? i + 1 : i);
      if (c.w() < near || c0.w() < near || c1.w() < near) {
        if (open) glEnd();
        open = false;
        continue;
      }
      const Eigen::Vector2d dir = screen(c1) - screen(c0);
      if (dir.norm() > 1e-9) across = Eigen::Vector2d(-dir.y(), dir.x()).normalized();
      // Offset of half_px pixels in normalised device coordinates, times w in clip space.
      const double ox = across.x() * half_px * 2.0 / W * c.w();
      const double oy = across.y() * half_px * 2.0 / H * c.w();
      if (!open) glBegin(GL_TRIANGLE_STRIP);
      open = true;
      glVertex4d(c.x() + ox, c.y() + oy, c.z(), c.w());
      glVertex4d(c.x() - ox, c.y() - oy, c.z(), c.w());
    }
    if (open) glEnd();
  }
};

namespace {

// A model camera by name, or a free camera.
mjvCamera makeCamera(const CompiledModel& cm, const CameraSpec& spec) {
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  if (spec.isFree()) {
    if (!(spec.distance > 0))
      throw std::invalid_argument("Renderer: free camera distance must be positive");
    cam.type = mjCAMERA_FREE;
    for (int k = 0; k < 3; ++k) cam.lookat[k] = spec.lookat[k];
    cam.distance = spec.distance;
    cam.azimuth = spec.azimuth_deg;
    cam.elevation = spec.elevation_deg;
    return cam;
  }
  const int id = cm.cameraId(spec.name);
  if (id < 0) {
    const mjModel* m = cm.mj();
    std::string names;
    for (int c = 0; c < m->ncam; ++c) {
      if (c) names += ", ";
      names += mj_id2name(m, mjOBJ_CAMERA, c);
    }
    throw std::invalid_argument(fmt::format("no camera '{}' in the model (cameras: {})", spec.name,
                                            names.empty() ? "none" : names));
  }
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = id;
  return cam;
}

}  // namespace

// What the trails follow: the base body (decor), the end-effector sites.
void Renderer::Impl::findOverlayTargets(const CompiledModel& cm, const RenderOptions& opt) {
  ee_sites = cm.index().ee_site;
  const std::size_t cap = static_cast<std::size_t>(std::max(opt.trail_capacity, 2));
  base_trail.init(cap, opt.trail_min_step);
  ee_trails.resize(ee_sites.size());
  for (auto& t : ee_trails) t.init(cap, opt.trail_min_step);
}

// GL resources. The offscreen buffer's size and multisampling come from the request (at least
// the model's buffer size).
// Segmentation colours must not be blended at edges: no multisampling.
void Renderer::Impl::makeGlContext(const mjModel* m, const RenderOptions& opt) {
  GLint max_samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  const int want =
      opt.segmentation ? 0 : (opt.samples < 0 ? m->vis.quality.offsamples : opt.samples);
  const int n_samples = std::min(want, std::max<int>(max_samples, 0));
  mjr_defaultContext(&con);
  // A copy for the GL resources: its buffer size and samples as requested, the granite's texels
  // painted (stone_texture.hpp); the simulation's model is never changed.
  mjModel* copy = mj_copyModel(nullptr, m);
  copy->vis.global.offwidth = std::max(opt.width, m->vis.global.offwidth);
  copy->vis.global.offheight = std::max(opt.height, m->vis.global.offheight);
  copy->vis.quality.offsamples = n_samples;
  paintStoneTextures(copy);
  mjr_makeContext(copy, &con, fontScaleFor(opt.height));
  context_made = true;
  samples = n_samples;
  mj_deleteModel(copy);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  if (con.currentBuffer != mjFB_OFFSCREEN)
    throw std::runtime_error("the GL context has no offscreen framebuffer for MuJoCo");
  viewport = mjrRect{0, 0, opt.width, opt.height};
  bottom_up.assign(static_cast<std::size_t>(opt.width) * opt.height * 3, 0);
}

Renderer::Renderer(const CompiledModel& cm, RenderOptions opt, std::shared_ptr<OffscreenGl> gl)
    : m_(cm.mj()), opt_(std::move(opt)), impl_(std::make_unique<Impl>(cm)) {
  if (opt_.width <= 0 || opt_.height <= 0 || opt_.width > 8192 || opt_.height > 8192)
    throw std::invalid_argument(
        fmt::format("Renderer: bad image size {}x{}", opt_.width, opt_.height));
  if (opt_.samples < -1 || opt_.samples > kMaxSamples)
    throw std::invalid_argument(
        fmt::format("Renderer: bad multisample count {} (-1 for the model's, 0..{})", opt_.samples,
                    kMaxSamples));
  Impl& I = *impl_;
  I.gl = gl ? std::move(gl) : OffscreenGl::shared();
  I.gl->makeCurrent();
  I.cam = makeCamera(cm, opt_.camera);
  I.findOverlayTargets(cm, opt_);

  // Options: no frames or labels; the model's groups decide what is shown.
  mjv_defaultOption(&I.vopt);
  I.vopt.frame = mjFRAME_NONE;
  I.vopt.label = mjLABEL_NONE;

  // Scene with room for the model, the trails and the ghost.
  const int max_geom = m_->ngeom + m_->nsite + m_->njnt + m_->nbody + m_->ncam + m_->nlight +
                       static_cast<int>(I.decor.base_geoms.size()) +
                       2 * static_cast<int>(I.decor.thruster_sites.size()) +
                       static_cast<int>(I.decor.pad_sites.size()) +
                       static_cast<int>(I.decor.link_joints.size()) + kSceneMargin;
  mjv_defaultScene(&I.scn);
  mjv_makeScene(m_, &I.scn, max_geom);
  I.scene_made = true;
  if (opt_.segmentation) {
    I.scn.flags[mjRND_SEGMENT] = 1;
    I.scn.flags[mjRND_IDCOLOR] = 1;
  }
  I.makeGlContext(m_, opt_);
}

Renderer::~Renderer() = default;

Image Renderer::renderFrame(const mjData* d, const FrameOverlay& overlay) {
  Image out(opt_.width, opt_.height);
  renderFrame(d, overlay, out);
  return out;
}

void Renderer::renderFrame(const mjData* d, const FrameOverlay& overlay, Image& out) {
  Impl& I = *impl_;
  if (out.width != opt_.width || out.height != opt_.height) out = Image(opt_.width, opt_.height);

  // Abstract scene from the state (mjv_updateScene only reads the mjData; its signature is not
  // const-correct).
  mjv_updateScene(m_, const_cast<mjData*>(d), &I.vopt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
  // This renderer's framebuffer: another renderer's context may have been made since.
  mjr_setBuffer(mjFB_OFFSCREEN, &I.con);
  if (opt_.overlays.ghost && overlay.ghost)
    render_detail::addGhost(I.decor, m_, overlay.ghost->p_I_B, overlay.ghost->q_IB, I.scn);
  int pads_off = 0;
  if (opt_.overlays.events) {
    render_detail::addPlumes(I.decor, d, overlay.thrust, I.scn);
    pads_off = render_detail::addPadsOffTable(I.decor, d, I.scn);
    render_detail::addRuleMarks(I.decor, d, overlay.rule_marks, I.scn);
  }
  if (opt_.overlays.guides && !opt_.segmentation) render_detail::addGuides(I.decor, I.scn);
  if (opt_.segmentation) {
    // Segment id = scene geom index, so segmentOfGeom() can map pixels back to model geoms.
    for (int i = 0; i < I.scn.ngeom; ++i) I.scn.geoms[i].segid = i;
  }

  mjr_render(I.viewport, &I.scn, &I.con);
  if (!opt_.segmentation) {
    if (opt_.overlays.base_trail || opt_.overlays.ee_trail) I.drawTrails(opt_);
    I.drawText(d, opt_, overlay, pads_off);
  }
  mjr_readPixels(I.bottom_up.data(), nullptr, I.viewport, &I.con);

  // OpenGL rows run bottom-up; images run top-down.
  const std::size_t row = static_cast<std::size_t>(opt_.width) * 3;
  for (int y = 0; y < opt_.height; ++y)
    std::memcpy(out.rgb.data() + y * row, I.bottom_up.data() + (opt_.height - 1 - y) * row, row);
}

void Renderer::recordTrail(const mjData* d) {
  Impl& I = *impl_;
  if (I.decor.base_body >= 0) {
    const mjtNum* p = d->xipos + 3 * I.decor.base_body;  // base CoM, dropped onto the table
    I.base_trail.add(Eigen::Vector3d(p[0], p[1], kTrailLift));
  }
  for (std::size_t k = 0; k < I.ee_sites.size(); ++k) {
    const mjtNum* p = d->site_xpos + 3 * I.ee_sites[k];
    I.ee_trails[k].add(Eigen::Vector3d(p[0], p[1], p[2]));
  }
}

void Renderer::clearTrails() {
  impl_->base_trail.pts.clear();
  for (auto& t : impl_->ee_trails) t.pts.clear();
}

int Renderer::baseTrailSize() const { return static_cast<int>(impl_->base_trail.pts.size()); }
int Renderer::eeTrailSize(int k) const {
  return static_cast<int>(impl_->ee_trails.at(k).pts.size());
}
int Renderer::numEeTrails() const { return static_cast<int>(impl_->ee_trails.size()); }
int Renderer::samples() const { return impl_->samples; }

int Renderer::segmentId(const std::uint8_t* rgb) {
  return static_cast<int>(rgb[0]) + 256 * static_cast<int>(rgb[1]) +
         65536 * static_cast<int>(rgb[2]) - 1;
}

int Renderer::segmentOfGeom(int geom_id) const {
  const mjvScene& s = impl_->scn;
  for (int i = 0; i < s.ngeom; ++i) {
    if (s.geoms[i].objtype == mjOBJ_GEOM && s.geoms[i].objid == geom_id) return s.geoms[i].segid;
  }
  return -1;
}

}  // namespace fssim
