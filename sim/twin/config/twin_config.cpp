// The `twin:` scenario section and the `--fault` flags (twin_config.hpp).
#include "fssim/twin/twin_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <functional>

#include "fssim/scenario/scenario_section.hpp"

namespace fssim::twin {

namespace {

const std::vector<std::string> kKeys = {
    "links_base", "bind",  "ground",   "command_port", "telemetry_port", "control_port",
    "vicon",      "speed", "lockstep", "plan",         "duration",       "faults",
    "control_token"};
const std::vector<std::string> kFaultNames = {"loss",   "duplicate", "reorder",  "delay",
                                              "jitter", "swap",      "swap_kind"};

// Reports a bad value: (message) -> never returns.
using Fail = std::function<void(const std::string&)>;

// Sets fault `name` of one direction to `v`, checking its range.
void setFault(FaultSettings& f, const std::string& name, double v, bool telemetry,
              const Fail& fail) {
  const bool probability =
      name == "loss" || name == "duplicate" || name == "reorder" || name == "swap";
  if (probability && !(v >= 0.0 && v <= 1.0))
    fail(fmt::format("a probability must be within [0, 1], got {}", v));
  if (!probability && !(v >= 0.0 && std::isfinite(v)))
    fail(fmt::format("a delay must be a finite number of seconds >= 0, got {}", v));
  if (name == "swap" && !telemetry) fail("the byte-swap fault is a telemetry fault");
  if (name == "loss") f.loss = v;
  if (name == "duplicate") f.duplicate = v;
  if (name == "reorder") f.reorder = v;
  if (name == "delay") f.delay = v;
  if (name == "jitter") f.jitter = v;
  if (name == "swap") f.swap = v;
}

SwapKind parseSwapKind(const std::string& s, const Fail& fail) {
  if (s == "rotate") return SwapKind::Rotate;
  if (s == "exchange") return SwapKind::Exchange;
  fail(fmt::format("'{}' is not one of rotate, exchange", s));
  return SwapKind::Rotate;
}

Ipv4 readAddress(const YAML::Node& n, const YamlCtx& ctx) {
  const std::string s = readString(n, ctx);
  const auto a = Ipv4::parse(s);
  if (!a) ctx.fail(n, fmt::format("'{}' is not an IPv4 address (a.b.c.d)", s));
  return *a;
}

int readPort(const YAML::Node& n, const YamlCtx& ctx) {
  const int p = readInt(n, ctx);
  if (p < 1 || p > 65535) ctx.fail(n, fmt::format("a UDP port is within 1..65535, got {}", p));
  return p;
}

int linkIndex(const Testbed& tb, const std::string& name, const Fail& fail) {
  const int i = tb.linkIndex(name);
  if (i < 0) {
    std::vector<std::string> names;
    for (const auto& L : tb.links) names.push_back(L.name);
    const std::string hint = closestMatch(name, names);
    fail(fmt::format("no link '{}'{}", name,
                     hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
  }
  return i;
}

FaultSettings readDirection(const YAML::Node& n, const YamlCtx& ctx, bool telemetry) {
  checkMap(n, ctx, kFaultNames);
  FaultSettings f;
  for (const auto& kv : n) {
    const std::string key = kv.first.as<std::string>();
    const YamlCtx kc = ctx / key;
    const Fail fail = [&](const std::string& m) { kc.fail(kv.second, m); };
    if (key == "swap_kind" && !telemetry) fail("the byte-swap fault is a telemetry fault");
    if (key == "swap_kind")
      f.swap_kind = parseSwapKind(readString(kv.second, kc), fail);
    else
      setFault(f, key, readDouble(kv.second, kc), telemetry, fail);
  }
  return f;
}

std::vector<SilentWindow> readSilent(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of {link, from, to}");
  std::vector<SilentWindow> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const YamlCtx c = ctx[i];
    checkMap(n[i], c, {"link", "from", "to"}, {"link"});
    SilentWindow w;
    w.link = linkIndex(tb, readString(n[i]["link"], c / "link"),
                       [&](const std::string& m) { (c / "link").fail(n[i]["link"], m); });
    w.from = n[i]["from"] ? readNonNegative(n[i]["from"], c / "from") : 0.0;
    if (n[i]["to"]) {
      w.to = readDouble(n[i]["to"], c / "to");
      if (!(w.to > w.from)) (c / "to").fail(n[i]["to"], "must be after 'from'");
    }
    out.push_back(w);
  }
  return out;
}

TwinFaults readFaults(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb) {
  checkMap(n, ctx, {"seed", "commands", "telemetry", "silent"});
  TwinFaults f;
  if (n["seed"]) {
    try {
      f.seed = n["seed"].as<uint64_t>();
    } catch (const YAML::Exception&) {
      (ctx / "seed").fail(n["seed"], "expected a non-negative integer");
    }
  }
  if (n["commands"]) f.commands = readDirection(n["commands"], ctx / "commands", false);
  if (n["telemetry"]) f.telemetry = readDirection(n["telemetry"], ctx / "telemetry", true);
  if (n["silent"]) f.silent = readSilent(n["silent"], ctx / "silent", tb);
  return f;
}

ViconSettings readVicon(const YAML::Node& n, const YamlCtx& ctx) {
  checkMap(n, ctx, {"enabled", "address", "port", "rate_hz"});
  ViconSettings v;
  if (n["enabled"]) v.enabled = readBool(n["enabled"], ctx / "enabled");
  if (n["address"]) v.address = readAddress(n["address"], ctx / "address");
  if (n["port"]) v.port = readPort(n["port"], ctx / "port");
  if (n["rate_hz"]) v.rate_hz = readPositive(n["rate_hz"], ctx / "rate_hz");
  return v;
}

double parseNumber(const std::string& s, const Fail& fail) {
  double v = 0.0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
    fail(fmt::format("'{}' is not a finite number", s));
  return v;
}

SectionOutput parseSection(const YAML::Node& n, const YamlCtx& ctx, const SectionInput& in) {
  auto data = std::make_shared<TwinSection>();
  data->config = parseTwinConfig(n, ctx, in.draft.testbed);
  if (const auto bad = checkTwinConfig(data->config, in.draft.testbed.numJoints()))
    (ctx / bad->key).fail(n[bad->key] ? n[bad->key] : n, bad->message);
  SectionOutput out;
  out.data = std::move(data);
  return out;
}

}  // namespace

std::optional<Ipv4> Ipv4::parse(std::string_view s) {
  uint32_t host = 0;
  const char* p = s.data();
  const char* end = s.data() + s.size();
  for (int part = 0; part < 4; ++part) {
    if (part > 0) {
      if (p == end || *p != '.') return std::nullopt;
      ++p;
    }
    if (p == end || *p < '0' || *p > '9') return std::nullopt;
    unsigned v = 0;
    const auto [q, ec] = std::from_chars(p, end, v);
    if (ec != std::errc() || v > 255 || q - p > 3) return std::nullopt;
    host = (host << 8) | v;
    p = q;
  }
  if (p != end) return std::nullopt;
  return Ipv4{host};
}

std::string Ipv4::str() const {
  return fmt::format("{}.{}.{}.{}", host >> 24, (host >> 16) & 255, (host >> 8) & 255, host & 255);
}

TwinConfig parseTwinConfig(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb) {
  checkMap(n, ctx, kKeys);
  TwinConfig c;
  if (n["links_base"]) c.links_base = readAddress(n["links_base"], ctx / "links_base");
  if (n["bind"]) c.bind = readAddress(n["bind"], ctx / "bind");
  if (n["ground"]) c.ground = readAddress(n["ground"], ctx / "ground");
  if (n["command_port"]) c.command_port = readPort(n["command_port"], ctx / "command_port");
  if (n["telemetry_port"]) c.telemetry_port = readPort(n["telemetry_port"], ctx / "telemetry_port");
  if (n["control_port"]) c.control_port = readPort(n["control_port"], ctx / "control_port");
  if (n["vicon"]) c.vicon = readVicon(n["vicon"], ctx / "vicon");
  if (n["speed"]) c.speed = readPositive(n["speed"], ctx / "speed");
  if (n["lockstep"]) c.lockstep = readBool(n["lockstep"], ctx / "lockstep");
  if (n["plan"]) c.plan = readBool(n["plan"], ctx / "plan");
  if (n["duration"]) c.duration = readNonNegative(n["duration"], ctx / "duration");
  if (n["faults"]) c.faults = readFaults(n["faults"], ctx / "faults", tb);
  if (n["control_token"]) c.control_token = readString(n["control_token"], ctx / "control_token");
  return c;
}

std::optional<ConfigProblem> checkTwinConfig(const TwinConfig& c, int num_links) {
  const int last = std::max(num_links - 1, 0);
  if (const std::string why = controlTokenProblem(c.control_token); !why.empty())
    return ConfigProblem{"control_token", why};
  if (c.telemetryPort(last) > 65535)
    return ConfigProblem{"telemetry_port",
                         fmt::format("link {} would send to port {}, beyond 65535", last + 1,
                                     c.telemetryPort(last))};
  if (c.linkPort(last) > 65535)
    return ConfigProblem{
        "command_port",
        fmt::format("link {} would listen on port {}, beyond 65535", last + 1, c.linkPort(last))};
  if (!c.bind && (c.links_base.host & 255u) + static_cast<uint32_t>(last) > 255u)
    return ConfigProblem{"links_base", fmt::format("{} links from {} run past the end of its /24 "
                                                   "network",
                                                   num_links, c.links_base.str())};
  for (int k = 0; k < num_links; ++k)
    if (c.linkAddress(k) == c.hostAddress() && c.linkPort(k) == c.control_port)
      return ConfigProblem{"control_port",
                           fmt::format("port {} on {} is link {}'s command port", c.control_port,
                                       c.hostAddress().str(), k + 1)};
  return std::nullopt;
}

std::string controlTokenProblem(const std::string& token) {
  if (token.size() > TwinConfig::kMaxTokenLength)
    return fmt::format("a control token is at most {} characters, got {}",
                       TwinConfig::kMaxTokenLength, token.size());
  for (char ch : token)
    if (ch <= ' ' || ch > '~')
      return "a control token is printable ASCII without spaces (one field of the control "
             "message)";
  return "";
}

void applyFaultFlag(const std::string& kv, const Testbed& tb, TwinFaults& f) {
  const Fail fail = [&](const std::string& m) {
    throw InputError("command line", 0, "--fault", fmt::format("'{}': {}", shownKey(kv), m));
  };
  const auto eq = kv.find('=');
  if (eq == std::string::npos) fail("expected KEY=VALUE");
  const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
  if (key == "seed") {
    uint64_t s = 0;
    const auto [p, ec] = std::from_chars(value.data(), value.data() + value.size(), s);
    if (ec != std::errc() || p != value.data() + value.size())
      fail("the seed is a non-negative integer");
    f.seed = s;
    return;
  }
  if (key == "silent") {  // LINK:FROM[:TO]
    const auto c1 = value.find(':');
    if (c1 == std::string::npos) fail("expected silent=LINK:FROM[:TO]");
    const auto c2 = value.find(':', c1 + 1);
    SilentWindow w;
    w.link = linkIndex(tb, value.substr(0, c1), fail);
    w.from = parseNumber(
        value.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1), fail);
    if (w.from < 0) fail("FROM must not be negative");
    if (c2 != std::string::npos) {
      w.to = parseNumber(value.substr(c2 + 1), fail);
      if (!(w.to > w.from)) fail("TO must be after FROM");
    }
    f.silent.push_back(w);
    return;
  }
  const auto dot = key.find('.');
  const std::string dir = key.substr(0, dot);
  const std::string name = dot == std::string::npos ? std::string() : key.substr(dot + 1);
  if ((dir != "commands" && dir != "telemetry") ||
      std::find(kFaultNames.begin(), kFaultNames.end(), name) == kFaultNames.end()) {
    std::vector<std::string> keys = {"seed", "silent"};
    for (const char* d : {"commands", "telemetry"})
      for (const std::string& n : kFaultNames) keys.push_back(std::string(d) + "." + n);
    const std::string hint = closestMatch(key, keys);
    fail(fmt::format(
        "KEY is commands.FAULT or telemetry.FAULT (FAULT: loss, duplicate, reorder, delay, "
        "jitter; telemetry also swap, swap_kind), seed or silent{}",
        hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
  }
  FaultSettings& fs = dir == "commands" ? f.commands : f.telemetry;
  if (name == "swap_kind") {
    if (dir != "telemetry") fail("the byte-swap fault is a telemetry fault");
    fs.swap_kind = parseSwapKind(value, fail);
  } else {
    setFault(fs, name, parseNumber(value, fail), dir == "telemetry", fail);
  }
}

SectionSpec section() { return {"twin", {}, "", &parseSection}; }

const TwinConfig* twinConfigOf(const Scenario& s) {
  const TwinSection* t = s.section<TwinSection>("twin");
  return t ? &t->config : nullptr;
}

}  // namespace fssim::twin
