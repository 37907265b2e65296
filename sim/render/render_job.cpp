#include "fssim/render/render_job.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/progress.hpp"
#include "fssim/render/renderer.hpp"

namespace fssim {

namespace {

// A requested time may exceed the recorded span by this much (CSV rounding) [s].
constexpr double kSpanTol = 1e-9;
// Stills are anti-aliased (a few frames: the cost is small); videos use the model's setting.
constexpr int kStillSamples = 4;

// Feeds recorded samples into the renderer's trails in time order, up to a given time.
class TrailFeeder {
 public:
  TrailFeeder(const mjModel* m, const StatePoser& poser, Renderer& r)
      : m_(m), poser_(poser), r_(r), d_(mj_makeData(m)) {}

  void upTo(double t) {
    const StateTable& s = poser_.table();
    while (next_ < s.rows() && s.t[next_] <= t + kSpanTol) {
      poser_.setRow(next_, d_.get());
      mj_kinematics(m_, d_.get());
      r_.recordTrail(d_.get());
      ++next_;
    }
  }
  void restart() {
    next_ = 0;
    r_.clearTrails();
  }

 private:
  const mjModel* m_;
  const StatePoser& poser_;
  Renderer& r_;
  MjDataPtr d_;
  int next_ = 0;
};

}  // namespace

std::string stillFileName(const std::string& name, double t) {
  return fmt::format("{}_t{:.3f}.png", name, t);
}

void checkRenderRequest(const CompiledModel& cm, const StateTable& states, const RenderRequest& req,
                        const RenderJobOptions& opt) {
  validateRenderRequest(req);
  auto fail = [&](const std::string& key, const std::string& msg) {
    throw InputError(req.file, req.line, key, msg);
  };
  const double t0 = states.tBegin(), t1 = states.tEnd();
  auto checkTime = [&](const std::string& key, double t) {
    if (t < t0 - kSpanTol || t > t1 + kSpanTol)
      fail(key, fmt::format("t = {} s is outside the recorded span [{}, {}] s of {}", t, t0, t1,
                            states.source));
  };
  if (!req.camera.isFree() && cm.cameraId(req.camera.name) < 0) {
    const mjModel* m = cm.mj();
    std::string names;
    for (int c = 0; c < m->ncam; ++c)
      names += (c ? ", " : "") + std::string(mj_id2name(m, mjOBJ_CAMERA, c));
    fail("camera",
         fmt::format("no camera '{}' in the model (cameras: {})", req.camera.name, names));
  }
  if (req.overlays.ghost && !opt.ghost)
    fail("overlays.ghost", "the ghost needs a second state table (the analytic model's run)");
  if (req.kind == RenderKind::Still) {
    for (double t : req.times) checkTime("times", t);
  } else {
    checkTime("span", req.t_begin);
    checkTime("span", req.t_end < 0 ? t1 : req.t_end);
  }
}

RenderResult runRenderRequest(const CompiledModel& cm, const StateTable& states,
                              const RenderRequest& req, const RenderJobOptions& opt) {
  checkRenderRequest(cm, states, req, opt);
  const mjModel* m = cm.mj();
  const double t1 = states.tEnd();
  RenderOptions ro;
  ro.width = req.width;
  ro.height = req.height;
  ro.camera = req.camera;
  ro.overlays = req.overlays;
  if (req.kind == RenderKind::Still) ro.samples = kStillSamples;
  Renderer renderer(cm, ro, opt.gl);
  const StatePoser poser(cm, states);
  TrailFeeder trails(m, poser, renderer);
  MjDataPtr d(mj_makeData(m));
  Image frame(req.width, req.height);
  RenderResult result;

  // One frame at time t: trails up to t, the interpolated pose, the ghost, the pixels.
  auto renderAt = [&](double t) {
    trails.upTo(t);
    poser.poseAt(t, d.get());
    renderer.recordTrail(d.get());
    FrameOverlay ov;
    ov.time = t;
    if (req.overlays.ghost) ov.ghost = interpolateBasePose(*opt.ghost, t);
    renderer.renderFrame(d.get(), ov, frame);
  };

  if (req.kind == RenderKind::Still) {
    // In time order, so the trails grow monotonically; files are named by time.
    std::vector<std::size_t> order(req.times.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return req.times[a] < req.times[b]; });
    ProgressBar bar("render " + req.name, static_cast<long>(order.size()),
                    opt.progress && stderrIsTerminal());
    for (std::size_t k = 0; k < order.size(); ++k) {
      const double t = req.times[order[k]];
      renderAt(t);
      const auto path = opt.out_dir / stillFileName(req.name, t);
      writePng(path, frame);
      result.files.push_back(path);
      ++result.frames;
      bar.update(static_cast<long>(k + 1));
    }
    bar.finish();
    return result;
  }

  const double t_end = req.t_end < 0 ? t1 : req.t_end;
  const int n = req.frameCount(t_end);
  VideoWriter video(opt.out_dir / (req.name + ".mp4"), req.width, req.height, req.fps, opt.video);
  result.notice = video.notice();
  ProgressBar bar("render " + req.name, n, opt.progress && stderrIsTerminal());
  for (int i = 0; i < n; ++i) {
    renderAt(req.t_begin + i / req.fps);
    video.write(frame);
    bar.update(i + 1);
  }
  video.finish();
  bar.finish();
  result.frames = n;
  result.files.push_back(video.output());
  return result;
}

StateTable stateTableOf(const StateSamples& st, const Testbed& tb, const std::string& source) {
  StateTable out;
  out.source = source;
  for (const auto& L : tb.links) out.links.push_back(L.name);
  const int rows = st.rows();
  std::vector<int> cq;
  for (const auto& L : tb.links) cq.push_back(st.column("q_" + L.name));
  const int cx = st.column("base_x");
  out.t.reserve(static_cast<std::size_t>(rows));
  out.base.reserve(static_cast<std::size_t>(rows));
  out.q.reserve(static_cast<std::size_t>(rows) * out.links.size());
  for (int row = 0; row < rows; ++row) {
    out.t.push_back(st.at(row, st.column("t")));
    std::array<double, 7> p{};
    for (int k = 0; k < 7; ++k) p[static_cast<std::size_t>(k)] = st.at(row, cx + k);
    out.base.push_back(p);
    for (int c : cq) out.q.push_back(st.at(row, c));
  }
  return out;
}

std::vector<RenderResult> renderRecorded(const CompiledModel& cm, const StateSamples& st,
                                         double t_end, const std::vector<RenderRequest>& reqs,
                                         const RenderJobOptions& opt) {
  std::vector<RenderResult> out;
  if (st.rows() == 0) return out;
  const StateTable table = stateTableOf(st, cm.testbed(), (opt.out_dir / "state.csv").string());
  std::vector<RenderRequest> todo;
  for (const auto& req : reqs) {
    RenderRequest q = req;
    // A shortened or stopped run renders what it recorded.
    q.times.erase(std::remove_if(q.times.begin(), q.times.end(),
                                 [&](double t) { return t > t_end + 1e-9; }),
                  q.times.end());
    if (q.kind == RenderKind::Still && q.times.empty()) continue;
    if (q.kind == RenderKind::Video && q.t_begin > t_end) continue;
    if (q.kind == RenderKind::Video && q.t_end > t_end) q.t_end = t_end;
    checkRenderRequest(cm, table, q, opt);
    todo.push_back(std::move(q));
  }
  for (const auto& q : todo) out.push_back(runRenderRequest(cm, table, q, opt));
  return out;
}

}  // namespace fssim
