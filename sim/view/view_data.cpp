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
#include "view/data_json.hpp"

namespace fssim::view {

namespace {

using ojson = nlohmann::ordered_json;

// A compare output whose simulated base differs from the run's by more than this is another
// run's (the comparison records every physics step, the run every state_every-th: interpolation
// between 100 Hz rows stays far below it).
constexpr double kCompareMatchTol = 1e-3;  // [m]

std::string where(const std::filesystem::path& dir, const char* name) {
  return (dir / name).string();
}

// The ghost's base poses from the compare output: the prediction's x, y, yaw at the
// simulated base height. Empty (with a notice) when the output is not this run's.
std::optional<StateTable> ghostTable(const CsvTable& c, const StateTable& s,
                                     const std::string& track, ViewStats* st) {
  const int ct = c.column("t"), cx = c.column(track + "_x"), cy = c.column(track + "_y"),
            cw = c.column(track + "_yaw"), sx = c.column("sim_x"), sy = c.column("sim_y");
  if (cx < 0 || cy < 0 || cw < 0) {
    st->notices.push_back(fmt::format("{}: no prediction '{}' (columns {}_x, _y, _yaw): no ghost",
                                      c.file, track, track));
    return std::nullopt;
  }
  const int last = c.numRows() - 1;
  double off = 0.0;
  for (int r : {0, last}) {
    const BasePose p = interpolateBasePose(s, c.at(r, ct));
    off = std::max(off, std::hypot(c.at(r, sx) - p.p_I_B.x(), c.at(r, sy) - p.p_I_B.y()));
  }
  if (std::abs(c.at(last, ct) - s.tEnd()) > 1e-9 || off > kCompareMatchTol) {
    st->notices.push_back(fmt::format(
        "{}: not this run's comparison (ends at t = {} s, the run at {} s; base {} m apart): "
        "no ghost",
        c.file, c.at(last, ct), s.tEnd(), off));
    return std::nullopt;
  }
  StateTable g;
  g.source = c.file;
  for (int r = 0; r < c.numRows(); ++r) {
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
    const CsvTable tm = parseCsv(*run.telemetry_csv, where(run.dir, "telemetry.csv"), spec);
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
    return parseCsv(*run.compare_csv, run.compare_file.string(), spec);
  } catch (const InputError& e) {
    st->notices.push_back(std::string(e.what()) + " (no ghost, no comparison plots)");
    return std::nullopt;
  }
}

// Scene, frames and state plots; throws InputError for a state.csv that cannot be shown (a
// malformed or truncated file, time going backwards, a joint the model does not have).
void statePart(const RunFolder& run, const ViewOptions& opt, ViewStats* st, ojson* data,
               ojson* plots) {
  const std::string file = where(run.dir, "state.csv");
  CsvSpec spec;
  spec.required = {"t"};
  const CsvTable table = parseCsv(run.state_csv, file, spec);
  const StateTable states = parseStateCsv(run.state_csv, file);
  const CompiledModelPtr cm = compileRunModel(run);
  const std::optional<CsvTable> cmp = compareTable(run, st);
  std::optional<StateTable> ghost;
  if (cmp) ghost = ghostTable(*cmp, states, opt.ghost, st);
  st->state_rows = states.rows();
  st->frame_stride = frameStride(states.rows(), opt.max_frames);
  const FrameSet f = computeFrames(*cm, states, st->frame_stride, ghost ? &*ghost : nullptr);
  st->frames = static_cast<int>(f.t.size());
  st->ghost = ghost.has_value();
  (*data)["scene"] = sceneJson(*cm);
  (*data)["frames"] = framesJson(f, states.rows());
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
  ojson plots = ojson::array();
  statePart(run, opt, st, &data, &plots);
  telemetryPart(run, opt, st, &plots);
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
