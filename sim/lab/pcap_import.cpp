// A packet capture of the lab network as a lab log (fssim/lab/pcap_import.hpp).
#include "fssim/devices/telemetry.hpp"
#include "fssim/lab/pcap_import.hpp"

#include <fmt/format.h>
#include <pcap/pcap.h>

#include <cstdint>
#include <map>
#include <memory>
#include <set>

#include "fssim/lab/log_checks.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/error.hpp"

namespace fssim::lab {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

// DLT_LINUX_SLL2 and DLT_IPV4 by number (older pcap headers lack the names).
constexpr int kLinuxSll2 = 276;
constexpr int kIpv4 = 228;

struct UdpPacket {
  int64_t number = 0;  ///< 1-based
  int64_t t_ns = 0;
  twin::Endpoint src, dst;
  std::vector<uint8_t> payload;
};

struct Capture {
  std::vector<UdpPacket> packets;
  std::map<std::string, int64_t> skipped;
  int64_t total = 0;
};

struct PcapCloser {
  void operator()(pcap_t* p) const { pcap_close(p); }
};

uint16_t be16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t be32(const uint8_t* p) {
  return (uint32_t{p[0]} << 24) | (uint32_t{p[1]} << 16) | (uint32_t{p[2]} << 8) | p[3];
}

// Offset of the IPv4 header in a frame of link type `dlt`, or -1 when the frame carries no IPv4.
int ipv4Offset(int dlt, const uint8_t* f, uint32_t caplen) {
  switch (dlt) {
    case DLT_EN10MB: {
      if (caplen < 14) return -1;
      int off = 12;
      uint16_t type = be16(f + off);
      while ((type == 0x8100 || type == 0x88a8) && caplen >= static_cast<uint32_t>(off + 6)) {
        off += 4;  // VLAN tags
        type = be16(f + off);
      }
      return type == 0x0800 ? off + 2 : -1;
    }
    case DLT_LINUX_SLL:
      return caplen >= 16 && be16(f + 14) == 0x0800 ? 16 : -1;
    case kLinuxSll2:
      return caplen >= 20 && be16(f) == 0x0800 ? 20 : -1;
    case DLT_RAW:
    case kIpv4:
      return caplen >= 1 && (f[0] >> 4) == 4 ? 0 : -1;
    case DLT_NULL:
      return caplen >= 4 && (f[0] == 2 || f[3] == 2) ? 4 : -1;
    default:
      return -1;
  }
}

[[noreturn]] void refuse(const fs::path& file, int64_t number, const std::string& what) {
  throw InputError(file.string(), 0, fmt::format("packet {}", number), what);
}

// The UDP datagram of one frame into `out`; false (with `skip` the reason) when it is none.
bool udpOf(int dlt, const pcap_pkthdr& h, const uint8_t* f, const fs::path& file, int64_t n,
           UdpPacket& out, std::string& skip) {
  const int ip = ipv4Offset(dlt, f, h.caplen);
  if (ip < 0 || h.caplen < static_cast<uint32_t>(ip + 20)) {
    skip = "not_ipv4";
    return false;
  }
  const uint8_t* p = f + ip;
  const int ihl = 4 * (p[0] & 15);
  if (p[9] != 17) {
    skip = "not_udp";
    return false;
  }
  if ((be16(p + 6) & 0x3fff) != 0) {
    skip = "ip_fragment";
    return false;
  }
  const uint32_t ip_len = be16(p + 2);
  if (ihl < 20 || ip_len < static_cast<uint32_t>(ihl + 8))
    refuse(file, n, fmt::format("an IPv4 header of {} bytes in a packet of {}", ihl, ip_len));
  if (h.caplen < ip + ip_len && h.caplen < h.len)
    refuse(file, n,
           fmt::format("cut to {} of its {} bytes by the capture's snap length "
                       "(capture with tcpdump -s 0)",
                       h.caplen, h.len));
  if (h.caplen < ip + ip_len)
    refuse(file, n,
           fmt::format("an IPv4 length of {} bytes beyond the frame's {}", ip_len, h.caplen - ip));
  const uint8_t* u = p + ihl;
  const uint32_t udp_len = be16(u + 4);
  if (udp_len < 8 || udp_len > ip_len - static_cast<uint32_t>(ihl))
    refuse(file, n,
           fmt::format("a UDP length of {} in an IPv4 packet of {} bytes", udp_len, ip_len));
  out.src = {twin::Ipv4{be32(p + 12)}, be16(u)};
  out.dst = {twin::Ipv4{be32(p + 16)}, be16(u + 2)};
  out.payload.assign(u + 8, u + udp_len);
  return true;
}

Capture readCapture(const fs::path& file) {
  char err[PCAP_ERRBUF_SIZE] = {0};
  std::unique_ptr<pcap_t, PcapCloser> pc(
      pcap_open_offline_with_tstamp_precision(file.c_str(), PCAP_TSTAMP_PRECISION_NANO, err));
  if (!pc)
    throw InputError(file.string(), 0, "", fmt::format("not a readable capture: {}", err),
                     ErrorKind::Io);
  const int dlt = pcap_datalink(pc.get());
  if (dlt != DLT_EN10MB && dlt != DLT_LINUX_SLL && dlt != kLinuxSll2 && dlt != DLT_RAW &&
      dlt != kIpv4 && dlt != DLT_NULL)
    throw InputError(
        file.string(), 0, "",
        fmt::format("link type {} ({}) is not Ethernet, Linux cooked, raw IP or BSD "
                    "loopback",
                    dlt, pcap_datalink_val_to_name(dlt) ? pcap_datalink_val_to_name(dlt) : "?"));
  Capture c;
  pcap_pkthdr* h = nullptr;
  const u_char* data = nullptr;
  for (;;) {
    const int rc = pcap_next_ex(pc.get(), &h, &data);
    if (rc == PCAP_ERROR_BREAK) break;
    const int64_t n = c.total + 1;
    if (rc != 1) refuse(file, n, fmt::format("unreadable: {}", pcap_geterr(pc.get())));
    c.total = n;
    UdpPacket u;
    u.number = n;
    // Nanosecond precision. A pcapng clock can put tv_sec beyond what int64 nanoseconds hold
    // (year 2262): refused rather than wrapped.
    constexpr int64_t kMaxSeconds = INT64_MAX / 1000000000 - 1;
    if (h->ts.tv_sec < 0 || int64_t{h->ts.tv_sec} > kMaxSeconds || h->ts.tv_usec < 0 ||
        h->ts.tv_usec >= 1000000000)
      refuse(file, n, fmt::format("a timestamp of {} s {} ns, outside 1970 to 2262",
                                  int64_t{h->ts.tv_sec}, int64_t{h->ts.tv_usec}));
    u.t_ns = int64_t{h->ts.tv_sec} * 1000000000 + h->ts.tv_usec;
    std::string skip;
    if (udpOf(dlt, *h, data, file, n, u, skip))
      c.packets.push_back(std::move(u));
    else
      ++c.skipped[skip];
  }
  return c;
}

// telemetry_port + 10 k for some k >= 0.
bool onTelemetryGrid(int port, const CaptureOptions& ports) {
  return port >= ports.telemetry_port && (port - ports.telemetry_port) % 10 == 0;
}

bool isTelemetryPort(int port, const CaptureOptions& ports) {
  return onTelemetryGrid(port, ports) && port != ports.vicon_port && port != ports.command_port;
}

// A datagram whose checksum closes, as a link's telemetry does: to a port of the grid beyond the
// testbed's links it is another testbed's link; anything else there (a DNS reply to an
// ephemeral port, 1 in 10 of them on the grid) is another program's, skipped.
bool looksLikeTelemetry(const UdpPacket& u) {
  devices::Datagram d{};
  if (u.payload.size() != d.size()) return false;
  std::copy(u.payload.begin(), u.payload.end(), d.begin());
  return devices::parseTelemetry(d).has_value();
}

// The testbed link a datagram to the telemetry grid is for, or -1 (another program's).
int telemetryLinkOf(const UdpPacket& u, const CaptureOptions& ports, int n) {
  if (!isTelemetryPort(u.dst.port, ports)) return -1;
  const int k = (u.dst.port - ports.telemetry_port) / 10;
  return k < n || looksLikeTelemetry(u) ? k : -1;
}

// Link k's endpoint, from the source of its telemetry.
std::map<std::pair<uint32_t, int>, int> linkEndpoints(const Capture& c, const LabLayout& layout,
                                                      const CaptureOptions& ports,
                                                      const fs::path& file) {
  std::map<std::pair<uint32_t, int>, int> links;
  std::map<int, twin::Endpoint> source;  // link -> its telemetry's source
  const int n = static_cast<int>(layout.links.size());
  for (const UdpPacket& u : c.packets) {
    const int k = telemetryLinkOf(u, ports, n);
    if (k < 0) continue;
    if (k >= n)
      refuse(file, u.number,
             fmt::format("telemetry to port {} is link {}'s (counting from 0), but testbed {} "
                         "has {} links ({})",
                         u.dst.port, k, layout.testbed, n, fmt::join(layout.links, ", ")));
    const auto [it, fresh] = links.emplace(std::pair{u.src.addr.host, u.src.port}, k);
    if (!fresh && it->second != k)
      refuse(file, u.number,
             fmt::format("links {} and {} both send telemetry from {}",
                         layout.links[static_cast<std::size_t>(it->second)],
                         layout.links[static_cast<std::size_t>(k)], u.src.str()));
    // One endpoint per link: a second source of link k's telemetry is another sender.
    const auto [first, first_seen] = source.emplace(k, u.src);
    if (!first_seen && !(first->second == u.src))
      refuse(file, u.number,
             fmt::format("link {}'s telemetry comes from {} and from {}: one of them is not the "
                         "link",
                         layout.links[static_cast<std::size_t>(k)], first->second.str(),
                         u.src.str()));
  }
  return links;
}

Record classify(UdpPacket& u, const std::map<std::pair<uint32_t, int>, int>& links,
                const LabLayout& layout, const CaptureOptions& ports, const fs::path& file,
                bool& keep) {
  const int link = telemetryLinkOf(u, ports, static_cast<int>(layout.links.size()));
  Record r{u.t_ns, Stream::Telemetry, -1, u.src, u.dst, std::move(u.payload)};
  keep = true;
  if (link >= 0) {
    r.link = link;
  } else if (isTelemetryPort(u.dst.port, ports)) {
    keep = false;  // another program's datagram to a port of the grid (telemetryLinkOf)
  } else if (u.dst.port == ports.vicon_port) {
    r.stream = Stream::Vicon;
    const auto foreign = foreignViconNames(r.payload, layout);
    if (!foreign.empty())
      refuse(file, u.number,
             fmt::format("Vicon object '{}' is not testbed {}'s (its objects: {})", foreign[0],
                         layout.testbed, fmt::join(layout.vicon_objects, ", ")));
  } else if (const auto it = links.find({u.dst.addr.host, u.dst.port}); it != links.end()) {
    r.stream = Stream::Command;
    r.link = it->second;
  } else if (u.dst.port == ports.command_port) {
    refuse(file, u.number,
           fmt::format("a command to {}, which no link's telemetry came from", u.dst.str()));
  } else {
    keep = false;
  }
  return r;
}

// The testbed's links without telemetry and Vicon objects in no frame (when there are frames);
// refused unless options.allow_missing.
Json missingOf(const LabLog& log, const LabLayout& layout, const CaptureOptions& options,
               const fs::path& file, int64_t packets) {
  std::vector<bool> heard(layout.links.size(), false);
  std::set<std::string> seen;
  bool vicon = false;
  for (const Record& r : log.records) {
    if (r.stream == Stream::Telemetry) heard[static_cast<std::size_t>(r.link)] = true;
    if (r.stream != Stream::Vicon) continue;
    if (const auto v = twin::decodeViconDatagram(r.payload)) {
      vicon = true;
      for (const auto& o : v->objects) seen.insert(std::string(o.nameView()));
    }
  }
  Json missing = {{"links", Json::array()}, {"vicon_objects", Json::array()}};
  for (std::size_t k = 0; k < heard.size(); ++k)
    if (!heard[k]) missing["links"].push_back(layout.links[k]);
  for (const auto& name : layout.vicon_objects)
    if (vicon && !seen.contains(name)) missing["vicon_objects"].push_back(name);
  const auto list = [](const Json& a) {
    std::string s;
    for (const auto& v : a) s += (s.empty() ? "" : ", ") + v.get<std::string>();
    return s;
  };
  if (!options.allow_missing && !missing["links"].empty())
    throw InputError(file.string(), 0, "",
                     fmt::format("testbed {} has links {} that sent no telemetry in the {} "
                                 "packets (another testbed's log, or links silent all float "
                                 "long: --allow-missing imports it)",
                                 layout.testbed, list(missing["links"]), packets));
  if (!options.allow_missing && !missing["vicon_objects"].empty())
    throw InputError(file.string(), 0, "",
                     fmt::format("testbed {}'s Vicon objects {} are in no Vicon frame of the "
                                 "capture (another testbed's log, or objects not tracked: "
                                 "--allow-missing imports it)",
                                 layout.testbed, list(missing["vicon_objects"])));
  return missing;
}

}  // namespace

std::string portClash(const CaptureOptions& p) {
  if (p.vicon_port != p.command_port && !onTelemetryGrid(p.vicon_port, p)) return "";
  return fmt::format("{} is also the links' command port ({}) or a telemetry port ({} + 10 k)",
                     p.vicon_port, p.command_port, p.telemetry_port);
}

LabLog importCapture(const fs::path& pcap, const LabLayout& layout, const CaptureOptions& ports) {
  if (const std::string why = portClash(ports); !why.empty())
    throw InputError(pcap.string(), 0, "vicon_port", why);
  Capture c = readCapture(pcap);
  const auto links = linkEndpoints(c, layout, ports, pcap);
  LabLog log;
  for (UdpPacket& u : c.packets) {
    bool keep = false;
    Record r = classify(u, links, layout, ports, pcap, keep);
    if (keep)
      log.records.push_back(std::move(r));
    else
      ++c.skipped["other_port"];
  }
  Manifest& m = log.manifest;
  m.layout = layout;
  m.source = "pcap";
  const std::string clock = "the capture's packet timestamp [ns since the Unix epoch]";
  m.clock = {{"command", clock}, {"telemetry", clock}, {"vicon", clock}};
  m.checks["packets"] = c.total;
  m.checks["skipped"] = Json::object();
  for (const auto& [why, count] : c.skipped) m.checks["skipped"][why] = count;
  m.checks["missing"] = missingOf(log, layout, ports, pcap, c.total);
  m.extra["capture"] = pcap.filename().string();
  m.extra["ports"] = {{"command", ports.command_port},
                      {"telemetry", ports.telemetry_port},
                      {"vicon", ports.vicon_port}};
  return log;
}

}  // namespace fssim::lab
