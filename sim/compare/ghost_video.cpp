#include "fssim/compare/ghost_video.hpp"

#include <cmath>
#include <stdexcept>

#include "fssim/model/mjcf.hpp"
#include "fssim/scenario/state_sampler.hpp"

namespace fssim::compare {

StateTable simulatedStates(const Scenario& s, const RunResult& r) {
  StateTable st;
  st.source = s.file;
  for (const auto& L : s.testbed.links) st.links.push_back(L.name);
  const int rows = r.state.rows();
  std::vector<int> cq;
  for (const auto& L : s.testbed.links) cq.push_back(r.state.column("q_" + L.name));
  const int cx = r.state.column("base_x");
  st.t.reserve(static_cast<std::size_t>(rows));
  st.base.reserve(static_cast<std::size_t>(rows));
  st.q.reserve(static_cast<std::size_t>(rows) * st.links.size());
  for (int row = 0; row < rows; ++row) {
    st.t.push_back(r.state.at(row, r.state.column("t")));
    std::array<double, 7> p{};
    for (int k = 0; k < 7; ++k) p[k] = r.state.at(row, cx + k);  // x, y, z, qw, qx, qy, qz
    st.base.push_back(p);
    for (int c : cq) st.q.push_back(r.state.at(row, c));
  }
  return st;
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

RenderResult renderGhostVideo(const Scenario& s, const RunResult& r, const Comparison& c,
                              const std::filesystem::path& dir, const GhostVideoOptions& opt) {
  const StateTable sim = simulatedStates(s, r);
  const StateTable ghost = predictedStates(c, sim, opt.prediction);
  MjcfOptions mo;
  mo.bearing = s.bearing;
  mo.integrator = s.integrator;
  mo.timestep = s.timestep;
  mo.offwidth = std::max(opt.width, 640);
  mo.offheight = std::max(opt.height, 480);
  const MjModelPtr m = buildMujocoModel(s.testbed, mo);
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
  return runRenderRequest(m.get(), sim, req, ro);
}

}  // namespace fssim::compare
