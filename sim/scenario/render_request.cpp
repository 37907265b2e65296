#include "fssim/scenario/render_request.hpp"

#include <fmt/format.h>

#include <algorithm>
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
  checkMap(n, ctx, {"time", "base_trail", "ee_trail", "ghost", "events", "guides"});
  OverlayOptions o;
  if (n["time"]) o.time = readBool(n["time"], ctx / "time");
  if (n["base_trail"]) o.base_trail = readBool(n["base_trail"], ctx / "base_trail");
  if (n["ee_trail"]) o.ee_trail = readBool(n["ee_trail"], ctx / "ee_trail");
  if (n["ghost"]) o.ghost = readBool(n["ghost"], ctx / "ghost");
  if (n["events"]) o.events = readBool(n["events"], ctx / "events");
  if (n["guides"]) o.guides = readBool(n["guides"], ctx / "guides");
  return o;
}

std::string defaultName(const RenderRequest& r) {
  const std::string cam = r.camera.isFree() ? "free" : r.camera.name;
  const char* kind =
      r.kind == RenderKind::Still ? "still" : r.kind == RenderKind::Video ? "video" : "sheet";
  return fmt::format("{}_{}", kind, cam);
}

}  // namespace

int RenderRequest::frameCount(double t_end_resolved) const {
  const double span = t_end_resolved - t_begin;
  if (span < 0) return 0;
  return static_cast<int>(std::floor(span * fps + kFrameCountEps)) + 1;
}

namespace {

RenderKind parseKind(const YAML::Node& n, const YamlCtx& ctx) {
  const std::string k = readChoice(n, ctx, {"still", "video", "sheet"});
  return k == "still" ? RenderKind::Still : k == "video" ? RenderKind::Video : RenderKind::Sheet;
}

void parseStillTimes(const YAML::Node& n, const YamlCtx& ctx, RenderRequest& r) {
  const YAML::Node t = n["times"];
  const YamlCtx tc = ctx / "times";
  if (!t) ctx.fail(n, "a still needs 'times' (simulated times [s], or auto)");
  if (t.IsScalar() && t.Scalar() == "auto") {
    r.auto_times = true;
  } else if (t.IsScalar()) {
    r.times.push_back(readNonNegative(t, tc));
  } else if (t.IsSequence() && t.size() > 0) {
    for (std::size_t i = 0; i < t.size(); ++i) r.times.push_back(readNonNegative(t[i], tc[i]));
  } else {
    tc.fail(t, "expected a time, a non-empty list of times [s], or auto");
  }
}

void parseSpan(const YAML::Node& n, const YamlCtx& ctx, RenderRequest& r) {
  if (!n["span"]) return;
  const YamlCtx sc = ctx / "span";
  const Eigen::VectorXd s = readVector(n["span"], sc, 2);
  if (s[0] < 0) sc.fail(n["span"], "the span must not start before t = 0");
  if (!(s[1] > s[0])) sc.fail(n["span"], "the span must end after it starts");
  r.t_begin = s[0];
  r.t_end = s[1];
}

// Keys that only some kinds take.
void rejectForeignKeys(const YAML::Node& n, const YamlCtx& ctx, RenderKind kind) {
  auto only = [&](const char* k, bool ok, const char* who) {
    if (n[k] && !ok) (ctx / k).fail(n[k], fmt::format("only {} take this key", who));
  };
  only("times", kind == RenderKind::Still, "stills (kind: still)");
  only("fps", kind == RenderKind::Video, "videos (kind: video)");
  only("span", kind != RenderKind::Still, "videos and sheets");
  only("frames", kind == RenderKind::Sheet, "contact sheets (kind: sheet)");
  only("columns", kind == RenderKind::Sheet, "contact sheets (kind: sheet)");
  only("pip", kind != RenderKind::Sheet, "stills and videos");
  only("samples", kind == RenderKind::Video, "videos (kind: video; stills and sheets use 4)");
}

void parseVideoKeys(const YAML::Node& n, const YamlCtx& ctx, RenderRequest& r) {
  if (n["fps"]) {
    r.fps = readPositive(n["fps"], ctx / "fps");
    if (r.fps > kMaxFps) (ctx / "fps").fail(n["fps"], fmt::format("at most {} frames/s", kMaxFps));
  }
  if (n["samples"]) {
    r.samples = readInt(n["samples"], ctx / "samples");
    if (r.samples < 0 || r.samples > kMaxVideoSamples)
      (ctx / "samples").fail(n["samples"], fmt::format("must be 0..{}", kMaxVideoSamples));
  }
  for (const char* k : {"width", "height"}) {
    const int v = std::string(k) == "width" ? r.width : r.height;
    if (v % 2) (ctx / k).fail(n[k] ? n[k] : n, "a video needs an even size (yuv420p)");
  }
}

void parseSheetKeys(const YAML::Node& n, const YamlCtx& ctx, RenderRequest& r) {
  r.width = n["width"] ? r.width : 1280;
  r.height = n["height"] ? r.height : 480;
  if (n["frames"]) r.frames = readInt(n["frames"], ctx / "frames");
  if (n["columns"]) r.columns = readInt(n["columns"], ctx / "columns");
  if (r.frames < 1 || r.frames > kMaxSheetFrames)
    (ctx / "frames").fail(n["frames"], fmt::format("must be 1..{}", kMaxSheetFrames));
  if (r.columns < 1 || r.columns > r.frames)
    (ctx / "columns").fail(n["columns"] ? n["columns"] : n, "must be 1..frames");
  if (r.tileWidth() < kMinRenderSize || r.tileHeight() < kMinRenderSize)
    ctx.fail(n, fmt::format("tiles of {}x{} px are below {} px: fewer frames or a larger sheet",
                            r.tileWidth(), r.tileHeight(), kMinRenderSize));
}

}  // namespace

RenderRequest parseRenderRequest(const YAML::Node& n, const YamlCtx& ctx) {
  checkMap(n, ctx,
           {"kind", "name", "times", "span", "width", "height", "fps", "camera", "overlays",
            "frames", "columns", "pip", "samples"},
           {"kind"});
  RenderRequest r;
  r.file = ctx.file;
  r.line = YamlCtx::line(n);
  r.kind = parseKind(n["kind"], ctx / "kind");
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
  if (n["pip"]) {
    r.pip = readString(n["pip"], ctx / "pip");
    if (r.pip.empty()) (ctx / "pip").fail(n["pip"], "camera name is empty");
  }
  rejectForeignKeys(n, ctx, r.kind);
  if (r.kind == RenderKind::Still) parseStillTimes(n, ctx, r);
  if (r.kind != RenderKind::Still) parseSpan(n, ctx, r);
  if (r.kind == RenderKind::Video) parseVideoKeys(n, ctx, r);
  if (r.kind == RenderKind::Sheet) parseSheetKeys(n, ctx, r);
  r.name = n["name"] ? readString(n["name"], ctx / "name") : defaultName(r);
  if (r.name.empty() || r.name.find('/') != std::string::npos || r.name.front() == '.')
    (ctx / "name").fail(n["name"], "must be a plain file stem (no '/', not starting with '.')");
  return r;
}

std::vector<RenderRequest> defaultRenderRequests(const std::string& file) {
  RenderRequest still;
  still.kind = RenderKind::Still;
  still.name = "oblique";
  still.auto_times = true;
  still.camera = CameraSpec::named("oblique");
  still.file = file;
  RenderRequest sheet = still;
  sheet.kind = RenderKind::Sheet;
  sheet.name = "sheet";
  sheet.auto_times = false;
  sheet.width = 1280;
  sheet.height = 480;
  return {still, sheet};
}

namespace {
// Whether two requests of one name would write a file of the same name. Fixed-time stills are
// named to the millisecond (NAME_tS.mmm.png), so two of them collide only at a shared time; any
// other kind, or an auto still (its times known only after the run), takes the name itself.
bool filesMayCollide(const RenderRequest& a, const RenderRequest& b) {
  if (a.name != b.name) return false;
  if (a.kind != RenderKind::Still || b.kind != RenderKind::Still || a.auto_times || b.auto_times)
    return true;
  for (double ta : a.times)
    for (double tb : b.times)
      if (fmt::format("{:.3f}", ta) == fmt::format("{:.3f}", tb)) return true;
  return false;
}
}  // namespace

std::vector<RenderRequest> parseRenderRequests(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of render requests");
  std::vector<RenderRequest> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(parseRenderRequest(n[i], ctx[i]));
    // Every file of a request starts with its name (NAME_tS.mmm.png, NAME.png, NAME.mp4): two
    // requests whose files would overwrite each other need their own names.
    for (std::size_t j = 0; j < i; ++j)
      if (filesMayCollide(out[j], out[i]))
        (ctx[i] / "name")
            .fail(n[i]["name"] ? n[i]["name"] : n[i],
                  fmt::format("render[{}] (line {}) has the name '{}' too: their files would "
                              "overwrite each other; give each request its own name",
                              j, out[j].line, out[i].name));
  }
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
  if (r.kind == RenderKind::Sheet &&
      (r.frames < 1 || r.frames > kMaxSheetFrames || r.columns < 1 || r.columns > r.frames ||
       r.tileWidth() < kMinRenderSize || r.tileHeight() < kMinRenderSize))
    fail("frames", fmt::format("a sheet of {} frames in {} columns on {}x{} px is not drawable",
                               r.frames, r.columns, r.width, r.height));
  if (r.kind == RenderKind::Still) {
    if (r.times.empty() && !r.auto_times) fail("times", "a still needs at least one time");
    for (double t : r.times) {
      if (!std::isfinite(t) || t < 0) fail("times", fmt::format("bad time {}", t));
    }
    // Stills are named to the millisecond (render_job.hpp, stillFileName: NAME_tS.mmm.png):
    // two times with one name would overwrite each other.
    std::vector<double> ts = r.times;
    std::sort(ts.begin(), ts.end());
    for (std::size_t i = 1; i < ts.size(); ++i)
      if (fmt::format("{:.3f}", ts[i - 1]) == fmt::format("{:.3f}", ts[i]))
        fail("times", fmt::format("t = {} s and t = {} s give the same still file "
                                  "(stills are named to the millisecond: {}_t{:.3f}.png)",
                                  ts[i - 1], ts[i], r.name, ts[i]));
  } else {
    if (r.kind == RenderKind::Video && (!(r.fps > 0) || r.fps > kMaxFps))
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
