#pragma once
/// @file log_streams.hpp
/// @brief A lab log (fssim/lab/lab_log.hpp) decoded for a replay (docs/REPLAY.md): per link the
/// velocity commands and the telemetry, and the Vicon frames, each with its host timestamp
/// [ns] and its record number, checked against the testbed that is replayed.
///
/// Decoding goes through the one codec of each stream (devices::decodeCommand,
/// devices::parseTelemetry, twin::decodeViconDatagram). What the ground station would have
/// dropped is dropped here too, and counted (`dropped`): a datagram delivered twice
/// (kDuplicateNs), a command that is not 4 bytes or not a finite float32, telemetry of the wrong
/// size or whose checksum fails, a Vicon datagram that does not decode, a Vicon frame number
/// seen before (a duplicated or reordered frame: frames are kept in increasing index) or one
/// that jumps without the next frames continuing it (stale or corrupt: kViconConfirmFrames).
/// Refused (InputError naming datagrams.csv, the record's line and `record N`, or manifest.json
/// and its key): a log of another testbed (its links or Vicon objects are not the replayed
/// testbed's), a Vicon object name that is not the testbed's, a row whose `link` is not its
/// endpoint's (the link's side: telemetry source, command destination; most rows of an
/// endpoint name its link), a timestamp earlier than the previous one of the same stream (the
/// host clock jumped back), a log without telemetry from every link or without a base Vicon
/// frame.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/lab/lab_log.hpp"

namespace fssim::replay {

/// A datagram that repeats the previous one of its socket (stream and link) byte for byte, with
/// the same addresses, within this host time, is one datagram delivered twice (a mirrored
/// switch port, a capture on two interfaces): dropped, counted (`duplicates`) [ns]. Telemetry
/// repeats its bytes legitimately at rest, but a tick (100 ms) apart. Commands are not: a ground
/// station may send one command twice back to back (the firmware takes both), unless the log is
/// mirrored (kMirroredShare).
inline constexpr int64_t kDuplicateNs = 100'000;
/// A log in which at least this share of the telemetry and Vicon datagrams are exact copies
/// (every datagram twice: one half) was delivered twice as a whole: its command copies are
/// dropped too.
inline constexpr double kMirroredShare = 0.25;
/// A Vicon frame number that jumps (kViconNumberJumpS) is a renumbering only when the next
/// this many frames (fewer at the log's end, at least one) continue it; otherwise it is a stale
/// or corrupt number and its datagram is dropped (`vicon_frame_again`).
inline constexpr int kViconConfirmFrames = 3;
/// A Vicon frame number ahead of what the arrival interval since the previous frame says by
/// more than this, or behind the previous frame's by more than this [s of host, in frames of
/// the stream's median period], is a jump in Tracker's numbering (a restart, a corrupt number),
/// not lost or reordered frames: when the next frames confirm it (kViconConfirmFrames), the count
/// continues from the previous frame by the arrival
/// interval (ViconFrame::index). A late burst (the arrivals ahead of the numbers) is not one.
inline constexpr double kViconNumberJumpS = 0.1;

struct CommandSample {
  int64_t record = 0;
  int64_t t_ns = 0;    ///< host clock (the ground station's send) [ns]
  float value = 0.0f;  ///< [rad/s]
};

struct TelemetrySample {
  int64_t record = 0;
  int64_t t_ns = 0;                                       ///< host clock (arrival) [ns]
  float position = 0.0f, velocity = 0.0f, torque = 0.0f;  ///< [rad, rad/s, N m]
};

/// One Vicon object of a frame: planar pose from TransX, TransY [mm] and RotZ [rad].
struct ViconPose {
  bool seen = false;
  double x = 0.0, y = 0.0, yaw = 0.0;  ///< [m, m, rad] in I
};

struct ViconFrame {
  int64_t record = 0;  ///< the frame's first datagram
  int64_t t_ns = 0;    ///< host clock (arrival of its first datagram) [ns]
  uint32_t frame = 0;  ///< Tracker's frame number
  /// The frame's place in the stream's count: Tracker's number, re-based after a jump in the
  /// numbers (kViconNumberJumpS); the clock fit's index.
  int64_t index = 0;
  std::vector<ViconPose> objects;  ///< in the layout's vicon_objects order
};

struct LogStreams {
  std::filesystem::path datagrams_file;                 ///< names records in messages
  std::vector<std::vector<CommandSample>> commands;     ///< per link, in record order
  std::vector<std::vector<TelemetrySample>> telemetry;  ///< per link, in record order
  std::vector<ViconFrame> frames;                       ///< increasing frame number
  /// What was dropped and why: command_bad, telemetry_bad (size or checksum), vicon_malformed,
  /// vicon_frame_again (duplicated or reordered frame numbers).
  int64_t command_bad = 0, telemetry_bad = 0, vicon_malformed = 0, vicon_frame_again = 0;
  /// Exact copies of the previous datagram of their socket (kDuplicateNs), any stream.
  int64_t duplicates = 0;
  /// Vicon frames whose number jumped against the arrivals (kViconNumberJumpS): re-based.
  int64_t vicon_renumbered = 0;
};

/// The log's link and Vicon object names must be `links` and `vicon_objects` (the replayed
/// testbed's); InputError naming `dir`/manifest.json and the key otherwise.
void checkLayout(const lab::LabLog& log, const std::filesystem::path& dir,
                 const std::vector<std::string>& links,
                 const std::vector<std::string>& vicon_objects);

/// Decodes `log` (read from `dir`) as above.
LogStreams decodeStreams(const lab::LabLog& log, const std::filesystem::path& dir);

/// InputError at record `record` of `s.datagrams_file` (line record + 2), key `record N`.
[[noreturn]] void recordError(const LogStreams& s, int64_t record, const std::string& message);

}  // namespace fssim::replay
