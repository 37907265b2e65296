#pragma once
/// @file clock_fit.hpp
/// @brief The time bases of a lab log, estimated from the data (docs/REPLAY.md, "Clocks").
///
/// Every datagram of a log carries one host timestamp h [ns]. The links count their own 10 Hz
/// firmware ticks and Vicon Tracker numbers its frames, but neither says when on the host's
/// clock. Per link, each telemetry datagram i gets a tick index n_i: n_0 = 0, n_{i+1} = n_i +
/// round((h_{i+1} - h_i) / P~), P~ the median interval (a lost datagram is a skipped index); an
/// increment of 0 is a second datagram of one tick (a duplicate or a reordered one), dropped.
/// Then the least-squares line h = a + P n (per link; per Vicon frame number f: h = a + P f)
/// gives the stream's offset a, its period P on the host clock and the residual jitter
/// e_i = h_i - (a + P n_i) (RMS and max |e|). A step in the residuals' level (the median of the
/// 9 after a datagram minus that of the 9 before) beyond half a period (telemetry) or beyond
/// the Vicon limit (replay.hpp) is a host clock that jumped: InputError naming the record
/// (sim/replay/alignment.cpp; a stream of fewer than 18 datagrams is not checked).

#include <cstdint>
#include <vector>

namespace fssim::replay {

/// The fitted line h = a + P n of one stream [ns on the host clock].
struct ClockFit {
  double a_ns = 0.0;       ///< host time of index 0
  double period_ns = 0.0;  ///< host time per index
  double rms_ns = 0.0;     ///< RMS of the residuals
  double max_ns = 0.0;     ///< max |residual|
  int64_t max_at = -1;     ///< sample (position in the input) of the max |residual|
  /// 1-sigma uncertainty of the period, relative: rms / sqrt(sum (n - mean n)^2) / P.
  double period_sigma_rel = 0.0;
  double at(double n) const { return a_ns + period_ns * n; }
};

/// Least squares of h on n (at least two distinct n; otherwise period 0 and a = h_0).
ClockFit fitLine(const std::vector<double>& n, const std::vector<int64_t>& h);

/// Tick indices of arrivals `h` (non-decreasing) as above; -1 for a second datagram of a tick.
std::vector<int64_t> tickIndices(const std::vector<int64_t>& h);

}  // namespace fssim::replay
