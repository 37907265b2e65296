// The page's data object: summary, scene and frames from the compiled model and state.csv,
// plots of state.csv, telemetry.csv and the compare output (page.hpp).
#include <fmt/format.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>
#include <optional>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/view/page.hpp"
#include "fssim/view/plots.hpp"
#include "fssim/view/scene.hpp"

namespace fssim::view {

namespace {

using ojson = nlohmann::ordered_json;

// A compare output whose simulated base differs from the run's by more than this is another
// run's (the comparison records every physics step, the run every state_every-th: interpolation
// between 100 Hz rows stays far below it).
constexpr double kCompareMatchTol = 1e-3;  // [m]

std::string base64(const unsigned char* p, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  for (std::size_t i = 0; i < n; i += 3) {
    const unsigned v =
        (p[i] << 16) | ((i + 1 < n ? p[i + 1] : 0) << 8) | (i + 2 < n ? p[i + 2] : 0);
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < n ? k[(v >> 6) & 63] : '=';
    out += i + 2 < n ? k[v & 63] : '=';
  }
  return out;
}
// Little-endian bytes (the page reads them into typed arrays; x86 and ARM are little-endian).
std::string f32(const std::vector<float>& v) {
  return base64(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(float));
}
std::string f32(const std::vector<double>& v) {
  std::vector<float> f(v.begin(), v.end());
  return f32(f);
}
std::string f64(const std::vector<double>& v) {
  return base64(reinterpret_cast<const unsigned char*>(v.data()), v.size() * sizeof(double));
}

ojson plotJson(const Plot& p) {
  ojson y = ojson::array();
  for (const auto& s : p.y) y.push_back(f32(s));
  return {{"id", p.id},
          {"title", p.title},
          {"unit", p.unit},
          {"source", p.source},
          {"shown", p.shown},
          {"labels", p.labels},
          {"source_rows", p.source_rows},
          {"t", f64(p.t)},
          {"y", y}};
}

ojson framesJson(const FrameSet& f, int ncam, int source_rows) {
  return {{"count", f.t.size()},
          {"stride", f.stride},
          {"source_rows", source_rows},
          {"bodies", f.bodies},
          {"sites", f.sites},
          {"camera_count", ncam},
          {"t", f64(f.t)},
          {"pose", f32(f.body_pose)},
          {"site_pos", f32(f.site_pos)},
          {"camera_pose", f32(f.camera_pose)},
          {"ghost", f.ghost_pose.empty() ? ojson(nullptr) : ojson(f32(f.ghost_pose))}};
}

std::string where(const std::filesystem::path& dir, const char* name) {
  return (dir / name).string();
}

// The ghost's base poses from the compare output: the prediction's x, y, yaw at the
// simulated base height. Empty (with a notice) when the output is not this run's.
std::optional<StateTable> ghostTable(const CsvTable& c, const StateTable& s,
                                     const std::string& track, ViewStats* st) {
  const int ct = c.find("t"), cx = c.find(track + "_x"), cy = c.find(track + "_y"),
            cw = c.find(track + "_yaw"), sx = c.find("sim_x"), sy = c.find("sim_y");
  if (cx < 0 || cy < 0 || cw < 0) {
    st->notices.push_back(fmt::format("{}: no prediction '{}' (columns {}_x, _y, _yaw): no ghost",
                                      c.source, track, track));
    return std::nullopt;
  }
  const int last = c.rows() - 1;
  double off = 0.0;
  for (int r : {0, last}) {
    const BasePose p = interpolateBasePose(s, c.at(r, ct));
    off = std::max(off, std::hypot(c.at(r, sx) - p.p_I_B.x(), c.at(r, sy) - p.p_I_B.y()));
  }
  if (std::abs(c.at(last, ct) - s.tEnd()) > 1e-9 || off > kCompareMatchTol) {
    st->notices.push_back(fmt::format(
        "{}: not this run's comparison (ends at t = {} s, the run at {} s; base {} m apart): "
        "no ghost",
        c.source, c.at(last, ct), s.tEnd(), off));
    return std::nullopt;
  }
  StateTable g;
  g.source = c.source;
  for (int r = 0; r < c.rows(); ++r) {
    const double z = interpolateBasePose(s, c.at(r, ct)).p_I_B.z(), yaw = c.at(r, cw);
    g.t.push_back(c.at(r, ct));
    g.base.push_back(
        {c.at(r, cx), c.at(r, cy), z, std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)});
  }
  return g;
}

void addPlots(std::vector<Plot> plots, int max_rows, ojson* out) {
  for (Plot& p : plots) {
    thin(&p, max_rows);
    out->push_back(plotJson(p));
  }
}

void telemetryPart(const RunFolder& run, const ViewOptions& opt, ViewStats* st, ojson* plots) {
  if (!run.telemetry_csv) return;
  try {
    CsvSpec spec;
    spec.required = {"t", "link", "position", "velocity", "torque", "accepted"};
    spec.text = {"link"};
    spec.may_be_empty = {"t_received"};
    const CsvTable tm = parseCsvTable(*run.telemetry_csv, where(run.dir, "telemetry.csv"), spec);
    addPlots(telemetryPlots(tm), opt.max_plot_rows, plots);
  } catch (const InputError& e) {
    st->notices.push_back(std::string(e.what()) + " (telemetry plots left out)");
  }
}

std::optional<CsvTable> compareTable(const RunFolder& run, ViewStats* st) {
  if (!run.compare_csv) return std::nullopt;
  try {
    CsvSpec spec;
    spec.required = {"t", "sim_x", "sim_y", "sim_yaw"};
    return parseCsvTable(*run.compare_csv, run.compare_file.string(), spec);
  } catch (const InputError& e) {
    st->notices.push_back(std::string(e.what()) + " (no ghost, no comparison plots)");
    return std::nullopt;
  }
}

ojson errorJson(const InputError& e) {
  return {{"file", e.file()}, {"line", e.line()}, {"key", e.key()}, {"message", e.what()}};
}

// Scene, frames and state plots; throws InputError for a state.csv that cannot be shown.
void statePart(const RunFolder& run, const ViewOptions& opt, ViewStats* st, ojson* data,
               ojson* plots) {
  const std::string file = where(run.dir, "state.csv");
  CsvSpec spec;
  spec.required = {"t"};
  const CsvTable table = parseCsvTable(run.state_csv, file, spec);
  const StateTable states = parseStateCsv(run.state_csv, file);
  MjcfOptions mo;
  mo.bearing = run.bearing;
  const MjModelPtr m = buildMujocoModel(run.testbed, mo);
  const std::optional<CsvTable> cmp = compareTable(run, st);
  std::optional<StateTable> ghost;
  if (cmp) ghost = ghostTable(*cmp, states, opt.ghost, st);
  st->state_rows = states.rows();
  st->frame_stride = frameStride(states.rows(), opt.max_frames);
  const FrameSet f = computeFrames(m.get(), states, st->frame_stride, ghost ? &*ghost : nullptr);
  st->frames = static_cast<int>(f.t.size());
  st->ghost = ghost.has_value();
  const MjDataPtr d(mj_makeData(m.get()));
  mj_kinematics(m.get(), d.get());
  mj_comPos(m.get(), d.get());
  mj_camlight(m.get(), d.get());  // light poses
  (*data)["scene"] = sceneJson(m.get(), d.get());
  (*data)["frames"] = framesJson(f, m->ncam, states.rows());
  addPlots(groupColumns(table, statePlotRules(), ""), opt.max_plot_rows, plots);
  if (cmp && ghost)
    addPlots(groupColumns(*cmp, comparePlotRules(), "compare_"), opt.max_plot_rows, plots);
}

}  // namespace

ojson viewData(const RunFolder& run, const ViewOptions& opt, ViewStats* st) {
  ojson data;
  data["format"] = "fssim-view/1";
  data["summary"] = run.summary;
  data["viewer"] = {{"fssim", FSSIM_VERSION},
                    {"mujoco", mj_versionString()},
                    {"scenario file", run.scenario_file.filename().string()},
                    {"frame stride", 1}};
  data["notices"] = ojson::array();
  data["error"] = nullptr;
  ojson plots = ojson::array();
  try {
    statePart(run, opt, st, &data, &plots);
    telemetryPart(run, opt, st, &plots);
  } catch (const InputError& e) {
    st->error = e.what();
    data["error"] = errorJson(e);
    plots = ojson::array();
    data.erase("scene");
    data.erase("frames");
  }
  data["viewer"]["frame stride"] = st->frame_stride;
  if (st->ghost)
    data["viewer"]["ghost"] =
        opt.ghost + " prediction (" + run.compare_file.filename().string() + ")";
  data["plots"] = plots;
  st->plots = static_cast<int>(plots.size());
  for (const std::string& n : st->notices) data["notices"].push_back(n);
  return data;
}

}  // namespace fssim::view
