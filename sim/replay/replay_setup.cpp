// The simulation a replay runs (replay_setup.hpp).
#include "replay/replay_setup.hpp"

#include <fmt/format.h>

#include <cmath>

#include "fssim/devices/mocap.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/data_paths.hpp"
#include "fssim/util/error.hpp"

namespace fssim::replay {

namespace fs = std::filesystem;

namespace {

// The manifest's testbed file: as written when absolute; else in the log folder, the current
// folder, the data folders (the first that holds it); its hash the manifest's.
fs::path manifestTestbed(const ReplayOptions& opt, const lab::LabLog& log) {
  const std::string& tb = log.manifest.layout.testbed;
  const std::string mfile = (opt.log_dir / lab::kManifestFile).string();
  fs::path path = tb;
  if (path.is_relative())
    for (const fs::path& p : {opt.log_dir / tb, fs::path(tb)})
      if (fs::is_regular_file(p)) {
        path = p;
        break;
      }
  if (!fs::is_regular_file(path)) path = shippedFile(tb);
  if (!fs::is_regular_file(path))
    throw InputError(mfile, 0, "testbed",
                     fmt::format("the testbed file '{}' is not in the log folder, the current "
                                 "folder or the data folders (or give --scenario)",
                                 tb));
  const std::string hash = lab::fileHash(path);
  if (hash != log.manifest.layout.testbed_hash)
    throw InputError(mfile, 0, "testbed_hash",
                     fmt::format("the log was recorded with testbed '{}' of hash {}, but {} has "
                                 "{}: another or a changed file (copy the log's testbed into "
                                 "the log folder, or give --scenario to replay another model)",
                                 tb, log.manifest.layout.testbed_hash, path.string(), hash));
  return path;
}

}  // namespace

std::unique_ptr<Simulation> openModel(const ReplayOptions& opt, const lab::LabLog& log,
                                      ReplayedTestbed& file) {
  std::unique_ptr<Simulation> sim;
  OpenOptions o;
  o.run_plan = false;
  if (!opt.scenario.empty()) {
    sim = std::make_unique<Simulation>(std::make_shared<const Scenario>(loadScenario(opt.scenario)),
                                       o);
    if (sim->control())
      throw InputError(opt.scenario.string(), 0, "control",
                       "a replay feeds the log's commands; the scenario's closed loops would "
                       "command the links too (remove the control: section)");
    file.file = sim->scenario().testbed_file;
  } else {
    const fs::path path = manifestTestbed(opt, log);
    sim = std::make_unique<Simulation>(loadTestbed(path.string()), TestbedOptions{});
    file.file = path.string();
  }
  file.hash = fs::is_regular_file(file.file) ? lab::fileHash(file.file) : "";
  const Testbed& tb = sim->model().testbed();
  std::vector<std::string> links;
  for (const auto& L : tb.links) links.push_back(L.name);
  checkLayout(log, opt.log_dir, links, twin::viconObjectNames(tb));
  return sim;
}

namespace {

// Each link's joint angle from its telemetry of the first replay tick it reported at.
Eigen::VectorXd initialJoints(const LogStreams& s, const Alignment& a,
                              nlohmann::ordered_json& initial) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(s.telemetry.size()));
  for (std::size_t k = 0; k < s.telemetry.size(); ++k) {
    std::size_t i = 0;
    while (i < s.telemetry[k].size() && a.tel_tick[k][i] < 0) ++i;
    if (i == s.telemetry[k].size())
      recordError(s, s.telemetry[k].back().record,
                  fmt::format("link {} reported nothing at or after t = 0", k));
    const TelemetrySample& t = s.telemetry[k][i];
    q[static_cast<Eigen::Index>(k)] = static_cast<double>(t.position);
    initial["links"].push_back({{"record", t.record},
                                {"tick", a.tel_tick[k][i]},
                                {"q", t.position},
                                {"qdot_logged", t.velocity}});
  }
  return q;
}

// The base CoM pose (x, y, yaw) whose marker is at the Vicon frame's base pose: the marker's
// offset in the base body read from `model` at its own initial pose.
Eigen::Vector3d initialBase(const Simulation& model, const LogStreams& s, const Alignment& a,
                            nlohmann::ordered_json& initial) {
  // The frame nearest t = 0 that holds the base.
  std::size_t j = s.frames.size();
  for (std::size_t i = 0; i < s.frames.size(); ++i)
    if (s.frames[i].objects[0].seen &&
        (j == s.frames.size() || std::abs(a.frame_at[i]) < std::abs(a.frame_at[j])))
      j = i;
  if (j == s.frames.size())
    throw InputError(s.datagrams_file.string(), 0, "vicon", "no Vicon frame holds the base");
  devices::Mocap truth(model.model(), devices::MocapConfig{}, 0);
  const devices::MocapSample m = truth.capture(model.mj(), model.data());
  const Eigen::Vector3d b0 = model.scenario().base_initial;
  const double c0 = std::cos(b0.z()), s0 = std::sin(b0.z());
  const double ox = c0 * (m.base.x - b0.x()) + s0 * (m.base.y - b0.y());
  const double oy = -s0 * (m.base.x - b0.x()) + c0 * (m.base.y - b0.y());
  const ViconPose& v = s.frames[j].objects[0];
  const double yaw = v.yaw - (m.base.theta - b0.z());
  const double c = std::cos(yaw), sn = std::sin(yaw);
  initial["vicon"] = {{"record", s.frames[j].record},
                      {"frame", s.frames[j].frame},
                      {"step", a.frame_step[j]},
                      {"marker", {v.x, v.y, v.yaw}}};
  return {v.x - (c * ox - sn * oy), v.y - (sn * ox + c * oy), yaw};
}

}  // namespace

std::unique_ptr<Simulation> openAtInitialState(const Simulation& model, const LogStreams& s,
                                               const Alignment& a, long steps,
                                               nlohmann::ordered_json& initial) {
  auto sc = std::make_shared<Scenario>(model.scenario());
  sc->q_initial = initialJoints(s, a, initial);
  sc->base_initial = initialBase(model, s, a, initial);
  sc->steps = steps;
  sc->duration = static_cast<double>(steps) * sc->timestep;
  sc->captures.clear();
  sc->render.clear();
  initial["base"] = {sc->base_initial.x(), sc->base_initial.y(), sc->base_initial.z()};
  OpenOptions o;
  o.run_plan = false;
  o.shared_model = model.modelPtr();
  return std::make_unique<Simulation>(std::shared_ptr<const Scenario>(sc), o);
}

}  // namespace fssim::replay
