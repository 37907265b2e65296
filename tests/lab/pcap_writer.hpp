#pragma once
// Synthetic packet captures for the lab tests: crafted Ethernet/IPv4/UDP frames (and foreign
// ones) written with libpcap's pcap_dump, nanosecond timestamps.
#include <pcap/pcap.h>

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <vector>

#include "fssim/twin/udp_socket.hpp"

namespace fssim::test {

struct Frame {
  int64_t t_ns = 0;
  std::vector<uint8_t> bytes;  ///< the whole frame
  uint32_t caplen = 0;         ///< 0: all of it
};

inline void putBe16(std::vector<uint8_t>& b, std::size_t at, uint16_t v) {
  b[at] = static_cast<uint8_t>(v >> 8);
  b[at + 1] = static_cast<uint8_t>(v & 255);
}
inline void putBe32(std::vector<uint8_t>& b, std::size_t at, uint32_t v) {
  putBe16(b, at, static_cast<uint16_t>(v >> 16));
  putBe16(b, at + 2, static_cast<uint16_t>(v & 0xffff));
}

/// An Ethernet frame carrying IPv4 protocol `proto` from `src` to `dst` with `payload` (UDP:
/// the UDP header is added; other protocols: the payload follows the IP header).
inline Frame ipFrame(int64_t t_ns, const twin::Endpoint& src, const twin::Endpoint& dst,
                     std::span<const uint8_t> payload, uint8_t proto = 17) {
  const std::size_t l4 = proto == 17 ? 8 : 0;
  std::vector<uint8_t> b(14 + 20 + l4 + payload.size(), 0);
  putBe16(b, 12, 0x0800);
  b[14] = 0x45;
  putBe16(b, 16, static_cast<uint16_t>(20 + l4 + payload.size()));
  b[22] = 64;
  b[23] = proto;
  putBe32(b, 26, src.addr.host);
  putBe32(b, 30, dst.addr.host);
  if (proto == 17) {
    putBe16(b, 34, static_cast<uint16_t>(src.port));
    putBe16(b, 36, static_cast<uint16_t>(dst.port));
    putBe16(b, 38, static_cast<uint16_t>(8 + payload.size()));
  }
  std::copy(payload.begin(), payload.end(), b.begin() + static_cast<long>(14 + 20 + l4));
  return {t_ns, b, 0};
}

/// A frame that is no IPv4 (an ARP request's ethertype and some bytes).
inline Frame arpFrame(int64_t t_ns) {
  std::vector<uint8_t> b(42, 0);
  putBe16(b, 12, 0x0806);
  return {t_ns, b, 0};
}

/// Writes `frames` as a pcap file (Ethernet, nanosecond timestamps).
inline void writePcap(const std::filesystem::path& file, const std::vector<Frame>& frames) {
  pcap_t* dead =
      pcap_open_dead_with_tstamp_precision(DLT_EN10MB, 65535, PCAP_TSTAMP_PRECISION_NANO);
  pcap_dumper_t* d = pcap_dump_open(dead, file.c_str());
  if (!d) {
    const std::string why = pcap_geterr(dead);
    pcap_close(dead);
    throw std::runtime_error(why);
  }
  for (const Frame& f : frames) {
    pcap_pkthdr h{};
    h.ts.tv_sec = f.t_ns / 1000000000;
    h.ts.tv_usec = static_cast<suseconds_t>(f.t_ns % 1000000000);  // ns in a nano file
    h.len = static_cast<uint32_t>(f.bytes.size());
    h.caplen = f.caplen ? f.caplen : h.len;
    pcap_dump(reinterpret_cast<u_char*>(d), &h, f.bytes.data());
  }
  pcap_dump_close(d);
  pcap_close(dead);
}

}  // namespace fssim::test
