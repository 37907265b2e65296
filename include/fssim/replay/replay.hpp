#pragma once
/// @file replay.hpp
/// @brief `fssim replay LOG`: a lab log's float run again through the model, beside the log
/// (docs/REPLAY.md).
///
/// 1. Clocks (clock_fit.hpp): per link the tick line h = a_k + P_k n, the Vicon line
///    h = a_v + P_v f. The replay's time t [s] is the links' firmware clock: t = (h - h_0) / s,
///    s = P / T_fw (P the links' mean host period, T_fw the testbed's firmware period, so s = 1
///    on the hardware and 1/K for a twin at --speed K), h_0 the host time of link 0's first
///    tick at which every link has reported. Link k's tick n is replay tick m = n + c_k, c_k =
///    round((a_k - h_0) / P) (the replay's firmwares tick together: the estimated phases are
///    reported); Vicon frame f at the step nearest (a_v + P_v f - h_0) / s, then shifted and
///    stretched by the lag and drift its motion says (vicon_pass.hpp); a command sent to link k
///    at host time h reaches its firmware between the ticks whose telemetry arrived just before
///    and just after h (Alignment::commandTime), so the first tick whose telemetry came after
///    it takes it. Commands sent a period or more before t = 0 are skipped (a running firmware
///    took them before the log's state); those of the last period before it wait at tick 0 if
///    the link's telemetry over the first second says they reached it (both are tried).
/// 2. Initial state: each link's joint angle from its telemetry of replay tick 0 (or its first
///    after), the base (x, y, yaw) of its CoM from the base marker of the Vicon frame nearest
///    t = 0 (the marker's rigid offset in the base body removed), at rest.
/// 3. The run: each physics step as the twin runs one (twin.hpp): the commands due enter their
///    firmware (Simulation::sendVelocityCommand), updateDevices (the firmware ticks take them),
///    the comparison, integrate.
/// 4. Residuals, logged - simulated: per Vicon frame the base marker and each end effector
///    (x, y [m], yaw [rad], wrapped to (-pi, pi]) against a noise-free motion capture of the
///    replay; per telemetry datagram the position and velocity against the replay's own
///    firmware reading of that tick (the same encoder and float32 path, so an identical model
///    gives 0). Segments: maneuvering while a link's latest command is not zero or a joint
///    moves faster than kMovingRate, else coasting.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/lab/lab_log.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::replay {

/// A joint faster than this counts as moving (a maneuver settling) [rad/s].
inline constexpr double kMovingRate = 1e-3;
/// A coasting segment begins only after this long without a command or a moving joint (a joint
/// settling near kMovingRate crosses it every few ms) [s].
inline constexpr double kSettleS = 0.05;
/// A step in the Vicon arrivals' level (the median residual from their fitted line over 9
/// frames after a frame minus that over the 9 before) beyond this is a host clock jump [s of
/// host] (clock_fit.hpp; Tracker over Ethernet stays within a few ms of its line, and a burst of
/// late frames from a loaded twin does not move a 9-frame median).
inline constexpr double kViconJumpS = 0.01;

/// A gap between two datagrams of one stream (a link's telemetry, the Vicon frames) longer than
/// this many of the stream's own periods (10 s of 10 Hz telemetry, 1 s of 100 Hz Vicon) with
/// fewer than 3 datagrams on one side of it is refused: an absurd timestamp (one at the end
/// would lengthen the replay to it) or a host clock that jumped. With more after it, a pause
/// (a Tracker restart, a Wi-Fi dropout): accepted.
inline constexpr double kMaxGapPeriods = 100.0;
/// A stream whose indices (ticks, frames) from its first datagram to its last outnumber its
/// datagrams by more than this is refused (the replay's per-tick arrays are sized from it).
inline constexpr double kMaxIndicesPerDatagram = 100.0;
/// The replay runs to the links' last telemetry tick plus this; Vicon frames after it are not
/// compared, and a log none of whose Vicon frames fall within it is refused [s].
inline constexpr double kSpanMarginS = 1.0;

struct ReplayOptions {
  std::filesystem::path log_dir;
  /// The scenario whose testbed, bearing, integrator, timestep and devices are replayed (its
  /// plan, captures and initial state are not); empty: the testbed the manifest names.
  std::filesystem::path scenario;
};

/// What a replay gives: the two residual tables (their columns and row-major values) and the
/// summary (clocks, initial state, per quantity and segment max |r| and RMS).
struct ReplayResult {
  std::vector<std::string> objects, links;  ///< the Vicon objects and links compared
  std::vector<std::string> vicon_columns, joint_columns;
  std::vector<double> vicon_rows, joint_rows;
  nlohmann::ordered_json summary;
  double simulated_s = 0.0;  ///< replay time span [s]
};

/// Reads the log, aligns it and runs it (InputError for a log that cannot be replayed, naming
/// the file and record or key).
ReplayResult runReplay(const ReplayOptions& opt);

/// residuals_vicon.csv, residuals_joints.csv, residuals.gp, summary.json (last) into `dir`,
/// atomically; then, with `plot`, gnuplot draws residuals.png from them (written to a
/// temporary file, renamed when gnuplot succeeded). Returns what could not be done (gnuplot
/// missing or failing), each a line for the user.
std::vector<std::string> writeReplay(const std::filesystem::path& dir, const ReplayResult& r,
                                     bool plot = true);
/// The gnuplot script of residuals.png (run in the output folder: `gnuplot residuals.gp`).
std::string residualsScript(const ReplayResult& r);

}  // namespace fssim::replay
