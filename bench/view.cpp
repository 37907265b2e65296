// The viewer (`fssim view`): how long writing the page of a 20-s default run takes, beside
// reading that run's state.csv once with the render part's reader; and how smoothly the page
// plays in headless Chromium's software renderer at 1280x720, measured with the browser's own
// frame timing (requestAnimationFrame timestamps the page collects while it plays), beside the
// same measurement on a page that draws nothing (the browser's own frame pacing); and what the
// live feed costs the simulation thread: LiveServer::publishRow beside the simulation step whose
// row it publishes (BM_LivePublish, BM_SimulationStep).
//
//   bench_view [--benchmark_repetitions=3]
//   FSSIM_VIEW_RUN=/tmp/long bench_view --benchmark_filter=Browser   (any run folder)
#include <benchmark/benchmark.h>
#include <fmt/format.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "../tests/view/webdriver.hpp"
#include "fssim/render/state_csv.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/view/live_server.hpp"
#include "fssim/view/page.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;

constexpr int kPlayMs = 6000;  // playback measured per repetition [ms]

const fs::path& workDir() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / fmt::format("fssim_bench_view_{}", ::getpid());
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// The run folder: FSSIM_VIEW_RUN, or the default scenario (20 s) run once here.
const fs::path& runDir() {
  static const fs::path d = [] {
    if (const char* r = std::getenv("FSSIM_VIEW_RUN")) return fs::path(r);
    const fs::path p = workDir() / "default";
    RunOptions o;
    o.out_dir = p;
    o.progress = false;
    runScenario(loadScenario(FSSIM_SOURCE_DIR "/scenarios/default.yaml"), o);
    return p;
  }();
  return d;
}

void BM_WritePage(benchmark::State& state) {
  const fs::path out = workDir() / "view.html";
  view::ViewStats st;
  for (auto _ : state) {
    st = {};
    const view::RunFolder run = view::loadRunFolder(runDir());
    writeFileAtomic(out, view::buildPage(run, {}, view::loadPageAssets(), &st));
  }
  state.counters["page_MB"] = st.page_bytes / 1e6;
  state.counters["frames"] = st.frames;
  state.SetItemsProcessed(state.iterations());
}

void BM_ReadStates(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(loadStateCsv(runDir() / "state.csv"));
  state.SetItemsProcessed(state.iterations());
}

// A page that only collects requestAnimationFrame timestamps, as the viewer's hook does.
const char* kBlankPage = R"(<!doctype html><html><body><script>
var ts = null;
function tick(t) { if (ts) ts.push(t); requestAnimationFrame(tick); }
requestAnimationFrame(tick);
window.fssimViewer = { ready: true, measureFrames: function (ms) {
  return new Promise(function (done) { ts = [];
    setTimeout(function () { var a = ts; ts = null; var span = a[a.length - 1] - a[0];
      done({ frames: a.length, ms: span, fps: 1000 * (a.length - 1) / span, p95_ms: 0,
             width: innerWidth, height: innerHeight }); }, ms); }); } };
</script></body></html>)";

void playback(benchmark::State& state, const fs::path& page) {
  if (!test::haveChromium()) {
    state.SkipWithError("chromium / chromedriver not installed");
    return;
  }
  test::Browser b(workDir() / fmt::format("profile_{}", page.stem().string()), 1280, 720);
  b.setScriptTimeout(kPlayMs + 30000);
  b.open("file://" + page.string());
  if (!b.waitFor("window.fssimViewer && window.fssimViewer.ready", 60)) {
    state.SkipWithError("the page did not load");
    return;
  }
  nlohmann::json r;
  for (auto _ : state) {
    r = b.runAsync(
        "var done = arguments[arguments.length - 1];"
        "fssimViewer.measureFrames(arguments[0]).then(done);",
        {kPlayMs});
    state.SetIterationTime(r["ms"].get<double>() / 1000.0);
  }
  state.counters["fps"] = r["fps"].get<double>();
  state.counters["p95_ms"] = r["p95_ms"].get<double>();
  state.counters["canvas_w"] = r["width"].get<double>();
  state.counters["canvas_h"] = r["height"].get<double>();
  state.SetItemsProcessed(static_cast<int64_t>(r["frames"].get<double>()) * state.iterations());
}

void BM_BrowserViewer(benchmark::State& state) {
  const fs::path page = workDir() / "play.html";
  view::ViewStats st;
  writeFileAtomic(page,
                  view::buildPage(view::loadRunFolder(runDir()), {}, view::loadPageAssets(), &st));
  playback(state, page);
}

void BM_BrowserBlank(benchmark::State& state) {
  const fs::path page = workDir() / "blank.html";
  writeFileAtomic(page, kBlankPage);
  playback(state, page);
}

// One physics step with its devices of the default scenario (started again, untimed, at its end):
// the reference for what publishing a row costs.
void BM_SimulationStep(benchmark::State& state) {
  const auto sim = Simulation::open(FSSIM_SOURCE_DIR "/scenarios/default.yaml");
  for (auto _ : state) {
    if (sim->finished()) {
      state.PauseTiming();
      sim->reset();
      state.ResumeTiming();
    }
    sim->step();
  }
  state.SetItemsProcessed(state.iterations());
}

// publishRow of a recorded row to a LiveServer; the queue is drained (flush, untimed) every
// 1024 rows, so that no row is dropped; the row is sampled once, outside the loop.
void BM_LivePublish(benchmark::State& state) {
  const auto sim = Simulation::open(FSSIM_SOURCE_DIR "/scenarios/default.yaml");
  StateSampler sampler(sim->model());
  std::vector<double> row(static_cast<std::size_t>(sampler.cols()));
  sim->step();
  sampler.sample(sim->mj(), sim->data(), sim->time(), sim->outputTorques().data(), row.data());
  view::LiveOptions o;
  o.send_hz = 0;
  view::LiveServer live(sim->modelPtr(), sampler.columns(), o);
  long n = 0;
  for (auto _ : state) {
    live.publishRow(row);
    row[0] += 1e-3;
    if ((++n & 1023) == 0) {
      state.PauseTiming();
      live.flush();
      state.ResumeTiming();
    }
  }
  const view::LiveStats st = live.stats();
  state.counters["dropped"] = static_cast<double>(st.rows_dropped);
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK(BM_WritePage)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadStates)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BrowserViewer)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BrowserBlank)->UseManualTime()->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulationStep);
BENCHMARK(BM_LivePublish);

}  // namespace
}  // namespace fssim

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove_all(fssim::workDir(), ec);
  return 0;
}
