#pragma once
/// @file pcap_import.hpp
/// @brief A packet capture of the lab network (`tcpdump -i IF -w float.pcap udp`, pcap or
/// pcapng, read with libpcap) as a lab log (lab_log.hpp, docs/LAB_LOGS.md, "From a capture").
///
/// Each packet (1-based number, as tcpdump -r and Wireshark count) is classified by its UDP
/// ports and addresses, for the testbed's n links:
/// - to port telemetry_port + 10 k (k < n): telemetry of link k; its source address and port are
///   link k's own (a link sends from its command port);
/// - to port vicon_port: a Vicon Tracker frame;
/// - to the address and port some link's telemetry came from, or to command_port: a command to
///   that link;
/// - anything else (another port, not IPv4 UDP, an IPv4 fragment): skipped and counted.
/// Refused (InputError naming the capture and the packet, nothing written): a file libpcap cannot
/// read or that ends inside a packet, a link type other than Ethernet, Linux cooked (v1, v2),
/// raw IP or BSD loopback, an IPv4 UDP packet cut short by the capture's snap length (tcpdump
/// -s) or whose IP and UDP lengths disagree, telemetry to a link the testbed does not have,
/// two links sending from one address and port, a command to port command_port at an address
/// no link's telemetry came from, a Vicon object the testbed does not have; and, unless
/// allow_missing, a testbed link that sent no telemetry or a testbed Vicon object in no frame
/// of the capture (a log of another testbed, or a link silent all float long). Wrong sizes and
/// failed checksums are kept and counted (log_checks.hpp): they were on the network.

#include <cstdint>
#include <filesystem>
#include <string>

#include "fssim/lab/lab_log.hpp"

namespace fssim::lab {

struct CaptureOptions {
  int command_port = 4097;     ///< links listen here (docs/TWIN.md)
  int telemetry_port = 25010;  ///< link k's telemetry goes to telemetry_port + 10 k
  int vicon_port = 51001;      ///< the Vicon Tracker stream
  /// A testbed link that sent no telemetry, a testbed Vicon object in no frame: refused unless
  /// set (then listed in `checks.missing`).
  bool allow_missing = false;
};

/// Why `ports` cannot classify a capture ("" when they can): a Vicon port that is also the
/// command port or a telemetry port would read that stream as Vicon frames.
std::string portClash(const CaptureOptions& ports);

/// The log of the capture `pcap` for `layout`; manifest `source` "pcap", the capture's clock,
/// `checks.skipped` (counts per reason), `checks.packets` and `checks.missing` (links, Vicon
/// objects).
LabLog importCapture(const std::filesystem::path& pcap, const LabLayout& layout,
                     const CaptureOptions& ports = {});

}  // namespace fssim::lab
