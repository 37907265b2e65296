// The Vicon half of a replay (vicon_pass.hpp).
#include "replay/vicon_pass.hpp"

#include <algorithm>
#include <cmath>

namespace fssim::replay {

namespace {
bool complete(const ViconFrame& f) {
  return std::all_of(f.objects.begin(), f.objects.end(), [](const ViconPose& o) { return o.seen; });
}
constexpr double kDeterminedM2 = 1e-12;  // (1 um)^2 per frame
}  // namespace

ViconPass::ViconPass(const Simulation& sim, std::size_t n_objects, long steps)
    : truth_(sim.model(), devices::MocapConfig{}, 0), n_obj_(n_objects) {
  pose_.reserve(static_cast<std::size_t>(steps + 1) * 3 * n_obj_);
  moving_.reserve(static_cast<std::size_t>(steps + 1));
  truth_.capture(sim.mj(), sim.data(), sample_);  // sized once
}

void ViconPass::record(const Simulation& sim, bool moving) {
  truth_.capture(sim.mj(), sim.data(), sample_);
  for (std::size_t j = 0; j < n_obj_; ++j) {
    const devices::Pose2& p = j == 0 ? sample_.base : sample_.ee[j - 1];
    pose_.push_back(p.x);
    pose_.push_back(p.y);
    pose_.push_back(p.theta);
  }
  moving_.push_back(moving ? 1 : 0);
}

long ViconPass::stepOf(const Alignment& a, std::size_t i, long shift, double drift) const {
  if (a.frame_step[i] < 0) return -1;
  const double x = a.frame_at[i];
  return std::lround(x + static_cast<double>(shift) + drift * (x - a.frame_at.front()));
}

double ViconPass::cost(const LogStreams& s, const Alignment& a, long shift, double drift,
                       long margin) const {
  const long last = static_cast<long>(moving_.size()) - 1;
  double c = 0.0;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const long k = a.frame_step[i];
    if (k < margin || k + margin > last || !complete(s.frames[i])) continue;
    const double* p = pose(stepOf(a, i, shift, drift));
    for (std::size_t j = 0; j < n_obj_; ++j) {
      const ViconPose& o = s.frames[i].objects[j];
      c += (o.x - p[3 * j]) * (o.x - p[3 * j]) + (o.y - p[3 * j + 1]) * (o.y - p[3 * j + 1]);
    }
  }
  return c;
}

ViconLag ViconPass::estimateLag(const LogStreams& s, const Alignment& a, long max_shift,
                                double max_drift) const {
  const double span = std::max(1.0, static_cast<double>(moving_.size()));
  const double delta = 0.5 / span;
  const long nd = std::min(kMaxDrifts, static_cast<long>(std::ceil(max_drift / delta)));
  const long margin =
      max_shift + static_cast<long>(std::ceil(static_cast<double>(nd) * delta * span)) + 1;
  ViconLag lag;
  lag.cost_unshifted = cost(s, a, 0, 0.0, margin);
  lag.cost_best = lag.cost_unshifted;
  double worst = lag.cost_unshifted;
  for (long dj = 0; dj <= nd; ++dj)
    for (const long j : {-dj, dj})
      for (long d = 0; d <= max_shift; ++d)
        for (const long sh : {-d, d}) {
          const double c = cost(s, a, sh, static_cast<double>(j) * delta, margin);
          worst = std::max(worst, c);
          if (c < lag.cost_best) {
            lag.cost_best = c;
            lag.shift = sh;
            lag.drift = static_cast<double>(j) * delta;
          }
        }
  lag.determined = worst - lag.cost_best > kDeterminedM2 * static_cast<double>(s.frames.size());
  if (!lag.determined) lag = {0, 0.0, false, lag.cost_unshifted, lag.cost_unshifted};
  return lag;
}

void ViconPass::compare(const LogStreams& s, const Alignment& a, const ViconLag& lag,
                        ReplayResult& r, ResidualStats& stats) const {
  const long last = static_cast<long>(moving_.size()) - 1;
  const double dt = a.dt;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const ViconFrame& f = s.frames[i];
    const long k = stepOf(a, i, lag.shift, lag.drift);
    if (a.frame_step[i] < 0 || k < 0 || k > last || !complete(f)) continue;
    const bool mv = moving(k);
    const double head[4] = {static_cast<double>(k) * dt, static_cast<double>(f.frame),
                            static_cast<double>(f.record), mv ? 1.0 : 0.0};
    r.vicon_rows.insert(r.vicon_rows.end(), head, head + 4);
    const double* p = pose(k);
    for (std::size_t j = 0; j < n_obj_; ++j) {
      const ViconPose& o = f.objects[j];
      const double lg[3] = {o.x, o.y, o.yaw};
      const double rs[3] = {o.x - p[3 * j], o.y - p[3 * j + 1], angleDiff(o.yaw, p[3 * j + 2])};
      r.vicon_rows.insert(r.vicon_rows.end(), lg, lg + 3);
      r.vicon_rows.insert(r.vicon_rows.end(), p + 3 * j, p + 3 * j + 3);
      r.vicon_rows.insert(r.vicon_rows.end(), rs, rs + 3);
      for (std::size_t ax = 0; ax < 3; ++ax) stats.add(3 * j + ax, rs[ax], mv);
    }
  }
}

}  // namespace fssim::replay
