// Stills as H x W x 3 uint8 arrays: Simulation.render (the live state, the render part's
// Renderer on the simulation's compiled model) and RunResult.render (a recorded instant, as
// `fssim run` draws its stills: StatePoser on the run's compiled model, trails up to t).

#include <fmt/format.h>

#include "fssim/render/gl_context.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/render/renderer.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

// The module's GL context: made on the first render, kept for the process (every renderer
// shares it; made current on the calling thread before each render).
std::shared_ptr<OffscreenGl> gl() {
  static std::shared_ptr<OffscreenGl> ctx = OffscreenGl::shared();
  ctx->makeCurrent();
  return ctx;
}

CameraSpec cameraArg(const pyb::object& cam) {
  if (pyb::isinstance<pyb::str>(cam)) return CameraSpec::named(cam.cast<std::string>());
  if (!pyb::isinstance<pyb::dict>(cam))
    throw typeError(cam, "camera", "a camera name (str) or a dict");
  const auto d = cam.cast<pyb::dict>();
  CameraSpec c = CameraSpec::free(CameraSpec().lookat, CameraSpec().distance,
                                  CameraSpec().azimuth_deg, CameraSpec().elevation_deg);
  for (auto item : d) {
    const std::string k = item.first.cast<std::string>();
    if (k == "lookat") {
      const Eigen::VectorXd v = vectorArg(pyb::reinterpret_borrow<pyb::object>(item.second), "camera lookat");
      if (v.size() != 3) throw pyb::value_error("camera lookat: expected x, y, z [m]");
      c.lookat = v;
    } else if (k == "distance") {
      c.distance = item.second.cast<double>();
    } else if (k == "azimuth_deg") {
      c.azimuth_deg = item.second.cast<double>();
    } else if (k == "elevation_deg") {
      c.elevation_deg = item.second.cast<double>();
    } else {
      throw pyb::value_error(fmt::format(
          "camera: unknown key '{}' (lookat, distance, azimuth_deg, elevation_deg)", k));
    }
  }
  return c;
}

// The image as an (H, W, 3) uint8 array that owns it (no copy).
pyb::array imageArray(Image&& img) {
  auto* keep = new Image(std::move(img));
  pyb::capsule owner(keep, [](void* p) { delete static_cast<Image*>(p); });
  const auto w = static_cast<pyb::ssize_t>(keep->width),
             h = static_cast<pyb::ssize_t>(keep->height);
  return pyb::array(pyb::dtype::of<std::uint8_t>(), {h, w, pyb::ssize_t{3}},
                    {w * 3, pyb::ssize_t{3}, pyb::ssize_t{1}}, keep->rgb.data(), owner);
}

bool sameOptions(const RenderOptions& a, const RenderOptions& b) {
  const auto cam = [](const CameraSpec& c) {
    return std::make_tuple(c.name, c.lookat.x(), c.lookat.y(), c.lookat.z(), c.distance,
                           c.azimuth_deg, c.elevation_deg);
  };
  const auto ov = [](const OverlayOptions& o) {
    return std::make_tuple(o.time, o.base_trail, o.ee_trail, o.ghost);
  };
  return a.width == b.width && a.height == b.height && cam(a.camera) == cam(b.camera) &&
         ov(a.overlays) == ov(b.overlays) && a.segmentation == b.segmentation &&
         a.samples == b.samples;
}

pyb::array renderSim(SimRef& s, int width, int height, const pyb::object& camera, bool time,
                     int samples) {
  const SimUse use(s, "render");
  RenderOptions o;
  o.width = width;
  o.height = height;
  o.camera = cameraArg(camera);
  o.overlays.time = time;
  o.overlays.base_trail = false;
  o.overlays.ee_trail = false;
  o.samples = samples;
  Image img;
  {
    pyb::gil_scoped_release release;
    auto ctx = gl();
    if (!s.renderer || !sameOptions(s.renderer->options(), o)) {
      s.renderer.reset();
      s.renderer = std::make_unique<Renderer>(s.sim->model(), o, ctx);
    }
    FrameOverlay ov;
    ov.time = s.sim->time();
    s.renderer->renderFrame(s.sim->data(), ov, img);
  }
  return imageArray(std::move(img));
}

pyb::array renderRun(const RunRef& run, double t, int width, int height, const pyb::object& camera,
                     bool time, bool base_trail, bool ee_trail) {
  RenderRequest req;
  req.name = "python";
  req.width = width;
  req.height = height;
  req.camera = cameraArg(camera);
  req.overlays.time = time;
  req.overlays.base_trail = base_trail;
  req.overlays.ee_trail = ee_trail;
  req.file = "<python>";
  Image img;
  {
    pyb::gil_scoped_release release;
    const StateTable table = stateTableOf(run.r.state, run.model->testbed(), "<run state>");
    RenderJobOptions opt;
    opt.progress = false;
    opt.gl = gl();
    img = renderStill(*run.model, table, req, t, opt);
  }
  return imageArray(std::move(img));
}

}  // namespace

void bindRender(pyb::module_& m) {
  auto sim = pyb::reinterpret_borrow<pyb::class_<SimRef>>(m.attr("Simulation"));
  auto run =
      pyb::reinterpret_borrow<pyb::class_<RunRef, std::shared_ptr<RunRef>>>(m.attr("RunResult"));
  sim.def("render", &renderSim, pyb::arg("width") = 640, pyb::arg("height") = 480,
          pyb::arg("camera") = "top", pyb::kw_only(), pyb::arg("time") = true,
          pyb::arg("samples") = -1,
          "The current state as an (height, width, 3) uint8 RGB array, row 0 at the top.\n"
          "camera: 'top' | 'oblique' | 'track' | any model camera, or a free camera dict(lookat=\n"
          "[x, y, z], distance=, azimuth_deg=, elevation_deg=); time: draw the simulated time;\n"
          "samples: multisampling (-1: the model's). Sizes up to the model's offscreen buffer\n"
          "(open with min_offwidth/min_offheight for more). No trails (see RunResult.render).");
  run.def("render", &renderRun, pyb::arg("t"), pyb::kw_only(), pyb::arg("width") = 640,
          pyb::arg("height") = 480, pyb::arg("camera") = "top", pyb::arg("time") = true,
          pyb::arg("base_trail") = true, pyb::arg("ee_trail") = true,
          "The recorded state at time t [s] as an (height, width, 3) uint8 array, drawn as\n"
          "`fssim run` draws a still (4x multisampling, trails of the recorded rows up to t):\n"
          "the same pixels as the PNG of a one-time still request with these settings.");
}

}  // namespace fssim::py
