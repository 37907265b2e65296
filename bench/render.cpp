// Frames per second of a 10-s (4 s at 1920x1080), 30-fps video of the nominal testbed, encoded to
// H.264 MP4 (fssim's renderer with overlays + the ffmpeg pipe), beside a reference written the way
// MuJoCo's `record` sample does it with OSMesa (per frame: mjv_updateScene, mjr_render, the time
// overlay, mjr_readPixels of colour and depth, the depth inset, raw RGB appended to a file), on the
// same model and the same recorded states in the same run. Reports the ratio (target >= 0.80). At
// 1920x1080 fssim's video also carries a picture-in-picture of the tracking camera and both are
// anti-aliased as the stills (RenderJobOptions::video_samples = kRenderSamples): the sample's offscreen buffer is
// made from the model with `offsamples` set to that count, as the record sample would on a
// model that asks for it. Smaller sizes draw the videos' default (no multisampling) on both.
//
//   bench_render [--benchmark_repetitions=3] [--benchmark_filter=/640/]
#include <benchmark/benchmark.h>
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/render/render_job.hpp"
#include "rate_reporter.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;

constexpr double kDuration = 10.0;  // [s] simulated
// [s] of it rendered at 1920x1080 and above (121 frames: minutes, not ten, on the software
// rasteriser of a shared machine).
constexpr double kShortDuration = 4.0;
constexpr double kFps = 30.0;
constexpr double kStateRate = 100.0;  // [Hz] recorded samples

const Testbed& testbed() {
  static const Testbed tb = loadTestbed(FSSIM_SOURCE_DIR "/models/fss_marsman_nominal.yaml");
  return tb;
}

// The generated model with an offscreen buffer for the largest size benchmarked.
const CompiledModel& compiled() {
  static const CompiledModelPtr m = [] {
    ModelOptions mo;
    mo.offwidth = 1920;
    mo.offheight = 1080;
    mo.timestep = testbed().timestep;
    return CompiledModel::build(testbed(), mo);
  }();
  return *m;
}
const mjModel* model() { return compiled().mj(); }

// A recorded maneuver: the base drifts and turns, every joint swings.
const StateTable& states() {
  static const StateTable s = [] {
    StateTable t;
    t.source = "synthetic";
    for (const Link& L : testbed().links) t.links.push_back(L.name);
    const int n = static_cast<int>(kDuration * kStateRate) + 1;
    for (int i = 0; i < n; ++i) {
      const double time = i / kStateRate;
      const double yaw = 0.4 * std::sin(0.3 * time);
      t.t.push_back(time);
      t.base.push_back({-0.4 + 0.06 * time, 0.3 * std::sin(0.25 * time), 0.25, std::cos(yaw / 2),
                        0.0, 0.0, std::sin(yaw / 2)});
      for (std::size_t j = 0; j < t.links.size(); ++j)
        t.q.push_back(0.8 * std::sin((0.5 + 0.2 * j) * time + j));
    }
    return t;
  }();
  return s;
}

fs::path scratch() {
  static const fs::path p = [] {
    fs::path d = fs::temp_directory_path() / ("fssim_bench_render_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return p;
}

double durationFor(int width) { return width >= 1920 ? kShortDuration : kDuration; }
int frameCount(int width) {
  return static_cast<int>(std::floor(durationFor(width) * kFps + 1e-9)) + 1;
}

// The reference: MuJoCo's record sample loop (OSMesa build) on the same context type.
void BM_RecordReference(benchmark::State& st) {
  const int W = static_cast<int>(st.range(0)), H = static_cast<int>(st.range(1));
  const int samples = static_cast<int>(st.range(2));
  const mjModel* m = model();
  auto gl = OffscreenGl::shared();
  const StatePoser poser(compiled(), states());
  MjDataPtr d(mj_makeData(m));
  std::vector<unsigned char> rgb(static_cast<std::size_t>(W) * H * 3);
  std::vector<float> depth(static_cast<std::size_t>(W) * H);
  const fs::path raw = scratch() / "reference.raw";
  const int n = frameCount(W);
  for (auto _ : st) {
    mjvScene scn;
    mjvCamera cam;
    mjvOption opt;
    mjrContext con;
    mjv_defaultScene(&scn);
    mjv_defaultCamera(&cam);
    mjv_defaultOption(&opt);
    mjr_defaultContext(&con);
    mjv_makeScene(m, &scn, 2000);
    mjModel* aa = mj_copyModel(nullptr, m);  // the same model, anti-aliased as fssim's frames
    aa->vis.quality.offsamples = samples;
    mjr_makeContext(aa, &con, 200);
    mj_deleteModel(aa);
    mjr_setBuffer(mjFB_OFFSCREEN, &con);
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = compiled().cameraId("oblique");
    const mjrRect viewport{0, 0, W, H};
    FILE* fp = std::fopen(raw.c_str(), "wb");
    for (int i = 0; i < n; ++i) {
      const double t = i / kFps;
      poser.poseAt(t, d.get());
      mjv_updateScene(m, d.get(), &opt, nullptr, &cam, mjCAT_ALL, &scn);
      mjr_render(viewport, &scn, &con);
      char stamp[50];
      std::snprintf(stamp, sizeof(stamp), "Time = %.3f", t);
      mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, stamp, nullptr, &con);
      mjr_readPixels(rgb.data(), depth.data(), viewport, &con);
      // Depth inset in the lower-left corner, as the sample does.
      const int NS = 3;
      for (int r = 0; r < H; r += NS)
        for (int c = 0; c < W; c += NS) {
          const int adr = (r / NS) * W + c / NS;
          rgb[3 * adr] = rgb[3 * adr + 1] = rgb[3 * adr + 2] =
              static_cast<unsigned char>((1.0f - depth[r * W + c]) * 255.0f);
        }
      std::fwrite(rgb.data(), 3, static_cast<std::size_t>(W) * H, fp);
    }
    std::fclose(fp);
    mjr_freeContext(&con);
    mjv_freeScene(&scn);
  }
  st.SetItemsProcessed(st.iterations() * n);
}

// fssim: the full video job (renderer with time, trails; MP4 through ffmpeg).
void BM_FssimVideo(benchmark::State& st) {
  const int W = static_cast<int>(st.range(0)), H = static_cast<int>(st.range(1));
  RenderRequest req;
  req.kind = RenderKind::Video;
  req.name = fmt::format("bench_{}x{}", W, H);
  req.width = W;
  req.height = H;
  req.fps = kFps;
  req.t_begin = 0.0;
  req.t_end = durationFor(W);
  req.camera = CameraSpec::named("oblique");
  if (st.range(2)) req.pip = "track";  // picture-in-picture of the tracking camera
  const int samples = static_cast<int>(st.range(3));
  RenderJobOptions opt;
  opt.out_dir = scratch();
  opt.progress = false;
  opt.gl = OffscreenGl::shared();
  opt.video_samples = samples;
  int frames = 0;
  for (auto _ : st) {
    const RenderResult r = runRenderRequest(compiled(), states(), req, opt);
    if (!r.notice.empty()) st.SkipWithError(r.notice.c_str());
    frames += r.frames;
  }
  st.SetItemsProcessed(frames);
}

BENCHMARK(BM_RecordReference)
    ->Args({640, 480, 0})
    ->Args({1280, 720, 0})
    ->Args({1920, 1080, kRenderSamples})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);
BENCHMARK(BM_FssimVideo)
    ->Args({640, 480, 0, 0})
    ->Args({1280, 720, 0, 0})
    ->Args({1920, 1080, 1, kRenderSamples})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

// The ratio of fssim's frame rate to the reference's at each size.
void printRatios(const bench::RateReporter& rep) {
  for (const auto& [size, ours] : {std::pair<const char*, const char*>{"640/480/0", "640/480/0/0"},
                                   {"1280/720/0", "1280/720/0/0"},
                                   {"1920/1080/4", "1920/1080/1/4"}}) {
    const auto ref = rep.rate(fmt::format("BM_RecordReference/{}/iterations:1/real_time", size));
    const auto our = rep.rate(fmt::format("BM_FssimVideo/{}/iterations:1/real_time", ours));
    if (!ref || !our) continue;
    fmt::print(
        "{:11s} record-style raw {:6.1f} frames/s  fssim MP4{} {:6.1f} frames/s  ratio {:.3f} "
        "(target >= 0.80)\n",
        size, *ref, std::string(ours).find("/1/") != std::string::npos ? " + inset" : "", *our,
        *our / *ref);
  }
}

}  // namespace
}  // namespace fssim

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  fssim::bench::RateReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  fssim::printRatios(reporter);
  benchmark::Shutdown();
  std::error_code ec;
  std::filesystem::remove_all(fssim::scratch(), ec);
  return 0;
}
