#pragma once
/// @file still_times.hpp
/// @brief Informative still times chosen from a recorded trajectory (`times: auto`): for each
/// maneuver its largest excursion and its end, and the run's end.
///
/// A maneuver is a stretch of rows in which some joint moves: joint speed
/// |q_k(i+1) - q_k(i)| / (t(i+1) - t(i)) > kMovingSpeed for some link k; stretches separated by
/// less than kManeuverGap are one maneuver. Its excursion at row i is the joint-space distance
/// from the run's first row, e_q(i) = |q(i) - q(0)| (Euclidean over the links) [rad or m]:
/// largest where the most joints are out. A run in which no
/// joint moves (the base drifts or is station-kept, a target drifts to a still arm) has one
/// maneuver, the whole run, and its excursion is the base's, e_b(i) = |p(i) - p(0)| +
/// kYawArm |yaw(i) - yaw(0)| [m], or a recorded vehicle's (the same measure) where larger.
/// Times are kept in this order: the largest excursion of all, the run's end, then each
/// maneuver's peak and end (maneuvers with the largest excursions first), and when that leaves
/// a single time (the largest excursion at the run's end: a base drifting, or a joint moving, up
/// to it) each maneuver's middle row (at or before (t_begin + t_end) / 2); a time closer than
/// kMinStillGap to one already kept is dropped, and at most kMaxAutoStills remain.

#include <vector>

#include "fssim/render/state_csv.hpp"

namespace fssim {

inline constexpr double kMovingSpeed = 0.005;  ///< [rad/s or m/s] a joint faster is moving
inline constexpr double kManeuverGap = 0.5;    ///< [s] pauses shorter than this join maneuvers
inline constexpr double kYawArm = 0.5;         ///< [m] lever that turns base yaw into length
inline constexpr double kMinStillGap = 0.25;   ///< [s] nearer times give one still
inline constexpr int kMaxAutoStills = 7;       ///< [stills] at most this many times

/// One maneuver found in the rows: [t_begin, t_end] and the time of its largest excursion.
struct Maneuver {
  double t_begin = 0.0;  ///< [s]
  double t_end = 0.0;    ///< [s]
  double t_peak = 0.0;   ///< [s] time of the largest excursion within the maneuver
  double peak = 0.0;     ///< the excursion there [rad or m] (e_q, or e_b without joint moves)
};

/// The maneuvers of a recording (the rules above), in time order. Empty for fewer than 2 rows.
std::vector<Maneuver> findManeuvers(const StateTable& s);

/// The still times of `times: auto`, sorted, each a recorded row's time: every maneuver's peak
/// and end (and middles, as above), and the last row's time. At least one (the run's end) for a non-empty table.
std::vector<double> informativeTimes(const StateTable& s);

/// `n` times evenly spaced over [t0, t1] (a contact sheet's frames), t0 and t1 included.
std::vector<double> evenTimes(double t0, double t1, int n);

}  // namespace fssim
