#include "fssim/devices/telemetry.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>

namespace fssim::devices {

namespace {
// Little-endian float32 <-> bytes, independent of the host's byte order.
void putFloat(uint8_t* b, float f) {
  const uint32_t u = std::bit_cast<uint32_t>(f);
  for (int i = 0; i < 4; ++i) b[i] = static_cast<uint8_t>(u >> (8 * i));
}
float getFloat(const uint8_t* b) {
  uint32_t u = 0;
  for (int i = 0; i < 4; ++i) u |= static_cast<uint32_t>(b[i]) << (8 * i);
  return std::bit_cast<float>(u);
}
}  // namespace

float telemetryChecksum(float position, float velocity, float torque) {
  // The link's float32 arithmetic: 100 - (T*100 + P*100 + V*100).
  const float hundred = 100.0f;
  return hundred - (torque * hundred + position * hundred + velocity * hundred);
}

Datagram encodeTelemetry(float position, float velocity, float torque) {
  Datagram d{};
  putFloat(&d[0], position);
  putFloat(&d[4], velocity);
  putFloat(&d[8], torque);
  putFloat(&d[12], telemetryChecksum(position, velocity, torque));
  return d;
}

double checksumTolerance(const Telemetry& t) {
  // Each float32 product and sum rounds by at most half an ulp of its result; 16 ulp of the
  // largest magnitude in the sum bounds the sender's error with margin.
  const double sum = 100.0 * (std::fabs(static_cast<double>(t.position)) +
                              std::fabs(static_cast<double>(t.velocity)) +
                              std::fabs(static_cast<double>(t.torque)));
  const double big = std::max({100.0, sum, std::fabs(static_cast<double>(t.checksum))});
  return 16.0 * std::numeric_limits<float>::epsilon() * big;
}

std::optional<Telemetry> parseTelemetry(const Datagram& d) {
  Telemetry t;
  t.position = getFloat(&d[0]);
  t.velocity = getFloat(&d[4]);
  t.torque = getFloat(&d[8]);
  t.checksum = getFloat(&d[12]);
  if (!std::isfinite(t.position) || !std::isfinite(t.velocity) || !std::isfinite(t.torque) ||
      !std::isfinite(t.checksum))
    return std::nullopt;
  // Values whose float32 checksum overflows cannot come from a link (found by fuzz/telemetry).
  if (!std::isfinite(telemetryChecksum(t.position, t.velocity, t.torque))) return std::nullopt;
  // The ground station's check: checksum + 100 (p + v + t) - 100 must vanish.
  const double closing = static_cast<double>(t.checksum) +
                         100.0 * (static_cast<double>(t.position) + t.velocity + t.torque) -
                         100.0;
  if (std::fabs(closing) > checksumTolerance(t)) return std::nullopt;
  return t;
}

std::array<uint8_t, 4> encodeCommand(float rad_per_s) {
  std::array<uint8_t, 4> b{};
  putFloat(b.data(), rad_per_s);
  return b;
}

float decodeCommand(const std::array<uint8_t, 4>& b) { return getFloat(b.data()); }

UdpChannel::UdpChannel(double loss, double reorder, uint64_t seed, uint64_t stream)
    : loss_(loss), reorder_(reorder), rng_(seed, stream) {}

void UdpChannel::push(const Datagram& d, double t) {
  if (count_ == kCapacity) {
    ++overflowed_;  // receive buffer full: the datagram is dropped, like a full socket buffer
    return;
  }
  const int i = (head_ + count_) % kCapacity;
  buf_[i] = d;
  tbuf_[i] = t;
  ++count_;
}

void UdpChannel::send(const Datagram& d, double t) {
  ++sent_;
  // Two draws per datagram whatever happens, so the stream's use does not depend on outcomes.
  const double u_loss = rng_.uniform();
  const double u_reorder = rng_.uniform();
  if (u_loss < loss_) {
    ++lost_;
    return;
  }
  if (!holding_ && u_reorder < reorder_) {
    // Held back: delivered right after the next surviving datagram.
    holding_ = true;
    held_ = d;
    held_t_ = t;
    ++reordered_;
    return;
  }
  push(d, t);
  if (holding_) {
    push(held_, held_t_);
    holding_ = false;
  }
}

bool UdpChannel::receive(Datagram& out, double* t_sent) {
  if (count_ == 0) return false;
  out = buf_[head_];
  if (t_sent) *t_sent = tbuf_[head_];
  head_ = (head_ + 1) % kCapacity;
  --count_;
  return true;
}

}  // namespace fssim::devices
