#include "fssim/scenario/render_request.hpp"

#include <fmt/format.h>

#include <cmath>

namespace fssim {

CameraSpec CameraSpec::named(std::string name) {
  CameraSpec c;
  c.name = std::move(name);
  return c;
}

CameraSpec CameraSpec::free(const Eigen::Vector3d& lookat, double distance, double azimuth_deg,
                            double elevation_deg) {
  CameraSpec c;
  c.name.clear();
  c.lookat = lookat;
  c.distance = distance;
  c.azimuth_deg = azimuth_deg;
  c.elevation_deg = elevation_deg;
  return c;
}

std::string CameraSpec::describe() const {
  if (!isFree()) return name;
  return fmt::format("free(lookat {} {} {}, distance {}, azimuth {}, elevation {})", lookat.x(),
                     lookat.y(), lookat.z(), distance, azimuth_deg, elevation_deg);
}

namespace {

// Rounding guard when counting frames in a span [frames].
constexpr double kFrameCountEps = 1e-9;

void checkSize(int v, const YAML::Node& at, const YamlCtx& ctx) {
  if (v < kMinRenderSize || v > kMaxRenderSize)
    ctx.fail(at, fmt::format("must be between {} and {} pixels, got {}", kMinRenderSize,
                             kMaxRenderSize, v));
}

CameraSpec parseCamera(const YAML::Node& n, const YamlCtx& ctx) {
  if (n.IsScalar()) {
    const std::string name = readString(n, ctx);
    if (name.empty()) ctx.fail(n, "camera name is empty");
    return CameraSpec::named(name);
  }
  checkMap(n, ctx, {"lookat", "distance", "azimuth_deg", "elevation_deg"}, {"lookat", "distance"});
  const CameraSpec def;
  return CameraSpec::free(readVector3(n["lookat"], ctx / "lookat"),
                          readPositive(n["distance"], ctx / "distance"),
                          readDoubleOr(n, "azimuth_deg", ctx, def.azimuth_deg),
                          readDoubleOr(n, "elevation_deg", ctx, def.elevation_deg));
}

OverlayOptions parseOverlays(const YAML::Node& n, const YamlCtx& ctx) {
  checkMap(n, ctx, {"time", "base_trail", "ee_trail", "ghost"});
  OverlayOptions o;
  if (n["time"]) o.time = readBool(n["time"], ctx / "time");
  if (n["base_trail"]) o.base_trail = readBool(n["base_trail"], ctx / "base_trail");
  if (n["ee_trail"]) o.ee_trail = readBool(n["ee_trail"], ctx / "ee_trail");
  if (n["ghost"]) o.ghost = readBool(n["ghost"], ctx / "ghost");
  return o;
}

std::string defaultName(const RenderRequest& r) {
  const std::string cam = r.camera.isFree() ? "free" : r.camera.name;
  return fmt::format("{}_{}", r.kind == RenderKind::Still ? "still" : "video", cam);
}

}  // namespace

int RenderRequest::frameCount(double t_end_resolved) const {
  const double span = t_end_resolved - t_begin;
  if (span < 0) return 0;
  return static_cast<int>(std::floor(span * fps + kFrameCountEps)) + 1;
}

RenderRequest parseRenderRequest(const YAML::Node& n, const YamlCtx& ctx) {
  checkMap(n, ctx,
           {"kind", "name", "times", "span", "width", "height", "fps", "camera", "overlays"},
           {"kind"});
  RenderRequest r;
  r.file = ctx.file;
  r.line = YamlCtx::line(n);
  r.kind = readChoice(n["kind"], ctx / "kind", {"still", "video"}) == "still" ? RenderKind::Still
                                                                              : RenderKind::Video;
  if (n["camera"]) r.camera = parseCamera(n["camera"], ctx / "camera");
  if (n["width"]) {
    r.width = readInt(n["width"], ctx / "width");
    checkSize(r.width, n["width"], ctx / "width");
  }
  if (n["height"]) {
    r.height = readInt(n["height"], ctx / "height");
    checkSize(r.height, n["height"], ctx / "height");
  }
  if (n["overlays"]) r.overlays = parseOverlays(n["overlays"], ctx / "overlays");

  if (r.kind == RenderKind::Still) {
    for (const char* k : {"span", "fps"}) {
      if (n[k]) (ctx / k).fail(n[k], "only videos take this key (kind: video)");
    }
    const YAML::Node t = n["times"];
    const YamlCtx tc = ctx / "times";
    if (!t) ctx.fail(n, "a still needs 'times' (simulated times [s])");
    if (t.IsScalar()) {
      r.times.push_back(readNonNegative(t, tc));
    } else if (t.IsSequence() && t.size() > 0) {
      for (std::size_t i = 0; i < t.size(); ++i) r.times.push_back(readNonNegative(t[i], tc[i]));
    } else {
      tc.fail(t, "expected a time or a non-empty list of times [s]");
    }
  } else {
    if (n["times"]) (ctx / "times").fail(n["times"], "only stills take this key (kind: still)");
    if (n["span"]) {
      const YamlCtx sc = ctx / "span";
      const Eigen::VectorXd s = readVector(n["span"], sc, 2);
      if (s[0] < 0) sc.fail(n["span"], "the span must not start before t = 0");
      if (!(s[1] > s[0])) sc.fail(n["span"], "the span must end after it starts");
      r.t_begin = s[0];
      r.t_end = s[1];
    }
    if (n["fps"]) {
      r.fps = readPositive(n["fps"], ctx / "fps");
      if (r.fps > kMaxFps)
        (ctx / "fps").fail(n["fps"], fmt::format("at most {} frames/s", kMaxFps));
    }
    for (const char* k : {"width", "height"}) {
      const int v = std::string(k) == "width" ? r.width : r.height;
      if (v % 2) (ctx / k).fail(n[k] ? n[k] : n, "a video needs an even size (yuv420p)");
    }
  }
  r.name = n["name"] ? readString(n["name"], ctx / "name") : defaultName(r);
  if (r.name.empty() || r.name.find('/') != std::string::npos || r.name.front() == '.')
    (ctx / "name").fail(n["name"], "must be a plain file stem (no '/', not starting with '.')");
  return r;
}

std::vector<RenderRequest> parseRenderRequests(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of render requests");
  std::vector<RenderRequest> out;
  for (std::size_t i = 0; i < n.size(); ++i) out.push_back(parseRenderRequest(n[i], ctx[i]));
  return out;
}

void validateRenderRequest(const RenderRequest& r) {
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw InputError(r.file, r.line, key, msg);
  };
  for (const auto& [key, v] :
       {std::pair<const char*, int>{"width", r.width}, {"height", r.height}}) {
    if (v < kMinRenderSize || v > kMaxRenderSize)
      fail(key, fmt::format("must be between {} and {} pixels, got {}", kMinRenderSize,
                            kMaxRenderSize, v));
    if (r.kind == RenderKind::Video && v % 2) fail(key, "a video needs an even size (yuv420p)");
  }
  if (r.kind == RenderKind::Still) {
    if (r.times.empty()) fail("times", "a still needs at least one time");
    for (double t : r.times) {
      if (!std::isfinite(t) || t < 0) fail("times", fmt::format("bad time {}", t));
    }
  } else {
    if (!(r.fps > 0) || r.fps > kMaxFps)
      fail("fps", fmt::format("must be in (0, {}], got {}", kMaxFps, r.fps));
    if (!(r.t_begin >= 0)) fail("span", "the span must not start before t = 0");
    if (r.t_end >= 0 && !(r.t_end > r.t_begin)) fail("span", "the span must end after it starts");
  }
  if (r.camera.isFree() && !(r.camera.distance > 0))
    fail("camera", "free camera distance must be positive");
  if (r.name.empty() || r.name.find('/') != std::string::npos || r.name.front() == '.')
    fail("name", "must be a plain file stem");
}

}  // namespace fssim
