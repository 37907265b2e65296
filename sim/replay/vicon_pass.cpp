// The Vicon half of a replay (vicon_pass.hpp).
#include "replay/vicon_pass.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fssim::replay {

namespace {
bool complete(const ViconFrame& f) {
  return std::all_of(f.objects.begin(), f.objects.end(), [](const ViconPose& o) { return o.seen; });
}
constexpr double kDeterminedM2 = 1e-12;  // (1 um)^2 per frame
constexpr double kRoundOffM2 = 1e-24;    // (1e-12 m)^2 per frame: costs this close are equal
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

long ViconPass::stepOf(const Alignment& a, std::size_t i, double shift, double drift) const {
  const double x = a.frame_at[i];
  return std::lround(x + shift + drift * (x - a.frame_at.front()));
}

double ViconPass::cost(const LogStreams& s, const Alignment& a, double shift, double drift,
                       long margin) const {
  const long last = static_cast<long>(moving_.size()) - 1;
  double c = 0.0;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const long k = a.frame_step[i];
    if (k < margin || k + margin > last || !complete(s.frames[i])) continue;  // all in range
    // The drift term grows with the frame's distance from the first one, which may lie long
    // before t = 0 (a recorder started before the links): a shifted step outside the replay
    // takes no part either.
    const long ks = stepOf(a, i, shift, drift);
    if (ks < 0 || ks > last) continue;
    const double* p = pose(ks);
    for (std::size_t j = 0; j < n_obj_; ++j) {
      const ViconPose& o = s.frames[i].objects[j];
      c += (o.x - p[3 * j]) * (o.x - p[3 * j]) + (o.y - p[3 * j + 1]) * (o.y - p[3 * j + 1]);
    }
  }
  return c;
}

double ViconPass::search(const LogStreams& s, const Alignment& a, long margin, double shift0,
                         double ds, long ns, double drift0, double dd, long nd,
                         ViconLag& lag) const {
  // The least cost is often a small region of (s, d) (the rounding to steps): its centre.
  const double tol = kRoundOffM2 * static_cast<double>(s.frames.size());
  double worst = 0.0, sum_s = 0.0, sum_d = 0.0, n = 0.0;
  for (long dj = 0; dj <= nd; ++dj)
    for (const long j : {-dj, dj})
      for (long di = 0; di <= ns; ++di)
        for (const long i : {-di, di}) {
          const double sh = shift0 + static_cast<double>(i) * ds;
          const double dr = drift0 + static_cast<double>(j) * dd;
          const double c = cost(s, a, sh, dr, margin);
          worst = std::max(worst, c);
          if (c < lag.cost_best - tol) {
            lag.cost_best = c;
            sum_s = sum_d = n = 0.0;
          }
          if (c <= lag.cost_best + tol) {
            lag.cost_best = std::min(lag.cost_best, c);
            sum_s += sh;
            sum_d += dr;
            n += 1.0;
          }
        }
  if (n > 0) {
    lag.shift = sum_s / n;
    lag.drift = sum_d / n;
  }
  return worst;
}

ViconLag ViconPass::estimateLag(const LogStreams& s, const Alignment& a, long max_shift,
                                double max_drift) const {
  const double span = std::max(1.0, static_cast<double>(moving_.size()));
  const double delta = 0.5 / span;
  const long nd = std::min(kMaxDrifts, static_cast<long>(std::ceil(max_drift / delta)));
  const long margin =
      max_shift + 2 + static_cast<long>(std::ceil(static_cast<double>(nd + 1) * delta * span));
  ViconLag lag;
  lag.cost_unshifted = cost(s, a, 0.0, 0.0, margin);
  lag.cost_best = lag.cost_unshifted;
  double worst = search(s, a, margin, 0.0, 1.0, max_shift, 0.0, delta, nd, lag);
  // Finer around the best, over the frames that stay in the replay there.
  const double s0 = std::round(lag.shift), d0 = delta * std::round(lag.drift / delta);
  const auto fine =
      static_cast<long>(std::ceil(std::abs(s0) + 2.5 + (std::abs(d0) + delta) * span));
  lag.cost_best = std::numeric_limits<double>::infinity();
  worst = std::max(worst, search(s, a, fine, s0, 0.1, 10, d0, 0.2 * delta, 5, lag));
  lag.determined = worst - lag.cost_best > kDeterminedM2 * static_cast<double>(s.frames.size());
  if (!lag.determined) return {0.0, 0.0, false, false, lag.cost_unshifted, lag.cost_unshifted};
  // The least cost at the edge of the range searched: the truth may lie beyond it.
  lag.at_edge = std::abs(lag.shift) >= static_cast<double>(max_shift) - 0.5 ||
                (nd > 0 && std::abs(lag.drift) >= (static_cast<double>(nd) - 0.5) * delta);
  lag.determined = !lag.at_edge;
  return lag;
}

void ViconPass::compare(const LogStreams& s, const Alignment& a, const ViconLag& lag,
                        ReplayResult& r, ResidualStats& stats) const {
  const long last = static_cast<long>(moving_.size()) - 1;
  const double dt = a.dt;
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    const ViconFrame& f = s.frames[i];
    const long k = stepOf(a, i, lag.shift, lag.drift);
    if (k < 0 || k > last || !complete(f)) continue;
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
