#include "fssim/compare/ghost_video.hpp"

#include <cmath>
#include <stdexcept>

#include "fssim/simulation/state_sampler.hpp"

namespace fssim::compare {

StateTable simulatedStates(const Scenario& s, const RunResult& r) {
  return stateTableOf(r.state, s.testbed, s.file);
}

StateTable predictedStates(const Comparison& c, const StateTable& sim, const std::string& track) {
  const int k = c.track(track);
  if (k < 0) throw std::invalid_argument("no prediction '" + track + "' in this comparison");
  const Track& tr = c.tracks[static_cast<std::size_t>(k)];
  if (tr.pose.size() != sim.t.size())
    throw std::invalid_argument("prediction and recording have different sample counts");
  StateTable g;
  g.source = c.scenario + " (" + track + ")";
  g.t = sim.t;
  g.base.reserve(sim.t.size());
  for (std::size_t i = 0; i < sim.t.size(); ++i) {
    const double yaw = tr.pose[i].z();
    g.base.push_back({tr.pose[i].x(), tr.pose[i].y(), sim.base[i][2], std::cos(0.5 * yaw), 0.0, 0.0,
                      std::sin(0.5 * yaw)});
  }
  return g;
}

RenderResult renderGhostVideo(const CompiledModel& cm, const Scenario& s, const RunResult& r,
                              const Comparison& c, const std::filesystem::path& dir,
                              const GhostVideoOptions& opt) {
  const StateTable sim = simulatedStates(s, r);
  const StateTable ghost = predictedStates(c, sim, opt.prediction);
  RenderRequest req;
  req.kind = RenderKind::Video;
  req.name = opt.name;
  req.t_begin = 0.0;
  req.t_end = sim.tEnd();
  req.width = opt.width;
  req.height = opt.height;
  req.fps = opt.fps;
  req.camera = CameraSpec::named("top");
  req.overlays.ghost = true;
  req.file = s.file;
  RenderJobOptions ro;
  ro.out_dir = dir;
  ro.ghost = &ghost;
  ro.progress = opt.progress;
  return runRenderRequest(cm, sim, req, ro);
}

}  // namespace fssim::compare
