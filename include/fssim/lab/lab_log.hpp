#pragma once
/// @file lab_log.hpp
/// @brief The lab log folder (docs/LAB_LOGS.md): every UDP datagram of a float, as it was on the
/// lab network, and a manifest saying what recorded it. Written by the Python lab client
/// (`fssim.lab`) and by `fssim log import float.pcap`; read by whatever replays or identifies
/// from a float.
///
/// A folder holds two files:
/// - `datagrams.csv`, one row per datagram in the order it was recorded (its record number
///   `record`, 0-based, is the row's position): `record, t_ns, stream, link, src_addr, src_port,
///   dst_addr, dst_port, size, payload`. `t_ns` is the datagram's timestamp [ns] on the clock the
///   manifest names (`clock`: the kernel's receive timestamp, CLOCK_REALTIME since the Unix epoch,
///   for received datagrams); `stream` is `command` (ground station to link `link`), `telemetry`
///   (link `link` to the ground station) or `vicon` (a Vicon Tracker frame; `link` -1); `size` is
///   the payload's length [bytes] and `payload` its bytes as lowercase hex (2 size digits).
/// - `manifest.json`: format and version, provenance (fssim version, git revision), the testbed
///   file and its FNV-1a 64 hash, the link names (link k is `links[k]`), the Vicon object names,
///   the clocks of each stream, where the log came from, and the counts of the checks.
///
/// The datagrams are kept raw (wrong sizes and failed checksums included: what the network
/// carried); decoding goes through the one codec of each stream (devices/telemetry.hpp,
/// twin/vicon_stream.hpp).

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "fssim/twin/udp_socket.hpp"

namespace fssim::lab {

inline constexpr const char* kFormat = "fssim-lab-log";
inline constexpr int kFormatVersion = 1;
inline constexpr const char* kDatagramsFile = "datagrams.csv";
inline constexpr const char* kManifestFile = "manifest.json";
/// Largest payload a record holds [bytes]: one IPv4 UDP datagram.
inline constexpr int kMaxPayload = 65507;

enum class Stream { Command, Telemetry, Vicon };
/// "command", "telemetry", "vicon".
const char* toString(Stream s);

/// One datagram.
struct Record {
  int64_t t_ns = 0;  ///< timestamp [ns] on the manifest's clock of its stream; >= 0 (read)
  Stream stream = Stream::Telemetry;
  int link = -1;  ///< 0-based link of a command or telemetry datagram; -1 for Vicon
  twin::Endpoint src, dst;
  std::vector<uint8_t> payload;
};

/// What the testbed says the log must look like.
struct LabLayout {
  std::string testbed;                     ///< the testbed file as given
  std::string testbed_hash;                ///< "fnv1a64:" + 16 hex digits of the file's bytes
  std::vector<std::string> links;          ///< link names, link k = links[k]
  std::vector<std::string> vicon_objects;  ///< `base`, then `<leaf>_ee` per end effector
  /// Per link, the largest |velocity command| its firmware's register holds [rad/s]
  /// (maxVelocityCommand, servo_params.hpp); from the testbed file only (empty when read
  /// from a manifest).
  std::vector<double> max_command;
};

/// "fnv1a64:" + 16 hex digits of the FNV-1a 64 hash of the file's bytes (LabLayout::testbed_hash).
std::string fileHash(const std::filesystem::path& file);

/// The layout of a testbed file (models/*.yaml; a relative path is looked up in the data
/// folders). InputError for a bad file.
LabLayout layoutOf(const std::string& testbed);

/// manifest.json: the layout, `source` ("lab client", "pcap"), `clock` per stream, what the
/// writer counted (`checks`) and anything else the writer adds (`extra`, merged at the top).
struct Manifest {
  LabLayout layout;
  std::string source;
  nlohmann::ordered_json clock = nlohmann::ordered_json::object();   ///< stream -> clock text
  nlohmann::ordered_json checks = nlohmann::ordered_json::object();  ///< counts of the checks
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();
  std::string fssim_version;  ///< read: as written; written: this build's (provenance())
  std::string git_revision;
};

struct LabLog {
  Manifest manifest;
  std::vector<Record> records;
};

/// "0a1bff" of `bytes`.
std::string hexOf(std::span<const uint8_t> bytes);

/// The CSV text of `records` (header and one row each).
std::string datagramsCsv(const std::vector<Record>& records);
/// The manifest's JSON: provenance of this build, the record count, and `checks`: checksOf()
/// the records (log_checks.hpp) with the writer's own counts (Manifest::checks) added.
nlohmann::ordered_json manifestJson(const Manifest& m, const std::vector<Record>& records);

/// Writes `log` into `dir` as a whole (util/atomic_file.hpp: datagrams.csv, then manifest.json
/// last): a folder with manifest.json holds the whole log. Creates `dir`.
void writeLabLog(const std::filesystem::path& dir, const LabLog& log);

/// Reads a log folder; InputError naming the file, line and column of anything that breaks
/// the format (a missing file or column, an unknown stream, a link out of the manifest's range,
/// hex that is not the size's bytes, a record number out of order, a newer format version).
LabLog readLabLog(const std::filesystem::path& dir);

}  // namespace fssim::lab
