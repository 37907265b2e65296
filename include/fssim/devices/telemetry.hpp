#pragma once
/// @file telemetry.hpp
/// @brief The link telemetry datagram exactly as the real links send it (16 bytes: four
/// little-endian IEEE-754 float32 position [rad], velocity [rad/s], torque [N m], checksum
/// = 100 - 100 (torque + position + velocity)), its parser, the 4-byte velocity command, and a
/// seeded UDP channel that loses and reorders datagrams.

#include <array>
#include <cstdint>
#include <optional>

#include "fssim/devices/rng.hpp"

namespace fssim::devices {

/// Links listen here for velocity commands.
inline constexpr int kCommandPort = 4097;
/// Telemetry port of link k (0-based) on the FSS: 25010, 25020, ...
inline constexpr int telemetryPort(int link) { return 25010 + 10 * link; }

using Datagram = std::array<uint8_t, 16>;

struct Telemetry {
  float position = 0.0f;  ///< [rad]
  float velocity = 0.0f;  ///< [rad/s]
  float torque = 0.0f;    ///< [N m]
  float checksum = 0.0f;
};

/// The checksum the firmware computes, in float32 as on the link.
float telemetryChecksum(float position, float velocity, float torque);
/// Packs position, velocity, torque and their checksum, little-endian.
Datagram encodeTelemetry(float position, float velocity, float torque);

/// Absolute tolerance on the closing sum 100 - 100 (p + v + t) - checksum. Default: the
/// float32 rounding the sender can make, 16 ulp of the largest term.
double checksumTolerance(const Telemetry& t);
/// Decodes `d`; returns the values only if the checksum closes within checksumTolerance().
/// (Like the real check, it cannot see a swap of position/velocity/torque or a change too small
/// to move the sum beyond float rounding.)
std::optional<Telemetry> parseTelemetry(const Datagram& d);

/// The ground station's 4-byte velocity command [rad/s] (float32 little-endian).
std::array<uint8_t, 4> encodeCommand(float rad_per_s);
float decodeCommand(const std::array<uint8_t, 4>& b);

/// One UDP path (link -> FSS). Each sent datagram is lost with probability `loss`; a surviving
/// one is held back with probability `reorder` and delivered after the next datagram. All
/// draws come from the channel's own seeded stream: the same seed gives the same deliveries.
/// Fixed capacity; no allocation after construction.
class UdpChannel {
 public:
  static constexpr int kCapacity = 64;

  UdpChannel() = default;
  UdpChannel(double loss, double reorder, uint64_t seed, uint64_t stream);

  void send(const Datagram& d, double t);
  /// Oldest datagram delivered so far; false when none is waiting.
  bool receive(Datagram& out, double* t_sent = nullptr);
  int pending() const { return count_; }
  int64_t sent() const { return sent_; }
  int64_t lost() const { return lost_; }
  int64_t reordered() const { return reordered_; }
  int64_t overflowed() const { return overflowed_; }

 private:
  void push(const Datagram& d, double t);

  double loss_ = 0.0;
  double reorder_ = 0.0;
  Rng rng_;
  std::array<Datagram, kCapacity> buf_{};
  std::array<double, kCapacity> tbuf_{};
  int head_ = 0;
  int count_ = 0;
  bool holding_ = false;  ///< a datagram is held back to follow the next one
  Datagram held_{};
  double held_t_ = 0.0;
  int64_t sent_ = 0, lost_ = 0, reordered_ = 0, overflowed_ = 0;
};

}  // namespace fssim::devices
