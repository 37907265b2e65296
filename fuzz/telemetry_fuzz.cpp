// Fuzzes the link telemetry datagram parser: any 16 bytes give values or nothing, never a
// throw; an accepted datagram re-encodes to a datagram that parses again.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "fssim/devices/telemetry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fssim::devices::Datagram d{};
  std::memcpy(d.data(), data, size < d.size() ? size : d.size());
  const auto t = fssim::devices::parseTelemetry(d);
  if (t) {
    const auto again = fssim::devices::parseTelemetry(
        fssim::devices::encodeTelemetry(t->position, t->velocity, t->torque));
    if (!again) std::abort();  // the encoder's own checksum must close
  }
  if (size >= 4) {
    std::array<uint8_t, 4> c{};
    std::memcpy(c.data(), data, 4);
    (void)fssim::devices::decodeCommand(c);
  }
  return 0;
}
