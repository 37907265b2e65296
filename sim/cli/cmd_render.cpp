// `fssim render TESTBED.yaml --states states.csv [--still T ...] [--video] ... -o DIR`: stills and
// videos of a recorded run, without simulating again.
// `fssim render SCENARIO.yaml [--states states.csv] [...]`: the scenario's `render:` requests (or
// the ones given on the command line); without --states the scenario is run first, and its
// recording is written beside the renders so that they can be made again without simulating.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <optional>
#include <sstream>

#include "cli/command.hpp"
#include "cli/run_outputs.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "simulation/model_checks.hpp"

namespace fssim::cli {
namespace {

struct RenderArgs {
  std::string testbed;
  std::string states;
  std::string ghost;
  std::vector<std::string> stills;  // times [s] or `auto`
  bool video = false;
  std::vector<double> span;
  std::string camera = "oblique";
  std::string size = "640x480";
  double fps = 30.0;
  int video_samples = 0;  // multisamples of video frames (RenderJobOptions::video_samples)
  std::string bearing;
  std::string name;
  std::string out_dir = ".";
  bool no_time = false;
  bool no_trails = false;
};

// "640x480" -> (640, 480).
std::pair<int, int> parseSize(const std::string& s) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  std::istringstream in(s);
  if (!(in >> w >> x >> h) || (x != 'x' && x != 'X') || (in >> rest))
    flagError("--size", fmt::format("'{}' is not WIDTHxHEIGHT", s));
  return {w, h};
}

// `--still T` and `--still auto` into the request's times.
void parseStillFlags(const std::vector<std::string>& flags, RenderRequest& r) {
  for (const std::string& t : flags) {
    if (t == "auto") {
      r.auto_times = true;
      continue;
    }
    try {
      std::size_t used = 0;
      r.times.push_back(std::stod(t, &used));
      if (used != t.size()) throw std::invalid_argument(t);
    } catch (const std::exception&) {
      flagError("--still", fmt::format("'{}' is not a time [s] or auto", t));
    }
  }
}

// Simulates the scenario (one compiled model for the run and its renders), writes the
// recording beside the renders, renders from it. Every request is checked against the model
// before the run starts.
int renderScenario(const Scenario& scenario, const std::vector<RenderRequest>& reqs,
                   const std::string& out_dir) {
  OpenOptions oo;
  for (const auto& r : reqs) {
    oo.min_offwidth = std::max(oo.min_offwidth, r.width);
    oo.min_offheight = std::max(oo.min_offheight, r.height);
  }
  Simulation sim(std::make_shared<const Scenario>(scenario), oo);
  for (std::size_t i = 0; i < reqs.size(); ++i) {
    const RenderRequest& r = reqs[i];
    checkRenderCamera(
        r, sim.model(),
        r.file == scenario.file ? fmt::format("render[{}].camera", i) : std::string("--camera"));
    const double t_last =
        r.kind == RenderKind::Still
            ? (r.times.empty() ? 0.0 : *std::max_element(r.times.begin(), r.times.end()))
            : std::max(r.t_begin, r.t_end);
    if (t_last > scenario.duration + 1e-9)
      throw InputError(
          r.file, r.line, r.kind == RenderKind::Still ? "--still" : "--span",
          fmt::format("t = {} s is after the scenario's duration {} s", t_last, scenario.duration));
  }
  RunResult r = runSimulation(sim);
  writeRunAndRenders(sim, r, out_dir, reqs, true);
  for (const auto& f : r.files) std::printf("wrote %s\n", f.string().c_str());
  for (const auto& n : r.notices) std::fprintf(stderr, "fssim render: %s\n", n.c_str());
  if (!r.complete) throw std::runtime_error("the run stopped: " + r.error);
  return kOk;
}

// Renders a recorded states CSV on the testbed's model; every request is checked before the
// first file is drawn.
int renderStates(const std::string& states_file, const Testbed& tb,
                 const std::optional<Scenario>& scenario, const std::vector<RenderRequest>& reqs,
                 const StateTable& ghost, const RenderArgs& a) {
  const StateTable states = loadStateCsv(states_file);
  ModelOptions mo = scenario ? modelOptions(*scenario) : testbedModelOptions(tb);
  if (!a.bearing.empty()) mo.bearing = parseBearingModel(a.bearing);
  fitRenders(mo, reqs);
  const CompiledModelPtr cm = CompiledModel::build(tb, mo);
  RenderJobOptions jo;
  jo.out_dir = a.out_dir;
  jo.ghost = a.ghost.empty() ? nullptr : &ghost;
  jo.video_samples = a.video_samples;
  jo.gl = OffscreenGl::shared();  // one context for every request of this run
  for (const RenderRequest& r : reqs) checkRenderRequest(*cm, states, r, jo);
  for (const RenderRequest& r : reqs) {
    const RenderResult res = runRenderRequest(*cm, states, r, jo);
    if (!res.notice.empty()) std::fprintf(stderr, "fssim render: %s\n", res.notice.c_str());
    for (const auto& f : res.files) std::printf("wrote %s\n", f.string().c_str());
  }
  return kOk;
}

std::function<int()> setupRender(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  app.add_option("file", a->testbed,
                 "testbed description (models/*.yaml) or scenario (scenarios/*.yaml)")
      ->required();
  app.add_option("--states", a->states,
                 "recorded states CSV (t, base_*, q_<link>); required with a testbed file");
  app.add_option("--still", a->stills, "simulated time of a still [s] (repeatable), or auto: each maneuver's largest "
                 "excursion and end, the run's end");
  app.add_flag("--video", a->video, "render a video over the span (MP4, or PNGs without ffmpeg)");
  app.add_option("--span", a->span, "video time span T0 T1 [s] (default: whole run)")->expected(2);
  app.add_option("--camera", a->camera, "camera: top | oblique | track | any model camera");
  app.add_option("--size", a->size, "image size WIDTHxHEIGHT");
  app.add_option("--fps", a->fps, "video frame rate")->check(positiveNumber());
  app.add_option("--video-samples", a->video_samples,
                 "multisampling of video frames, 0..16 (default 0; 4: the stills' anti-aliased "
                 "look, about twice the frame time; with --states)")
      ->check(CLI::Range(0, kMaxVideoSamples));
  app.add_option("--bearing", a->bearing, "bearing model (default: the testbed file's)")
      ->check(CLI::IsMember({"ideal", "contact", "free"}));
  app.add_option("--ghost", a->ghost, "states CSV whose base is drawn as a ghost (analytic run)");
  app.add_option("--name", a->name, "output file stem (default: still_CAMERA / video_CAMERA)");
  app.add_flag("--no-time", a->no_time, "no simulated-time overlay");
  app.add_flag("--no-trails", a->no_trails, "no base / end-effector trails");
  app.add_option("-o,--output,--out", a->out_dir, "output folder");
  return [a] {
    checkOutputFolder(a->out_dir, "-o");
    const bool cli_requests = !a->stills.empty() || a->video;
    const auto [w, h] = parseSize(a->size);
    // A scenario file names its testbed at the top level; a testbed file has a base.
    const YAML::Node doc = loadYamlFile(a->testbed);
    const bool is_scenario = doc.IsMap() && doc["testbed"];
    std::optional<Scenario> scenario;
    if (is_scenario) scenario = parseScenario(doc, a->testbed);
    if (!cli_requests && !(scenario && !scenario->render.empty()))
      throw InputError("command line", 0, "",
                       is_scenario ? "the scenario has no render: requests; give --still T and/or "
                                     "--video"
                                   : "nothing to render: give --still T and/or --video");
    if (!is_scenario && a->states.empty())
      flagError("--states", "a testbed file needs the recorded states CSV to render (--states)");
    const Testbed tb = is_scenario ? scenario->testbed : parseTestbed(doc, a->testbed);
    StateTable ghost;
    if (!a->ghost.empty()) ghost = loadStateCsv(a->ghost);

    std::vector<RenderRequest> reqs;
    RenderRequest base;
    base.file = "command line";
    base.width = w;
    base.height = h;
    base.fps = a->fps;
    base.camera = CameraSpec::named(a->camera);
    base.overlays.time = !a->no_time;
    base.overlays.base_trail = base.overlays.ee_trail = !a->no_trails;
    base.overlays.ghost = !a->ghost.empty();
    if (!a->stills.empty()) {
      RenderRequest r = base;
      r.kind = RenderKind::Still;
      parseStillFlags(a->stills, r);
      r.name = a->name.empty() ? "still_" + a->camera : a->name;
      reqs.push_back(r);
    }
    if (a->video) {
      RenderRequest r = base;
      r.kind = RenderKind::Video;
      if (a->span.size() == 2) {
        r.t_begin = a->span[0];
        r.t_end = a->span[1];
      }
      r.name = a->name.empty() ? "video_" + a->camera : a->name;
      reqs.push_back(r);
    }

    if (!cli_requests) reqs = scenario->render;
    for (const RenderRequest& r : reqs) validateRenderRequest(r);
    if (scenario && a->states.empty()) return renderScenario(*scenario, reqs, a->out_dir);
    return renderStates(a->states, tb, scenario, reqs, ghost, *a);
  };
}

const Registrar reg{
    {"render", "render stills and videos of a recorded run (OSMesa, offscreen)", 60, setupRender}};

}  // namespace
}  // namespace fssim::cli
