// `fssim view RUN_DIR [-o FILE.html] [--serve PORT] [--bind ADDR]`: a self-contained HTML page
// of a run (3-D replay, plots, summary) that opens from disk; --serve also serves it over HTTP.
#include <fmt/format.h>

#include <chrono>
#include <cstdio>

#include "cli/command.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/view/page.hpp"
#include "fssim/view/server.hpp"

namespace fssim::cli {
namespace {

struct ViewArgs {
  std::string run_dir;
  std::string out;
  std::string scenario;
  int serve = -1;
  std::string bind = "127.0.0.1";
  int max_frames = 12000;
  int max_plot_rows = 4000;
  std::string ghost = "analytic";
};

std::string megabytes(std::size_t n) { return fmt::format("{:.2f} MB", n / 1e6); }

std::function<int()> setupView(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  app.add_option("run_dir", a->run_dir, "run folder (what `fssim run` wrote)")->required();
  app.add_option("-o,--output", a->out, "page to write (default: RUN_DIR/view.html)");
  app.add_option("--scenario", a->scenario,
                 "the run's scenario file (default: found from summary.json's scenario_file)");
  app.add_option("--serve", a->serve, "also serve the page over HTTP on this port (0: any free)")
      ->check(CLI::Range(0, 65535));
  app.add_option("--bind", a->bind,
                 "address to serve on (default 127.0.0.1; any other is reachable from the "
                 "network: a warning says so)");
  app.add_option("--ghost", a->ghost,
                 "prediction drawn as the ghost when the run has a compare output: analytic | "
                 "frozen | informed");
  app.add_option("--max-frames", a->max_frames, "animation frames at most (long runs)")
      ->check(CLI::Range(2, 1000000));
  app.add_option("--max-plot-rows", a->max_plot_rows, "rows per plot at most (long runs)")
      ->check(CLI::Range(16, 1000000));
  return [a] {
    const auto t0 = std::chrono::steady_clock::now();
    view::RunFolderOptions ro;
    ro.scenario = a->scenario;
    // Everything is read and checked before anything is written: a folder that is not a run,
    // a scenario that cannot be found, a malformed state.csv are InputErrors (exit 2).
    const view::RunFolder run = view::loadRunFolder(a->run_dir, ro);
    const view::PageAssets assets = view::loadPageAssets();
    view::ViewOptions vo;
    vo.max_frames = a->max_frames;
    vo.max_plot_rows = a->max_plot_rows;
    vo.ghost = a->ghost;
    view::ViewStats st;
    const std::string page = view::buildPage(run, vo, assets, &st);
    std::unique_ptr<view::PageServer> server;
    int port = -1;
    if (a->serve >= 0) {
      server = std::make_unique<view::PageServer>(page);
      port = server->bind(a->bind, a->serve);
      const std::string warn = view::exposureWarning(a->bind, "fssim view", "--bind");
      if (!warn.empty()) std::fprintf(stderr, "%s\n", warn.c_str());
    }
    const std::filesystem::path out = a->out.empty()
                                          ? std::filesystem::path(a->run_dir) / "view.html"
                                          : std::filesystem::path(a->out);
    writeFileAtomic(out, page);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "wrote %s (%s, data %s; %d state rows -> %d frames, 1 per %d rows; %d plots%s) in %.0f "
        "ms\n",
        out.string().c_str(), megabytes(st.page_bytes).c_str(), megabytes(st.data_bytes).c_str(),
        st.state_rows, st.frames, st.frame_stride, st.plots,
        (st.ghost ? "; ghost: " + vo.ghost : std::string()).c_str(), ms);
    for (const std::string& n : st.notices) std::fprintf(stderr, "fssim view: %s\n", n.c_str());
    if (server) {
      std::printf("serving http://%s:%d/ (Ctrl-C stops)\n", a->bind.c_str(), port);
      std::fflush(stdout);
      if (!view::serveUntilSignal(*server)) throw std::runtime_error("the HTTP server failed");
    }
    return kOk;
  };
}

const Registrar reg({"view", "a self-contained HTML page of a run: 3-D replay, plots, summary", 75,
                     setupView});

}  // namespace
}  // namespace fssim::cli
