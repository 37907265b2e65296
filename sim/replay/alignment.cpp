// The clocks of a lab log mapped onto the replay's time (alignment.hpp).
#include "replay/alignment.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fssim/replay/replay.hpp"
#include "fssim/util/error.hpp"

namespace fssim::replay {

namespace {

// Datagrams on each side of a clock jump whose median residuals are compared.
constexpr std::size_t kJumpWindow = 9;
// Datagrams after (and before) a long gap that show it is a pause, not one absurd timestamp.
constexpr std::size_t kGapConfirm = 3;

// One stream's samples for a fit: index n, host time h, record.
struct Series {
  std::vector<double> n;
  std::vector<int64_t> h, rec;
};

// Median of v[from, from + n).
double medianOf(const std::vector<double>& v, std::size_t from, std::size_t n) {
  std::vector<double> w(v.begin() + static_cast<std::ptrdiff_t>(from),
                        v.begin() + static_cast<std::ptrdiff_t>(from + n));
  std::nth_element(w.begin(), w.begin() + static_cast<std::ptrdiff_t>(n / 2), w.end());
  return w[n / 2];
}

// A gap between two datagrams of a stream beyond kMaxGapPeriods of its own period (the median
// interval per index) with fewer than kGapConfirm datagrams on one side of it: an absurd
// timestamp (its neighbours disagree with it; at a stream's end it would lengthen the replay to
// it) or a host clock that jumped. A pause followed by more data is accepted, but the stream's
// span must stay within kMaxIndicesPerDatagram of its datagrams (the per-tick arrays are sized
// from it). Refused at the datagram after the gap, or at the last one.
void checkGaps(const LogStreams& s, const Series& x, const std::string& what) {
  std::vector<double> per;
  for (std::size_t i = 1; i < x.h.size(); ++i)
    if (x.n[i] > x.n[i - 1])
      per.push_back(static_cast<double>(x.h[i] - x.h[i - 1]) / (x.n[i] - x.n[i - 1]));
  if (per.empty()) return;
  const double p = medianOf(per, 0, per.size());
  const std::size_t n = x.h.size();
  for (std::size_t i = 1; i < n; ++i) {
    const double gap = static_cast<double>(x.h[i] - x.h[i - 1]);
    if (gap > kMaxGapPeriods * std::max(p, 1.0) && std::min(i, n - i) < kGapConfirm)
      recordError(s, x.rec[i],
                  fmt::format("{}: nothing for {:.3f} s after record {} (more than {:.0f} of its "
                              "periods of {:.3f} ms) with {} datagram(s) on its far side: the host "
                              "clock jumped, or a timestamp is absurd; cut the log there",
                              what, gap * 1e-9, x.rec[i - 1], kMaxGapPeriods, p * 1e-6,
                              std::min(i, n - i)));
  }
  const double span = x.n.back() - x.n.front();
  if (span > kMaxIndicesPerDatagram * static_cast<double>(n))
    recordError(s, x.rec.back(),
                fmt::format("{}: {:.0f} periods from the first datagram to the last for {} "
                            "datagrams (more than {:.0f} per datagram): the host clock jumped, or "
                            "a timestamp is absurd; cut the log there",
                            what, span, n, kMaxIndicesPerDatagram));
}

// A host clock jump is a step in the level of the residuals: the median of the kJumpWindow
// residuals after a datagram minus that of the kJumpWindow before it beyond `limit_ns`
// (one late datagram, or a short burst of them, is not). Refused at the largest step.
ClockFit fitChecked(const LogStreams& s, const Series& x, double limit_ns,
                    const std::string& what) {
  if (x.h.size() < 2)
    throw InputError(
        s.datagrams_file.string(), 0, what,
        fmt::format("{}: fewer than two datagrams, its clock cannot be estimated", what));
  checkGaps(s, x, what);
  const ClockFit f = fitLine(x.n, x.h);
  const std::size_t w = kJumpWindow, n = x.h.size();
  if (n < 2 * w) return f;
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i) e[i] = static_cast<double>(x.h[i]) - f.at(x.n[i]);
  std::size_t at = 0;
  double worst = 0.0;
  for (std::size_t i = w; i + w <= n; ++i) {
    const double step = std::abs(medianOf(e, i, w) - medianOf(e, i - w, w));
    if (step > worst) {
      worst = step;
      at = i;
    }
  }
  if (worst <= limit_ns) return f;
  recordError(s, x.rec[at],
              fmt::format("{} arrivals step off their fitted clock by {:.3f} ms (limit {:.3f} "
                          "ms): the host clock jumped after record {}; cut the log there",
                          what, worst * 1e-6, limit_ns * 1e-6, x.rec[at - 1]));
}

nlohmann::ordered_json fitJson(const ClockFit& f) {
  return {{"period_host_ms", f.period_ns * 1e-6},
          {"jitter_rms_ms", f.rms_ns * 1e-6},
          {"jitter_max_ms", f.max_ns * 1e-6}};
}

// Per link: tick indices, the fit, and the ticks' replay indices (once h0 and P are known).
void fitLinks(const LogStreams& s, Alignment& a, std::vector<Series>& series) {
  const std::size_t nl = s.telemetry.size();
  a.link.resize(nl);
  series.resize(nl);
  for (std::size_t k = 0; k < nl; ++k) {
    std::vector<int64_t> h;
    for (const TelemetrySample& t : s.telemetry[k]) h.push_back(t.t_ns);
    const std::vector<int64_t> n = tickIndices(h);
    Series& x = series[k];
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (n[i] < 0) continue;
      x.n.push_back(static_cast<double>(n[i]));
      x.h.push_back(h[i]);
      x.rec.push_back(s.telemetry[k][i].record);
    }
    // Half a period: beyond it the tick index itself is in doubt.
    const double half = x.h.size() > 1 ? 0.5 * static_cast<double>(x.h.back() - x.h.front()) /
                                             std::max(1.0, x.n.back() - x.n.front())
                                       : 0.0;
    a.link[k] = fitChecked(s, x, half, fmt::format("telemetry of link {}", k));
    a.tel_tick.emplace_back(n.size(), -1);
    a.same_tick += static_cast<long>(std::count(n.begin(), n.end(), int64_t{-1}));
  }
}

// t = 0: link 0's first tick at which every link has reported (within half a period).
void placeOrigin(const LogStreams& s, Alignment& a, double fw_period_s) {
  double p = 0.0, latest = -1e300;
  for (std::size_t k = 0; k < a.link.size(); ++k) {
    p += a.link[k].period_ns / static_cast<double>(a.link.size());
    latest = std::max(latest, static_cast<double>(s.telemetry[k].front().t_ns));
  }
  a.period_ns = p;
  a.ns_per_s = p / fw_period_s;
  const ClockFit& l0 = a.link[0];
  const double n0 = std::ceil((latest - 0.5 * p - l0.a_ns) / l0.period_ns - 1e-9);
  a.h0_ns = l0.at(std::max(0.0, n0));
}

// Per replay tick m of a link, the host time its telemetry arrived: observed where it was
// logged, else its fitted line's (tick index n = m - c); non-decreasing.
void arrivals(const std::vector<TelemetrySample>& tel, const std::vector<int64_t>& tick,
              const ClockFit& fit, int64_t c, std::vector<double>& out) {
  const int64_t last = tick.empty() ? -1 : *std::max_element(tick.begin(), tick.end());
  out.resize(static_cast<std::size_t>(last + 1));
  for (int64_t m = 0; m <= last; ++m) out[static_cast<std::size_t>(m)] = fit.at(double(m - c));
  for (std::size_t i = 0; i < tel.size(); ++i)
    if (tick[i] >= 0) out[static_cast<std::size_t>(tick[i])] = static_cast<double>(tel[i].t_ns);
  for (std::size_t m = 1; m < out.size(); ++m) out[m] = std::max(out[m], out[m - 1]);
}

void mapTicks(const LogStreams& s, Alignment& a) {
  a.arrival.resize(a.link.size());
  for (std::size_t k = 0; k < a.link.size(); ++k) {
    const std::vector<int64_t> n = [&] {
      std::vector<int64_t> h;
      for (const TelemetrySample& t : s.telemetry[k]) h.push_back(t.t_ns);
      return tickIndices(h);
    }();
    // The replay's firmware ticks at one rate: link k's tick n is replay tick n + c_k, c_k the
    // replay tick nearest its tick 0.
    const double m0 = (a.link[k].a_ns - a.h0_ns) / a.period_ns;
    for (std::size_t i = 0; i < n.size(); ++i) {
      if (n[i] < 0) continue;
      const int64_t mi = n[i] + std::llround(m0);
      a.tel_tick[k][i] = mi >= 0 ? mi : -1;
    }
    arrivals(s.telemetry[k], a.tel_tick[k], a.link[k], std::llround(m0), a.arrival[k]);
    nlohmann::ordered_json j = fitJson(a.link[k]);
    j["phase_s"] = (m0 - std::round(m0)) * a.period_ns / a.ns_per_s;
    j["rate_vs_links"] = a.link[k].period_ns / a.period_ns;
    a.json["links"].push_back(j);
  }
}

void fitVicon(const LogStreams& s, Alignment& a, double dt) {
  Series x;
  for (const ViconFrame& f : s.frames) {
    x.n.push_back(static_cast<double>(f.index - s.frames.front().index));
    x.h.push_back(f.t_ns);
    x.rec.push_back(f.record);
  }
  a.vicon = fitChecked(s, x, kViconJumpS * 1e9, "Vicon frames");
  for (const double n : x.n) {
    const double t = (a.vicon.at(n) - a.h0_ns) / a.ns_per_s;
    a.frame_at.push_back(t / dt);
    const auto k = std::llround(std::clamp(t / dt, -1e15, 1e15));  // absurd t: refused after
    a.frame_step.push_back(k >= 0 ? static_cast<long>(k) : -1);
  }
  nlohmann::ordered_json j = fitJson(a.vicon);
  const double period_s = a.vicon.period_ns / a.ns_per_s;
  j["rate_hz"] = period_s > 0 ? 1.0 / period_s : 0.0;
  const double f_origin = (a.h0_ns - a.vicon.a_ns) / a.vicon.period_ns;  // frames since first
  j["frame_at_t0"] = static_cast<double>(s.frames.front().index) + f_origin;
  // The nearest frame's arrival minus the links' tick-0 arrival (host): the offset of Vicon's
  // frame grid from the links' ticks, their latency difference modulo a frame.
  j["vs_links_ms"] = (std::round(f_origin) - f_origin) * a.vicon.period_ns * 1e-6;
  a.json["vicon"] = j;
}

// The replay's span: to the links' last tick plus kSpanMarginS (a Vicon frame after it is not
// compared); refused when no Vicon frame falls within it (a Vicon host clock offset from the
// links').
void boundSpan(const LogStreams& s, Alignment& a) {
  int64_t last = 0;
  for (const auto& ticks : a.tel_tick)
    for (const int64_t m : ticks) last = std::max(last, m);
  a.end_s = static_cast<double>(last) * a.period_ns / a.ns_per_s + kSpanMarginS;
  const double end = a.end_s / a.dt;
  for (const double f : a.frame_at)
    if (f >= 0.0 && f <= end) return;
  recordError(s, s.frames.front().record,
              fmt::format("Vicon frames: none within the links' span (t = 0 to {:.3f} s), the "
                          "first at t = {:.6g} s, the last at t = {:.6g} s: the Vicon timestamps "
                          "are offset from the links'; cut or re-stamp the log",
                          a.end_s, a.frame_at.front() * a.dt, a.frame_at.back() * a.dt));
}

}  // namespace

double Alignment::commandTime(std::size_t k, int64_t h_ns) const {
  const std::vector<double>& arr = arrival[k];
  const double h = static_cast<double>(h_ns), period = period_ns / ns_per_s;
  // The first tick whose telemetry arrived after h: a command stamped at a tick's very arrival
  // (a reply to it) reaches the firmware after that tick.
  const auto it = std::upper_bound(arr.begin(), arr.end(), h);
  if (it == arr.begin()) return std::min(timeOf(h_ns), 0.0);  // waiting at tick 0
  const auto m = static_cast<double>(it - arr.begin());
  if (it == arr.end()) return std::max(timeOf(h_ns), (m - 1.0) * period + dt);  // after the last
  const double f = (h - *(it - 1)) / (*it - *(it - 1));                         // in [0, 1)
  return std::max((m - 1.0 + f) * period, (m - 1.0) * period + dt);
}

Alignment align(const LogStreams& s, double fw_period_s, double dt) {
  Alignment a;
  a.dt = dt;
  std::vector<Series> series;
  fitLinks(s, a, series);
  placeOrigin(s, a, fw_period_s);
  mapTicks(s, a);
  fitVicon(s, a, dt);
  boundSpan(s, a);
  a.json["host_ns_per_replay_s"] = a.ns_per_s;
  a.json["speed"] = 1e9 / a.ns_per_s;  // replay seconds per host second (a twin's --speed)
  a.json["telemetry_same_tick"] = a.same_tick;
  return a;
}

}  // namespace fssim::replay
