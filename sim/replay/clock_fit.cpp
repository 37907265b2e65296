// The time bases of a lab log (fssim/replay/clock_fit.hpp).
#include "fssim/replay/clock_fit.hpp"

#include <algorithm>
#include <cmath>

namespace fssim::replay {

ClockFit fitLine(const std::vector<double>& n, const std::vector<int64_t>& h) {
  ClockFit f;
  if (h.empty()) return f;
  // Centred sums, relative to the first sample (ns since 1970 lose digits in a double).
  const int64_t h0 = h.front();
  const double m = static_cast<double>(n.size());
  double sn = 0, sh = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    sn += n[i];
    sh += static_cast<double>(h[i] - h0);
  }
  const double nm = sn / m, hm = sh / m;
  double snn = 0, snh = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    snn += (n[i] - nm) * (n[i] - nm);
    snh += (n[i] - nm) * (static_cast<double>(h[i] - h0) - hm);
  }
  f.period_ns = snn > 0 ? snh / snn : 0.0;
  f.a_ns = static_cast<double>(h0) + hm - f.period_ns * nm;
  double ss = 0;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const double e = static_cast<double>(h[i] - h0) - (hm + f.period_ns * (n[i] - nm));
    ss += e * e;
    if (std::abs(e) > f.max_ns) {
      f.max_ns = std::abs(e);
      f.max_at = static_cast<int64_t>(i);
    }
  }
  f.rms_ns = std::sqrt(ss / m);
  if (snn > 0 && f.period_ns != 0.0)
    f.period_sigma_rel = f.rms_ns / std::sqrt(snn) / std::abs(f.period_ns);
  return f;
}

std::vector<int64_t> tickIndices(const std::vector<int64_t>& h) {
  std::vector<int64_t> n(h.size(), -1);
  if (h.empty()) return n;
  std::vector<int64_t> d;
  for (std::size_t i = 1; i < h.size(); ++i)
    if (h[i] > h[i - 1]) d.push_back(h[i] - h[i - 1]);
  double p = 1.0;
  if (!d.empty()) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
    p = static_cast<double>(d[d.size() / 2]);
  }
  n[0] = 0;
  int64_t last = 0;
  int64_t h_last = h[0];
  for (std::size_t i = 1; i < h.size(); ++i) {
    const auto inc = std::llround(static_cast<double>(h[i] - h_last) / p);
    if (inc <= 0) continue;  // the same tick again: a duplicate or a reordered datagram
    last += inc;
    h_last = h[i];
    n[i] = last;
  }
  return n;
}

}  // namespace fssim::replay
