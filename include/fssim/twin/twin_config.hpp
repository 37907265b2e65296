#pragma once
/// @file twin_config.hpp
/// @brief What the live twin (`fssim twin`, docs/TWIN.md) is told: the addresses and ports of
/// the links, the ground station and the motion capture, the pacing, and the network faults it
/// emulates. A pure description (no sockets): read from a scenario's `twin:` section (a
/// registered scenario section, scenario_section.hpp) and overridden by command-line flags.
///
/// ```yaml
/// twin:
///   links_base: 127.0.1.1   # link k listens on links_base + k, UDP port command_port
///   bind: 192.168.1.50      # instead: every link on this one address, link k on command_port + k
///   ground: 127.0.0.1       # the ground station: link k sends telemetry to telemetry_port + 10 k
///   command_port: 4097
///   telemetry_port: 25010
///   control_port: 4096      # lockstep ticks, hello, stop (docs/TWIN.md), on the twin's host
///   control_token: ""       # set: every control request carries it (docs/TWIN.md)
///   vicon: {enabled: true, address: 127.0.0.1, port: 51001, rate_hz: 100}
///   speed: 1                # K times real time
///   lockstep: false         # one ground-station tick per "tick" datagram
///   plan: true              # the scenario's own command plan runs
///   duration: 0             # [s] simulated; 0: the scenario's (a testbed: until stopped)
///   faults:
///     seed: 7               # default: the scenario's seed
///     commands:  {loss: 0.01, duplicate: 0.0, reorder: 0.01, delay: 0.0, jitter: 0.0}
///     telemetry: {loss: 0.02, reorder: 0.01, swap: 0.001, swap_kind: rotate}
///     silent: [{link: B, from: 5.0, to: 8.0}]   # the link stops answering (to: absent = for good)
/// ```

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "fssim/model/testbed.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"

namespace fssim::twin {

/// An IPv4 address (host byte order).
struct Ipv4 {
  uint32_t host = 0;

  /// A dotted quad "a.b.c.d" (each 0..255), else nullopt.
  static std::optional<Ipv4> parse(std::string_view s);
  static constexpr Ipv4 of(uint8_t a, uint8_t b, uint8_t c, uint8_t d) {
    return {(uint32_t{a} << 24) | (uint32_t{b} << 16) | (uint32_t{c} << 8) | uint32_t{d}};
  }
  std::string str() const;
  /// The address k after this one (links_base + k).
  Ipv4 plus(uint32_t k) const { return {host + k}; }
  bool loopback() const { return (host >> 24) == 127; }
  bool operator==(const Ipv4&) const = default;
};

/// How the byte-swap fault reorders a telemetry datagram's four float32 fields (thesis Ch. IV:
/// "the order of the data received would swap, usually by one place").
enum class SwapKind {
  Rotate,    ///< the 16 bytes shifted by one field: (v, tau, checksum, q); the checksum sees it
  Exchange,  ///< two of position, velocity, torque exchanged; the checksum cannot see it
};

/// The emulated network faults of one direction. Each datagram draws its fate independently
/// from the fault injector's seeded stream (fault_injector.hpp).
struct FaultSettings {
  double loss = 0.0;       ///< probability a datagram is lost
  double duplicate = 0.0;  ///< probability a datagram arrives twice
  double reorder = 0.0;    ///< probability it is held back and delivered right after the next one
  double delay = 0.0;      ///< fixed transit delay [s] of simulated time
  double jitter = 0.0;     ///< plus a uniform delay in [0, jitter) [s]
  double swap = 0.0;       ///< telemetry only: probability the fields arrive in the wrong order
  SwapKind swap_kind = SwapKind::Rotate;

  bool any() const {
    return loss > 0 || duplicate > 0 || reorder > 0 || delay > 0 || jitter > 0 || swap > 0;
  }
};

/// A link that stops answering over [from, to) (simulated time): commands to it are lost and it
/// sends no telemetry; its firmware keeps running (the driver holds its last command, the
/// joint-limit rule still acts), as when its Wi-Fi drops out.
struct SilentWindow {
  int link = -1;
  double from = 0.0;                                    ///< [s]
  double to = std::numeric_limits<double>::infinity();  ///< [s]
};

struct TwinFaults {
  FaultSettings commands;   ///< ground station -> links
  FaultSettings telemetry;  ///< links -> ground station
  std::vector<SilentWindow> silent;
  std::optional<uint64_t> seed;  ///< default: the scenario's seed

  bool any() const { return commands.any() || telemetry.any() || !silent.empty(); }
};

/// The Vicon Tracker "UDP Object Stream" the twin sends (vicon_stream.hpp).
struct ViconSettings {
  bool enabled = true;
  std::optional<Ipv4> address;  ///< destination; default: the ground station's address
  int port = 51001;
  double rate_hz = 100.0;  ///< frames per second of simulated time
};

struct TwinConfig {
  Ipv4 links_base = Ipv4::of(127, 0, 1, 1);
  std::optional<Ipv4> bind;  ///< one address for every link (ports command_port + k)
  Ipv4 ground = Ipv4::of(127, 0, 0, 1);
  int command_port = 4097;
  int telemetry_port = 25010;  ///< link k: telemetry_port + kTelemetryPortStep k
  int control_port = 4096;
  ViconSettings vicon;
  double speed = 1.0;
  bool lockstep = false;
  bool plan = true;
  double duration = 0.0;  ///< [s]; 0: the scenario's (from a testbed: until stopped)
  TwinFaults faults;
  /// When set, the control port takes a request only when it begins `key <token> `
  /// (control_protocol.hpp); it takes requests from the `ground` address only in any case.
  std::string control_token;

  static constexpr int kTelemetryPortStep = 10;
  static constexpr std::size_t kMaxTokenLength = 64;

  /// Where link k listens for commands.
  Ipv4 linkAddress(int k) const { return bind ? *bind : links_base.plus(static_cast<uint32_t>(k)); }
  int linkPort(int k) const { return bind ? command_port + k : command_port; }
  /// The address of the twin's own sockets (control port, motion-capture sender).
  Ipv4 hostAddress() const { return bind ? *bind : links_base; }
  int telemetryPort(int k) const { return telemetry_port + kTelemetryPortStep * k; }
  Ipv4 viconAddress() const { return vicon.address ? *vicon.address : ground; }
};

/// Reads a `twin:` map strictly (unknown keys with a did-you-mean, ranges, link names of `tb`);
/// every problem an fssim::InputError naming file, line and key.
TwinConfig parseTwinConfig(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb);

/// A setting that cannot work: the key it concerns (as in the `twin:` section) and why.
struct ConfigProblem {
  std::string key, message;
};
/// Checks what depends on the number of links: ports within range, link addresses within their
/// /24 network, the control port apart from the links'; and the control token.
std::optional<ConfigProblem> checkTwinConfig(const TwinConfig& c, int num_links);

/// Why `token` cannot be a control token ("" when it can: up to kMaxTokenLength printable ASCII
/// characters, no spaces; empty = no token).
std::string controlTokenProblem(const std::string& token);

/// Applies one `--fault KEY=VALUE` flag: KEY is `commands.<fault>` or `telemetry.<fault>`
/// (loss, duplicate, reorder, delay, jitter; telemetry also swap, swap_kind), `seed`, or
/// `silent` with VALUE `LINK:FROM[:TO]`. Throws fssim::InputError naming the flag.
void applyFaultFlag(const std::string& kv, const Testbed& tb, TwinFaults& f);

/// The `twin:` section's data in a scenario.
struct TwinSection : ScenarioSectionData {
  TwinConfig config;
};

/// The `twin:` section of the scenario loader (scenario_section.hpp).
SectionSpec section();

/// The scenario's `twin:` settings, or nullptr when it has none.
const TwinConfig* twinConfigOf(const Scenario& s);

}  // namespace fssim::twin
