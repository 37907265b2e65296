// `fssim replay LOGDIR [--scenario S.yaml] [-o OUT]`: a lab log's float run again through the
// model beside the log, and its residuals (docs/REPLAY.md).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "cli/command.hpp"
#include "fssim/replay/replay.hpp"

namespace fssim::cli {
namespace {

struct ReplayArgs {
  std::string log, scenario, output;
  bool no_plot = false;
};

std::function<int()> setupReplay(CLI::App& app) {
  auto a = std::make_shared<ReplayArgs>();
  app.add_option("log", a->log, "lab log folder (docs/LAB_LOGS.md)")->required();
  app.add_option("--scenario", a->scenario,
                 "replay this scenario's testbed, bearing, timestep and devices (default: the "
                 "testbed the log's manifest names)");
  app.add_option("-o,--output", a->output, "output folder (default out/replay_<log folder>)");
  app.add_flag("--no-plot", a->no_plot, "do not draw residuals.png (gnuplot)");
  return [a] {
    const std::filesystem::path log(a->log);
    const std::string out =
        !a->output.empty() ? a->output
                           : "out/replay_" + std::filesystem::absolute(log).filename().string();
    checkOutputFolder(out, "-o");
    replay::ReplayOptions opt;
    opt.log_dir = log;
    opt.scenario = a->scenario;
    const auto t0 = std::chrono::steady_clock::now();
    const replay::ReplayResult r = replay::runReplay(opt);
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (const std::string& n : replay::writeReplay(out, r, !a->no_plot))
      std::fprintf(stderr, "fssim replay: %s\n", n.c_str());
    const auto& res = r.summary["residuals"];
    std::printf(
        "%s: %.3f s replayed in %.3f s (%.0fx real time); max |residual|: base x %.3g m, "
        "y %.3g m, yaw %.3g rad\n",
        out.c_str(), r.simulated_s, wall, wall > 0 ? r.simulated_s / wall : 0.0,
        res["base_x"]["all"]["max_abs"].get<double>(),
        res["base_y"]["all"]["max_abs"].get<double>(),
        res["base_yaw"]["all"]["max_abs"].get<double>());
    return kOk;
  };
}

const Registrar reg({"replay",
                     "run a lab log's float through the model beside it: residuals "
                     "(REPLAY.md)",
                     87, setupReplay});

}  // namespace
}  // namespace fssim::cli
