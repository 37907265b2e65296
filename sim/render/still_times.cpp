#include "fssim/render/still_times.hpp"

#include <algorithm>
#include <cmath>

namespace fssim {

namespace {

double yawOf(const std::array<double, 7>& b) {
  const double w = b[3], x = b[4], y = b[5], z = b[6];
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

// e_q(i) = |q(i) - q(0)| (Euclidean, over the links).
double jointExcursion(const StateTable& s, int i) {
  double e2 = 0.0;
  for (std::size_t k = 0; k < s.links.size(); ++k) {
    const double dq = s.qAt(i, static_cast<int>(k)) - s.qAt(0, static_cast<int>(k));
    e2 += dq * dq;
  }
  return std::sqrt(e2);
}

// e = |p - p0| + kYawArm |yaw - yaw0| (yaw difference wrapped to [-pi, pi]).
double planarExcursion(double dx, double dy, double dz, double dyaw) {
  return std::hypot(dx, dy, dz) + kYawArm * std::abs(std::remainder(dyaw, 2.0 * M_PI));
}

// e_b(i): the base's excursion, or a recorded vehicle's when that is larger.
double baseExcursion(const StateTable& s, int i) {
  const auto& b = s.base[static_cast<std::size_t>(i)];
  const auto& b0 = s.base.front();
  double e = planarExcursion(b[0] - b0[0], b[1] - b0[1], b[2] - b0[2], yawOf(b) - yawOf(b0));
  for (std::size_t k = 0; k < s.vehicles.size(); ++k) {
    const auto v = s.vehicleAt(i, k), v0 = s.vehicleAt(0, k);
    e = std::max(e, planarExcursion(v[0] - v0[0], v[1] - v0[1], 0.0, v[2] - v0[2]));
  }
  return e;
}

bool jointsMoving(const StateTable& s, int i) {
  const double dt = s.t[static_cast<std::size_t>(i) + 1] - s.t[static_cast<std::size_t>(i)];
  if (!(dt > 0)) return false;
  for (std::size_t k = 0; k < s.links.size(); ++k) {
    const int j = static_cast<int>(k);
    if (std::abs(s.qAt(i + 1, j) - s.qAt(i, j)) > kMovingSpeed * dt) return true;
  }
  return false;
}

// The row of the largest excursion in rows [a, b] and its value.
template <class F>
std::pair<int, double> peakIn(const StateTable& s, int a, int b, F excursion) {
  int best = b;
  double e_best = -1.0;
  for (int i = a; i <= b; ++i) {
    const double e = excursion(s, i);
    if (e > e_best) e_best = e, best = i;
  }
  return {best, e_best};
}

}  // namespace

std::vector<Maneuver> findManeuvers(const StateTable& s) {
  std::vector<Maneuver> out;
  const int n = s.rows();
  if (n < 2) return out;
  // Row stretches [a, b] of joint motion, pauses shorter than kManeuverGap joined.
  std::vector<std::pair<int, int>> spans;
  for (int i = 0; i + 1 < n; ++i) {
    if (!jointsMoving(s, i)) continue;
    if (!spans.empty() && s.t[static_cast<std::size_t>(i)] -
                                  s.t[static_cast<std::size_t>(spans.back().second)] <
                              kManeuverGap)
      spans.back().second = i + 1;
    else
      spans.emplace_back(i, i + 1);
  }
  for (const auto& [a, b] : spans) {
    const auto [row, e] = peakIn(s, a, b, jointExcursion);
    out.push_back({s.t[static_cast<std::size_t>(a)], s.t[static_cast<std::size_t>(b)],
                   s.t[static_cast<std::size_t>(row)], e});
  }
  if (out.empty()) {
    const auto [row, e] = peakIn(s, 0, n - 1, baseExcursion);
    out.push_back({s.tBegin(), s.tEnd(), s.t[static_cast<std::size_t>(row)], e});
  }
  return out;
}

std::vector<double> informativeTimes(const StateTable& s) {
  if (s.rows() == 0) return {};
  std::vector<Maneuver> mv = findManeuvers(s);
  // The largest excursions first, so that a cap keeps the maneuvers that show the most.
  std::stable_sort(mv.begin(), mv.end(),
                   [](const Maneuver& a, const Maneuver& b) { return a.peak > b.peak; });
  std::vector<double> kept;
  auto keep = [&](double t) {
    if (static_cast<int>(kept.size()) >= kMaxAutoStills) return;
    for (double k : kept)
      if (std::abs(k - t) < kMinStillGap) return;
    kept.push_back(t);
  };
  // The largest excursion, the run's end, then every maneuver's peak and end.
  keep(mv.front().t_peak);
  keep(s.tEnd());
  for (const Maneuver& m : mv) {
    keep(m.t_peak);
    keep(m.t_end);
  }
  // A single still so far (the largest excursion at the run's end: a base drifting to it, a
  // joint tracking up to it): each maneuver's middle row shows it on its way.
  if (kept.size() == 1)
    for (const Maneuver& m : mv) {
      const auto it = std::upper_bound(s.t.begin(), s.t.end(), 0.5 * (m.t_begin + m.t_end));
      keep(*std::prev(it));  // the row at or before the middle (the first row is at t_begin)
    }
  std::sort(kept.begin(), kept.end());
  return kept;
}

std::vector<double> evenTimes(double t0, double t1, int n) {
  std::vector<double> out;
  if (n <= 0) return out;
  if (n == 1) return {t1};
  for (int i = 0; i < n; ++i) out.push_back(i == n - 1 ? t1 : t0 + (t1 - t0) * i / (n - 1));
  return out;
}

}  // namespace fssim
