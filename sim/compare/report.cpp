#include "fssim/compare/report.hpp"

#include <fmt/format.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include "fssim/util/atomic_file.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::compare {

namespace {

namespace fs = std::filesystem;

nlohmann::ordered_json xyz(const Eigen::Vector3d& v) {
  return {{"x", v.x()}, {"y", v.y()}, {"yaw", v.z()}};
}

nlohmann::ordered_json errorJson(const ErrorStats& e) {
  return {{"final_x", e.final_x},     {"final_y", e.final_y}, {"final_yaw", e.final_yaw},
          {"final_pos", e.final_pos}, {"max_pos", e.max_pos}, {"max_yaw", e.max_yaw}};
}

// Share of the simulated drift a prediction misses: |final error| / |simulated drift|.
double missedShare(double err, double drift) { return drift > 0.0 ? err / drift : 0.0; }

// Quotes a string for a POSIX shell.
std::string shellQuote(const std::string& s) {
  std::string out = "'";
  for (char ch : s) {
    if (ch == '\'')
      out += "'\\''";
    else
      out += ch;
  }
  return out + "'";
}

// A string safe inside a gnuplot single-quoted string.
std::string gpString(const std::string& s) {
  std::string out;
  for (char ch : s) out += ch == '\'' ? '"' : ch;
  return out;
}

const char* kPlots[] = {"compare_drift.png", "compare_path.png", "compare_error.png"};

}  // namespace

nlohmann::ordered_json reportJson(const Comparison& c) {
  nlohmann::ordered_json j;
  j["scenario"] = c.scenario;
  j["file"] = c.file;
  j["testbed"] = c.testbed;
  j["bearing"] = c.bearing;
  j["integrator"] = c.integrator;
  j["timestep"] = c.timestep;
  j["t_end"] = c.t_end;
  j["complete"] = c.complete;
  j["disturbances"] = c.disturbances;
  j["samples"] = c.t.size();
  j["sim"] = {
      {"start", xyz(c.sim.front())}, {"end", xyz(c.sim.back())}, {"drift", xyz(c.sim_drift)}};
  const double drift_pos = std::hypot(c.sim_drift.x(), c.sim_drift.y());
  nlohmann::ordered_json preds = nlohmann::ordered_json::object();
  for (const Track& t : c.tracks) {
    nlohmann::ordered_json p = errorJson(t.error);
    p["end"] = xyz(t.pose.back());
    p["missed_pos_share"] = missedShare(t.error.final_pos, drift_pos);
    p["missed_yaw_share"] = missedShare(std::abs(t.error.final_yaw), std::abs(c.sim_drift.z()));
    preds[t.name] = p;
  }
  j["predictions"] = preds;
  nlohmann::ordered_json ms = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < c.maneuvers.size(); ++i) {
    const Maneuver& m = c.maneuvers[i];
    nlohmann::ordered_json mj;
    mj["index"] = i;
    mj["label"] = m.label;
    mj["commands"] = m.commands;
    mj["t0"] = m.t0;
    mj["t1"] = m.t1;
    mj["sim_drift"] = xyz(m.sim_drift);
    for (const ManeuverPrediction& p : m.predictions) {
      nlohmann::ordered_json pj = errorJson(p.error);
      pj["drift"] = xyz(p.drift);
      mj[p.name] = pj;
    }
    ms.push_back(mj);
  }
  j["maneuvers"] = ms;
  nlohmann::ordered_json cs = nlohmann::ordered_json::array();
  for (const CaptureComparison& cc : c.captures) {
    nlohmann::ordered_json cj;
    cj["t"] = cc.t;
    cj["label"] = cc.label;
    cj["sim"] = xyz(cc.sim);
    for (std::size_t k = 0; k < c.tracks.size(); ++k) cj[c.tracks[k].name] = xyz(cc.error[k]);
    cs.push_back(cj);
  }
  j["captures"] = cs;
  return j;
}

int csvStride(const Comparison& c) {
  return std::max(1, static_cast<int>(std::lround(0.01 / c.timestep)));
}

std::string trajectoryCsv(const Comparison& c, int every) {
  std::string out = "t,sim_x,sim_y,sim_yaw";
  for (const Track& t : c.tracks) out += fmt::format(",{0}_x,{0}_y,{0}_yaw", t.name);
  for (const Track& t : c.tracks) out += fmt::format(",{0}_err_pos,{0}_err_yaw", t.name);
  out += '\n';
  const std::size_t K = c.t.size();
  for (std::size_t k = 0; k < K; ++k) {
    if (k % static_cast<std::size_t>(every) != 0 && k + 1 != K) continue;
    const Eigen::Vector3d& s = c.sim[k];
    fmt::format_to(std::back_inserter(out), "{},{},{},{}", c.t[k], s.x(), s.y(), s.z());
    for (const Track& t : c.tracks)
      fmt::format_to(std::back_inserter(out), ",{},{},{}", t.pose[k].x(), t.pose[k].y(),
                     t.pose[k].z());
    for (const Track& t : c.tracks) {
      const Eigen::Vector3d e = t.pose[k] - s;
      fmt::format_to(std::back_inserter(out), ",{},{}", std::hypot(e.x(), e.y()),
                     std::abs(std::remainder(e.z(), 2.0 * M_PI)));
    }
    out += '\n';
  }
  return out;
}

std::string gnuplotScript(const Comparison& c) {
  // Styles: MuJoCo thick solid, analytic dashed, frozen dotted, informed dash-dot.
  const auto style = [](const std::string& name) -> std::string {
    if (name == "analytic") return "lw 2 dt 2 lc rgb '#d62728'";
    if (name == "frozen") return "lw 2 dt 3 lc rgb '#2ca02c'";
    return "lw 2 dt 4 lc rgb '#9467bd'";
  };
  std::string g;
  g += "# Plots of fssim compare; run in this folder: gnuplot compare.gp\n";
  g += "set datafile separator ','\n";
  g += "set terminal pngcairo noenhanced size 1200,900 font ',11'\n";
  g += "set grid\nset key outside right top\n";
  g += "csv = 'compare.csv'\n";
  const std::string title = gpString(
      fmt::format("{}: {} bearings, {}, dt {} s", c.scenario, c.bearing, c.integrator, c.timestep));
  // Over time.
  g += "set output 'compare_drift.png.tmp'\n";
  g += fmt::format("set multiplot layout 3,1 title '{} - base drift'\n", title);
  const char* axes[] = {"x", "y", "yaw"};
  const char* units[] = {"x [m]", "y [m]", "yaw [rad]"};
  for (int a = 0; a < 3; ++a) {
    if (a == 2) g += "set xlabel 't [s]'\n";
    g += fmt::format("set ylabel '{}'\n", units[a]);
    g += fmt::format(
        "plot csv using 't':'sim_{0}' with lines lw 4 lc rgb '#1f77b4' title "
        "'MuJoCo'",
        axes[a]);
    for (const Track& t : c.tracks)
      g += fmt::format(", csv using 't':'{0}_{1}' with lines {2} title '{0}'", t.name, axes[a],
                       style(t.name));
    g += "\n";
  }
  g += "unset multiplot\nunset xlabel\n";
  // Path in the table plane.
  g += "set output 'compare_path.png.tmp'\n";
  g += fmt::format("set title '{} - base CoM path'\n", title);
  g += "set size ratio -1\nset xlabel 'x [m]'\nset ylabel 'y [m]'\n";
  g += "plot csv using 'sim_x':'sim_y' with lines lw 4 lc rgb '#1f77b4' title 'MuJoCo'";
  for (const Track& t : c.tracks)
    g += fmt::format(", csv using '{0}_x':'{0}_y' with lines {1} title '{0}'", t.name,
                     style(t.name));
  g += "\nset size noratio\nunset title\nunset xlabel\n";
  // Errors, log scale (zeros drawn at 1e-16).
  g += "set output 'compare_error.png.tmp'\n";
  g += fmt::format("set multiplot layout 2,1 title '{} - prediction minus MuJoCo'\n", title);
  g += "set logscale y\nset format y '%.0e'\natleast(v) = v > 1e-16 ? v : 1e-16\n";
  const char* ek[] = {"err_pos", "err_yaw"};
  const char* el[] = {"|position error| [m]", "|yaw error| [rad]"};
  for (int a = 0; a < 2; ++a) {
    if (a == 1) g += "set xlabel 't [s]'\n";
    g += fmt::format("set ylabel '{}'\nplot ", el[a]);
    for (std::size_t k = 0; k < c.tracks.size(); ++k)
      g += fmt::format("{0}csv using 't':(atleast(column('{1}_{2}'))) with lines {3} title '{1}'",
                       k ? ", " : "", c.tracks[k].name, ek[a], style(c.tracks[k].name));
    g += "\n";
  }
  g += "unset multiplot\nset output\n";
  return g;
}

std::string formatTable(const Comparison& c) {
  std::string o;
  fmt::format_to(std::back_inserter(o),
                 "fssim compare {}: {} bearings, {} at {} s, {:.6g} s{}, {} maneuver(s)\n",
                 c.scenario, c.bearing, c.integrator, c.timestep, c.t_end,
                 c.complete ? "" : " (INCOMPLETE)", c.maneuvers.size());
  fmt::format_to(std::back_inserter(o), "  {:<18}{:>13}{:>13}{:>13}{:>15}{:>16}\n", "whole run",
                 "x [m]", "y [m]", "yaw [rad]", "max|pos| [m]", "max|yaw| [rad]");
  fmt::format_to(std::back_inserter(o), "  {:<18}{:>13.4e}{:>13.4e}{:>13.4e}\n", "simulated drift",
                 c.sim_drift.x(), c.sim_drift.y(), c.sim_drift.z());
  for (const Track& t : c.tracks)
    fmt::format_to(std::back_inserter(o), "  {:<18}{:>13.4e}{:>13.4e}{:>13.4e}{:>15.4e}{:>16.4e}\n",
                   t.name + " error", t.error.final_x, t.error.final_y, t.error.final_yaw,
                   t.error.max_pos, t.error.max_yaw);
  if (c.disturbances) {
    const double drift = std::hypot(c.sim_drift.x(), c.sim_drift.y());
    for (const Track& t : c.tracks) {
      if (t.name == "frozen") continue;
      fmt::format_to(std::back_inserter(o),
                     "  {} model misses {:.3g}% of the simulated position drift ({:.4e} m of "
                     "{:.4e} m)\n",
                     t.name, 100.0 * missedShare(t.error.final_pos, drift), t.error.final_pos,
                     drift);
    }
  }
  if (!c.maneuvers.empty()) {
    o += "  per maneuver, each prediction started from the simulated state at its start; "
         "end-of-window |error| pos [m] / yaw [rad]:\n";
    fmt::format_to(std::back_inserter(o), "  {:>3} {:>17}  {:<26}{:>21}", "#", "window [s]",
                   "maneuver", "sim drift");
    for (const Track& t : c.tracks) fmt::format_to(std::back_inserter(o), "{:>21}", t.name);
    o += '\n';
    for (std::size_t i = 0; i < c.maneuvers.size(); ++i) {
      const Maneuver& m = c.maneuvers[i];
      std::string label = m.label.size() > 25 ? m.label.substr(0, 24) + "~" : m.label;
      fmt::format_to(std::back_inserter(o), "  {:>3} {:>8.3f}-{:<8.3f}  {:<26}{:>10.2e}{:>11.2e}",
                     i, m.t0, m.t1, label, std::hypot(m.sim_drift.x(), m.sim_drift.y()),
                     std::abs(m.sim_drift.z()));
      for (const ManeuverPrediction& p : m.predictions)
        fmt::format_to(std::back_inserter(o), "{:>10.2e}{:>11.2e}", p.error.final_pos,
                       std::abs(p.error.final_yaw));
      o += '\n';
    }
  }
  return o;
}

WrittenOutputs writeComparison(const Comparison& c, const fs::path& dir, bool plots) {
  WrittenOutputs w;
  const fs::path json = dir / "compare.json", csv = dir / "compare.csv", gp = dir / "compare.gp";
  nlohmann::ordered_json j = reportJson(c);
  j["provenance"] = provenanceJson();
  writeFileAtomic(json, j.dump(2) + "\n");
  writeFileAtomic(csv, trajectoryCsv(c, csvStride(c)));
  writeFileAtomic(gp, gnuplotScript(c));
  w.files = {json, csv, gp};
  if (!plots) return w;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    w.notices.push_back("gnuplot not found (Debian package gnuplot-nox): plots skipped");
    return w;
  }
  // gnuplot writes <plot>.tmp; each is renamed over its target only when gnuplot succeeded.
  const std::string cmd =
      fmt::format("cd {} && gnuplot compare.gp 2>compare.gp.log", shellQuote(dir.string()));
  const int rc = std::system(cmd.c_str());
  std::error_code ec;
  if (rc != 0 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) {
    for (const char* p : kPlots) fs::remove(dir / (std::string(p) + ".tmp"), ec);
    w.notices.push_back(fmt::format("gnuplot failed (see {}): plots not written",
                                    (dir / "compare.gp.log").string()));
    return w;
  }
  fs::remove(dir / "compare.gp.log", ec);
  for (const char* p : kPlots) {
    fs::rename(dir / (std::string(p) + ".tmp"), dir / p);
    w.files.push_back(dir / p);
  }
  return w;
}

}  // namespace fssim::compare
