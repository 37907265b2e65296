#pragma once
/// @file log_checks.hpp
/// @brief What a lab log's datagrams say about the float's network (the manifest's `checks`,
/// docs/LAB_LOGS.md): per stream the records whose timestamp is earlier than the previous one
/// of that stream; per link the commands, those not 4 bytes, the telemetry, that of the wrong
/// size (not 16 bytes) and that whose checksum fails (devices::parseTelemetry); the Vicon
/// datagrams, those that do not decode (twin::decodeViconDatagram), those whose frame number is
/// the previous datagram's (`frame_repeated`) or else below the largest so far (`frame_back`),
/// the frame numbers skipped, and the object names that are not the testbed's. The datagrams
/// themselves are kept as they were.

#include <nlohmann/json.hpp>
#include <vector>

#include "fssim/lab/lab_log.hpp"

namespace fssim::lab {

/// The counts over `records` (in record order) for a log of `layout`.
nlohmann::ordered_json checksOf(const std::vector<Record>& records, const LabLayout& layout);

/// The object names of a Vicon datagram that are not in `layout.vicon_objects` (empty when it
/// does not decode or every name is the testbed's).
std::vector<std::string> foreignViconNames(std::span<const uint8_t> payload,
                                           const LabLayout& layout);

}  // namespace fssim::lab
