#include "fssim/render/render_job.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/progress.hpp"
#include "fssim/render/renderer.hpp"
#include "fssim/render/still_times.hpp"

namespace fssim {

namespace {

// A requested time may exceed the recorded span by this much (CSV rounding) [s].
constexpr double kSpanTol = 1e-9;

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
  if (!req.pip.empty() && cm.cameraId(req.pip) < 0)
    fail("pip", fmt::format("no camera '{}' in the model", req.pip));
  if (req.overlays.ghost && !opt.ghost)
    fail("overlays.ghost", "the ghost needs a second state table (the analytic model's run)");
  if (req.kind == RenderKind::Still) {
    for (double t : req.times) checkTime("times", t);
  } else {
    if (req.kind == RenderKind::Sheet && req.t_end < 0 && req.t_begin > t1 + kSpanTol)
      checkTime("span", req.t_begin);
    checkTime("span", req.t_begin);
    checkTime("span", req.t_end < 0 ? t1 : req.t_end);
  }
}

namespace {

// The inset's share of the frame's width and height, its margin and frame width [px].
constexpr int kPipFraction = 4;
constexpr int kPipMargin = 8;
constexpr int kPipBorder = 2;

// `inset` into the bottom-right corner of `frame`, in a light frame.
void pasteInset(const Image& inset, Image& frame) {
  const int x0 = frame.width - inset.width - kPipMargin;
  const int y0 = frame.height - inset.height - kPipMargin;
  if (x0 < kPipBorder || y0 < kPipBorder) return;
  for (int y = y0 - kPipBorder; y < y0 + inset.height + kPipBorder; ++y)
    for (int x = x0 - kPipBorder; x < x0 + inset.width + kPipBorder; ++x) {
      std::uint8_t* p = frame.pixel(x, y);
      p[0] = p[1] = p[2] = 230;
    }
  for (int y = 0; y < inset.height; ++y)
    std::copy_n(inset.pixel(0, y), static_cast<std::size_t>(inset.width) * 3,
                frame.pixel(x0, y0 + y));
}

// Everything the frames of one request are drawn with: renderer, poser, trails, a frame.
class FrameMaker {
 public:
  FrameMaker(const CompiledModel& cm, const StateTable& states, const RenderRequest& req,
             const RenderJobOptions& opt)
      : req_(req),
        opt_(opt),
        renderer_(cm, renderOptions(req, opt), opt.gl),
        poser_(cm, states),
        trails_(cm.mj(), poser_, renderer_),
        d_(mj_makeData(cm.mj())),
        frame_(renderer_.options().width, renderer_.options().height) {
    // Recorded thrust column of each testbed thruster (-1: not recorded).
    for (const auto& th : cm.testbed().base.actuators.thrusters.units) {
      const auto it = std::find(states.thrusters.begin(), states.thrusters.end(), th.name);
      thrust_col_.push_back(it == states.thrusters.end()
                                ? -1
                                : static_cast<int>(it - states.thrusters.begin()));
    }
    thrust_.assign(thrust_col_.size(), 0.0);
    rule_last_.assign(cm.testbed().links.size(), -std::numeric_limits<double>::infinity());
    marks_.assign(opt.rule_events.empty() ? 0 : rule_last_.size(), 0);
    if (!req.pip.empty()) {
      RenderOptions po = renderOptions(req, opt);
      po.camera = CameraSpec::named(req.pip);
      po.width = std::max(kMinRenderSize, (po.width / kPipFraction) & ~1);
      po.height = std::max(kMinRenderSize, (po.height / kPipFraction) & ~1);
      po.overlays.time = false;
      po.overlays.guides = false;
      po.overlays.base_trail = po.overlays.ee_trail = false;
      pip_ = std::make_unique<Renderer>(cm, po, opt.gl);
      pip_frame_ = Image(po.width, po.height);
    }
  }

  // One frame at time t: trails up to t, the interpolated pose, the ghost, the pixels.
  const Image& at(double t) {
    trails_.upTo(t);
    poser_.poseAt(t, d_.get());
    renderer_.recordTrail(d_.get());
    FrameOverlay ov;
    ov.time = t;
    if (req_.overlays.ghost) ov.ghost = interpolateBasePose(*opt_.ghost, t);
    // Events of the row at or before t: valves and wheel as recorded there.
    const StateTable& s = poser_.table();
    const int row = poser_.rowAtOrBefore(t);
    for (std::size_t k = 0; k < thrust_.size(); ++k)
      thrust_[k] = thrust_col_[k] < 0 ? 0.0 : s.thrustAt(row, thrust_col_[k]);
    ov.thrust = thrust_;
    if (!s.wheel_speed.empty()) ov.wheel_speed = s.wheel_speed[static_cast<std::size_t>(row)];
    markRule(t);
    ov.rule_marks = marks_;
    renderer_.renderFrame(d_.get(), ov, frame_);
    if (pip_) {
      pip_->renderFrame(d_.get(), ov, pip_frame_);
      pasteInset(pip_frame_, frame_);
    }
    return frame_;
  }

 private:
  static RenderOptions renderOptions(const RenderRequest& req, const RenderJobOptions& opt) {
    RenderOptions ro;
    const bool sheet = req.kind == RenderKind::Sheet;
    ro.width = sheet ? req.tileWidth() : req.width;
    ro.height = sheet ? req.tileHeight() : req.height;
    ro.camera = req.camera;
    ro.overlays = req.overlays;
    const int video = req.samples >= 0 ? req.samples : opt.video_samples;
    ro.samples = req.kind == RenderKind::Video ? video : kRenderSamples;
    return ro;
  }

  // marks_: the links whose last rule event at or before t is less than kRuleMarkSeconds old.
  // Frames come in time order; an earlier time starts the scan over.
  void markRule(double t) {
    const auto ev = opt_.rule_events;
    if (ev.empty()) return;
    if (t < last_t_) {
      next_event_ = 0;
      std::fill(rule_last_.begin(), rule_last_.end(), -std::numeric_limits<double>::infinity());
    }
    last_t_ = t;
    for (; next_event_ < ev.size() && ev[next_event_].t <= t + kSpanTol; ++next_event_) {
      const auto link = static_cast<std::size_t>(ev[next_event_].link);
      if (link < rule_last_.size()) rule_last_[link] = ev[next_event_].t;
    }
    for (std::size_t k = 0; k < marks_.size(); ++k)
      marks_[k] = t - rule_last_[k] < kRuleMarkSeconds ? 1 : 0;
  }

  const RenderRequest& req_;
  const RenderJobOptions& opt_;
  Renderer renderer_;
  const StatePoser poser_;
  TrailFeeder trails_;
  MjDataPtr d_;
  Image frame_;
  std::vector<int> thrust_col_;      // per testbed thruster: its column in the table, or -1
  std::vector<double> thrust_;       // per testbed thruster [N], this frame's
  std::vector<double> rule_last_;    // per link: time of its last rule event so far [s]
  std::vector<std::uint8_t> marks_;  // per link: marked this frame (empty: no events)
  std::size_t next_event_ = 0;       // first rule event not yet seen
  double last_t_ = -std::numeric_limits<double>::infinity();  // the previous frame's time [s]
  std::unique_ptr<Renderer> pip_;  // the picture-in-picture camera, or none
  Image pip_frame_;
};

}  // namespace

namespace {

RenderResult renderStills(FrameMaker& frames, const RenderRequest& req,
                          const RenderJobOptions& opt) {
  RenderResult result;
  // In time order, so the trails grow monotonically; files are named by time.
  std::vector<double> times = req.times;
  std::stable_sort(times.begin(), times.end());
  ProgressBar bar("render " + req.name, static_cast<long>(times.size()),
                  opt.progress && stderrIsTerminal());
  for (std::size_t k = 0; k < times.size(); ++k) {
    const auto path = opt.out_dir / stillFileName(req.name, times[k]);
    writePng(path, frames.at(times[k]));
    result.files.push_back(path);
    ++result.frames;
    bar.update(static_cast<long>(k + 1));
  }
  bar.finish();
  return result;
}

// The frames at evenly spaced times, tiled row by row into one PNG.
RenderResult renderSheet(FrameMaker& frames, const RenderRequest& req, double t_end,
                         const RenderJobOptions& opt) {
  RenderResult result;
  Image sheet(req.width, req.height);
  const int tw = req.tileWidth(), th = req.tileHeight();
  const std::vector<double> times = evenTimes(req.t_begin, t_end, req.frames);
  ProgressBar bar("render " + req.name, req.frames, opt.progress && stderrIsTerminal());
  for (int k = 0; k < req.frames; ++k) {
    const Image& tile = frames.at(times[static_cast<std::size_t>(k)]);
    const int x0 = (k % req.columns) * tw, y0 = (k / req.columns) * th;
    for (int y = 0; y < th; ++y)
      std::copy_n(tile.pixel(0, y), static_cast<std::size_t>(tw) * 3, sheet.pixel(x0, y0 + y));
    bar.update(k + 1);
  }
  bar.finish();
  const auto path = opt.out_dir / (req.name + ".png");
  writePng(path, sheet);
  result.files.push_back(path);
  result.frames = req.frames;
  return result;
}

}  // namespace

RenderRequest resolveRenderTimes(const RenderRequest& req, const StateTable& states) {
  RenderRequest q = req;
  if (q.kind == RenderKind::Still && q.auto_times) {
    for (double t : informativeTimes(states)) {
      const bool dup = std::any_of(q.times.begin(), q.times.end(), [&](double u) {
        return stillFileName(q.name, u) == stillFileName(q.name, t);
      });
      if (!dup) q.times.push_back(t);
    }
    q.auto_times = false;
  }
  return q;
}

RenderResult runRenderRequest(const CompiledModel& cm, const StateTable& states,
                              const RenderRequest& request, const RenderJobOptions& opt) {
  const RenderRequest req = resolveRenderTimes(request, states);
  checkRenderRequest(cm, states, req, opt);
  FrameMaker frames(cm, states, req, opt);
  const double t1 = states.tEnd();
  const double t_end = req.t_end < 0 ? t1 : req.t_end;
  if (req.kind == RenderKind::Still) return renderStills(frames, req, opt);
  if (req.kind == RenderKind::Sheet) return renderSheet(frames, req, t_end, opt);

  RenderResult result;
  const int n = req.frameCount(t_end);
  VideoWriter video(opt.out_dir / (req.name + ".mp4"), req.width, req.height, req.fps, opt.video);
  result.notice = video.notice();
  ProgressBar bar("render " + req.name, n, opt.progress && stderrIsTerminal());
  for (int i = 0; i < n; ++i) {
    video.write(frames.at(req.t_begin + i / req.fps));
    bar.update(i + 1);
  }
  video.finish();
  bar.finish();
  result.frames = n;
  result.files.push_back(video.output());
  return result;
}

Image renderStill(const CompiledModel& cm, const StateTable& states, const RenderRequest& req,
                  double t, const RenderJobOptions& opt) {
  RenderRequest still = req;
  still.kind = RenderKind::Still;
  still.times = {t};
  still.auto_times = false;
  checkRenderRequest(cm, states, still, opt);
  FrameMaker frames(cm, states, still, opt);
  return frames.at(t);
}

StateTable stateTableOf(const StateSamples& st, const Testbed& tb, const std::string& source) {
  StateTable out;
  out.source = source;
  for (const auto& L : tb.links) out.links.push_back(L.name);
  const int rows = st.rows();
  std::vector<int> cq;
  for (const auto& L : tb.links) cq.push_back(st.column("q_" + L.name));
  const int cx = st.column("base_x");
  // The base actuators' columns, where the testbed has them and they were recorded.
  auto has = [&](const std::string& c) {
    return std::find(st.columns.begin(), st.columns.end(), c) != st.columns.end();
  };
  std::vector<int> ct;
  for (const auto& th : tb.base.actuators.thrusters.units) {
    if (!has("thrust_" + th.name)) continue;
    out.thrusters.push_back(th.name);
    ct.push_back(st.column("thrust_" + th.name));
  }
  const int cw = has("wheel_speed") ? st.column("wheel_speed") : -1;
  std::vector<int> cv;  // x, y, yaw per recorded vehicle
  for (const auto& v : tb.vehicles) {
    if (!has(v.name + "_yaw")) continue;
    out.vehicles.push_back(v.name);
    for (const char* k : {"_x", "_y", "_yaw"}) cv.push_back(st.column(v.name + k));
  }
  out.t.reserve(static_cast<std::size_t>(rows));
  out.base.reserve(static_cast<std::size_t>(rows));
  out.q.reserve(static_cast<std::size_t>(rows) * out.links.size());
  for (int row = 0; row < rows; ++row) {
    out.t.push_back(st.at(row, st.column("t")));
    std::array<double, 7> p{};
    for (int k = 0; k < 7; ++k) p[static_cast<std::size_t>(k)] = st.at(row, cx + k);
    out.base.push_back(p);
    for (int c : cq) out.q.push_back(st.at(row, c));
    for (int c : ct) out.thrust.push_back(st.at(row, c));
    if (cw >= 0) out.wheel_speed.push_back(st.at(row, cw));
    for (int c : cv) out.vehicle_pose.push_back(st.at(row, c));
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
    // A shortened or stopped run renders what it recorded, and says what it left out.
    const auto past = std::remove_if(q.times.begin(), q.times.end(),
                                     [&](double t) { return t > t_end + 1e-9; });
    if (past != q.times.end()) {
      std::string ts;
      for (auto it = past; it != q.times.end(); ++it)
        ts += fmt::format("{}{:g}", ts.empty() ? "" : ", ", *it);
      RenderResult skipped;
      skipped.notice = fmt::format("render '{}': still{} at t = {} s past the run's end ({:g} s): "
                                   "not drawn",
                                   q.name, q.times.end() - past > 1 ? "s" : "", ts, t_end);
      out.push_back(std::move(skipped));
    }
    q.times.erase(past, q.times.end());
    if (q.kind == RenderKind::Still && q.times.empty() && !q.auto_times) continue;
    if (q.kind != RenderKind::Still && q.t_begin > t_end) {
      RenderResult skipped;
      skipped.notice = fmt::format("render '{}' starts at t = {:g} s, past the run's end ({:g} s): "
                                   "not drawn",
                                   q.name, q.t_begin, t_end);
      out.push_back(std::move(skipped));
      continue;
    }
    if (q.kind != RenderKind::Still && q.t_end > t_end) q.t_end = t_end;
    checkRenderRequest(cm, table, q, opt);
    todo.push_back(std::move(q));
  }
  for (const auto& q : todo) out.push_back(runRenderRequest(cm, table, q, opt));
  return out;
}

}  // namespace fssim
