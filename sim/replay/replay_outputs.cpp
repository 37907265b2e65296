// The files of a replay (fssim/replay/replay.hpp, writeReplay).
#include <fmt/format.h>

#include <span>

#include "fssim/replay/replay.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/sweep/process.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::replay {

namespace fs = std::filesystem;

namespace {

std::string tableCsv(const std::vector<std::string>& columns, const std::vector<double>& rows) {
  std::string out;
  appendCsvHeader(out, columns);
  const std::span<const double> all(rows);
  for (std::size_t i = 0; i + columns.size() <= rows.size(); i += columns.size())
    appendStateRow(out, all.subspan(i, columns.size()));
  return out;
}

// One plot of the Vicon residuals of every object, `axis` (x, y, yaw) x `scale`.
std::string viconPlot(const ReplayResult& r, const std::vector<std::string>& axes, double scale) {
  std::string g = "plot ";
  for (const auto& o : r.objects)
    for (const auto& ax : axes)
      g += fmt::format(
          "'residuals_vicon.csv' using (column('t')):({}*column('{}_{}_res')) with "
          "lines title '{} {}', ",
          scale, o, ax, o, ax);
  g.resize(g.size() - 2);
  return g + "\n";
}

}  // namespace

std::string residualsScript(const ReplayResult& r) {
  std::string g =
      "# Residuals of fssim replay (logged - simulated); run in this folder: gnuplot "
      "residuals.gp\n"
      "set datafile separator ','\nset termoption noenhanced\nset terminal pngcairo size 1000,1000 font ',10'\n"
      "set output 'residuals.png.tmp'\nset multiplot layout 3,1 title 'fssim replay: logged - "
      "simulated'\nset grid\nset key outside right\nset xlabel 't [s]'\n";
  g += "set ylabel 'position [mm]'\n" + viconPlot(r, {"x", "y"}, 1e3);
  g += "set ylabel 'yaw [deg]'\n" + viconPlot(r, {"yaw"}, 57.29577951308232);
  g += "set ylabel 'joint angle [deg]'\nplot ";
  for (std::size_t l = 0; l < r.links.size(); ++l)
    g += fmt::format(
        "'residuals_joints.csv' using (column('t')):(column('link') == {} ? "
        "57.29577951308232*column('q_res') : NaN) with linespoints title '{}'{}",
        l, r.links[l], l + 1 < r.links.size() ? ", " : "\n");
  return g + "unset multiplot\n";
}

std::vector<std::string> writeReplay(const fs::path& dir, const ReplayResult& r, bool plot) {
  writeFileSetAtomic(dir, {{"residuals_vicon.csv", tableCsv(r.vicon_columns, r.vicon_rows)},
                           {"residuals_joints.csv", tableCsv(r.joint_columns, r.joint_rows)},
                           {"residuals.gp", residualsScript(r)},
                           {"summary.json", r.summary.dump(2) + "\n"}},
                     {"residuals.png"});  // an older replay's plot goes with the set it showed
  if (!plot) return {};
  const fs::path tmp = dir / "residuals.png.tmp";
  const sweep::ProcessResult p = sweep::runProcess({"gnuplot", "residuals.gp"}, dir);
  std::error_code ec;
  if (!p.started) return {"gnuplot not found (Debian package gnuplot-nox): residuals.png skipped"};
  if (!p.ok() || !fs::exists(tmp)) {
    fs::remove(tmp, ec);
    return {fmt::format("gnuplot failed ({}): {}; residuals.png not written", p.describe(),
                        p.err.substr(0, p.err.find('\n')))};
  }
  fs::rename(tmp, dir / "residuals.png");
  syncFolder(dir);
  return {};
}

}  // namespace fssim::replay
