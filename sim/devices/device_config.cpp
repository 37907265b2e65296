#include "fssim/devices/device_config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

namespace fssim::devices {

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kMicro = 1e-6;

double readProbability(const YAML::Node& n, const YamlCtx& ctx) {
  const double p = readDouble(n, ctx);
  if (p < 0.0 || p >= 1.0) ctx.fail(n, fmt::format("probability must lie in [0, 1) (is {})", p));
  return p;
}

void readTorqueSensor(const YAML::Node& n, const YamlCtx& ctx, TorqueSensorParams& p) {
  checkMap(n, ctx,
           {"rated_torque", "sensitivity", "overload", "excitation_v", "adc_ref_v", "gain", "bits",
            "offset_counts", "noise_counts", "tare_samples", "tare", "counts_per_mv",
            "nm_per_mv"});
  if (n["rated_torque"]) p.rated_torque = readPositive(n["rated_torque"], ctx / "rated_torque");
  if (n["sensitivity"]) p.sensitivity = readPositive(n["sensitivity"], ctx / "sensitivity");
  if (n["overload"]) {
    p.overload = readPositive(n["overload"], ctx / "overload");
  }
  if (n["excitation_v"]) p.excitation_v = readPositive(n["excitation_v"], ctx / "excitation_v");
  if (n["adc_ref_v"]) p.adc_ref_v = readPositive(n["adc_ref_v"], ctx / "adc_ref_v");
  if (n["gain"]) p.gain = readPositive(n["gain"], ctx / "gain");
  if (n["bits"]) {
    p.bits = readInt(n["bits"], ctx / "bits");
    if (p.bits < 8 || p.bits > 30) (ctx / "bits").fail(n["bits"], "must lie in [8, 30]");
  }
  if (n["offset_counts"]) p.offset_counts = readDouble(n["offset_counts"], ctx / "offset_counts");
  if (n["noise_counts"])
    p.noise_counts = readNonNegative(n["noise_counts"], ctx / "noise_counts");
  if (n["tare_samples"]) {
    p.tare_samples = readInt(n["tare_samples"], ctx / "tare_samples");
    if (p.tare_samples < 1) (ctx / "tare_samples").fail(n["tare_samples"], "must be at least 1");
  }
  if (n["tare"]) p.tare = readBool(n["tare"], ctx / "tare");
  if (n["counts_per_mv"])
    p.counts_per_mv = readPositive(n["counts_per_mv"], ctx / "counts_per_mv");
  if (n["nm_per_mv"]) p.nm_per_mv = readPositive(n["nm_per_mv"], ctx / "nm_per_mv");
}

void readPads(const YAML::Node& n, const YamlCtx& ctx, std::vector<PadImperfection>& pads) {
  if (!n.IsMap()) ctx.fail(n, "must be a map from body or pad name to {drag, misalignment}");
  for (const auto& kv : n) {
    PadImperfection p;
    p.target = kv.first.as<std::string>();
    const YamlCtx c = ctx / p.target;
    checkMap(kv.second, c, {"drag", "misalignment"});
    if (kv.second["drag"]) p.drag = readNonNegative(kv.second["drag"], c / "drag");
    if (kv.second["misalignment"]) {
      const Eigen::VectorXd f = readVector(kv.second["misalignment"], c / "misalignment", 2);
      p.misalignment = f;
    }
    p.line = YamlCtx::line(kv.first);
    pads.push_back(p);
  }
}

}  // namespace

bool DeviceConfig::hasDisturbances() const {
  if (tilt.angle != 0.0 || drag_time_constant > 0.0 || tubing_damping > 0.0) return true;
  if (table.any() || tube.on()) return true;
  for (const auto& [name, c] : tubing_per_link)
    if (c > 0.0) return true;
  for (const auto& p : pads)
    if (p.drag > 0.0 || p.misalignment.squaredNorm() > 0.0) return true;
  return false;
}

namespace {

// The keys of devices:' nested maps, read by their parsers below and named by
// requireNestedKeysInPlace.
const std::vector<std::string> kTelemetryKeys = {"loss", "reorder"};
const std::vector<std::string> kBearingsKeys = {"drag_time_constant", "pads", "tubing_damping"};
const std::vector<std::string> kTiltKeys = {"angle_urad", "direction_deg"};
const std::vector<std::string> kMocapKeys = {"position_sigma", "angle_sigma_deg"};
const std::vector<std::string> kTubeKeys = {"stiffness", "damping", "anchor", "attach"};

// A key of one of the nested maps written at the top of `devices:` (`devices: {drag_time_constant:
// 90}`) is named with where it belongs, rather than only "unknown key".
void requireNestedKeysInPlace(const YAML::Node& node, const fssim::YamlCtx& ctx) {
  if (!node.IsMap()) return;
  const std::pair<const char*, const std::vector<std::string>*> nested[] = {
      {"bearings", &kBearingsKeys},
      {"telemetry", &kTelemetryKeys},
      {"table_tilt", &kTiltKeys},
      {"tube", &kTubeKeys},
      {"mocap", &kMocapKeys}};
  for (const auto& kv : node) {
    if (!kv.first.IsScalar()) continue;  // checkMap names a key that is not a plain word
    const std::string k = kv.first.Scalar();
    for (const auto& [map, keys] : nested)
      if (std::find(keys->begin(), keys->end(), k) != keys->end())
        (ctx / k).fail(kv.first, fmt::format("'{}' belongs under devices.{}: write "
                                             "`devices: {{{}: {{{}: ...}}}}`",
                                             k, map, map, k));
  }
}

// `table_map: FILE`, relative to the file `devices:` is in; the map's own errors name the map.
TableField readTableMapKey(const YAML::Node& n, const YamlCtx& ctx) {
  const std::string name = readString(n, ctx);
  std::filesystem::path p(name);
  if (p.is_relative() && !ctx.file.empty())
    p = std::filesystem::path(ctx.file).parent_path() / p;
  if (!std::filesystem::is_regular_file(p))
    ctx.fail(n, fmt::format("no table map file '{}'", p.string()));
  return loadTableMap(p.string());
}

TubeConfig readTube(const YAML::Node& t, const YamlCtx& c) {
  checkMap(t, c, kTubeKeys, {"anchor"});
  TubeConfig tube;
  if (t["stiffness"]) tube.stiffness = readNonNegative(t["stiffness"], c / "stiffness");
  if (t["damping"]) tube.damping = readNonNegative(t["damping"], c / "damping");
  tube.anchor = readVector(t["anchor"], c / "anchor", 2);
  if (t["attach"]) tube.attach = readVector(t["attach"], c / "attach", 2);
  return tube;
}

}  // namespace

DeviceConfig parseDeviceConfig(const YAML::Node& node, const fssim::YamlCtx& ctx) {
  DeviceConfig cfg;
  if (!node || node.IsNull()) return cfg;
  requireNestedKeysInPlace(node, ctx);
  checkMap(node, ctx,
           {"servo", "firmware_phase", "torque_sensor", "telemetry", "bearings", "table_tilt",
            "table_map", "tube", "mocap"});
  if (node["servo"])
    cfg.servo = readChoice(node["servo"], ctx / "servo", {"emulated", "ideal"}) == "ideal"
                    ? ServoMode::Ideal
                    : ServoMode::Emulated;
  if (node["firmware_phase"])
    cfg.random_firmware_phase = readChoice(node["firmware_phase"], ctx / "firmware_phase",
                                           {"zero", "random"}) == "random";
  if (node["torque_sensor"])
    readTorqueSensor(node["torque_sensor"], ctx / "torque_sensor", cfg.torque_sensor);
  if (const YAML::Node t = node["telemetry"]) {
    const YamlCtx c = ctx / "telemetry";
    checkMap(t, c, kTelemetryKeys);
    if (t["loss"]) cfg.telemetry_loss = readProbability(t["loss"], c / "loss");
    if (t["reorder"]) cfg.telemetry_reorder = readProbability(t["reorder"], c / "reorder");
  }
  if (const YAML::Node b = node["bearings"]) {
    const YamlCtx c = ctx / "bearings";
    checkMap(b, c, kBearingsKeys);
    if (b["drag_time_constant"])
      cfg.drag_time_constant = readPositive(b["drag_time_constant"], c / "drag_time_constant");
    if (b["pads"]) readPads(b["pads"], c / "pads", cfg.pads);
    if (const YAML::Node tb = b["tubing_damping"]) {
      const YamlCtx ct = c / "tubing_damping";
      if (tb.IsMap()) {
        for (const auto& kv : tb) {
          const std::string name = kv.first.as<std::string>();
          cfg.tubing_per_link.emplace_back(name, readNonNegative(kv.second, ct / name));
        }
      } else {
        cfg.tubing_damping = readNonNegative(tb, ct);
      }
    }
  }
  if (const YAML::Node t = node["table_tilt"]) {
    const YamlCtx c = ctx / "table_tilt";
    checkMap(t, c, kTiltKeys, {"angle_urad"});
    cfg.tilt.angle = readNonNegative(t["angle_urad"], c / "angle_urad") * kMicro;
    if (cfg.tilt.angle > 0.1) (c / "angle_urad").fail(t["angle_urad"], "tilt above 0.1 rad");
    if (t["direction_deg"]) cfg.tilt.direction = readDouble(t["direction_deg"], c / "direction_deg") * kDeg;
  }
  if (node["table_map"]) cfg.table = readTableMapKey(node["table_map"], ctx / "table_map");
  if (node["tube"]) cfg.tube = readTube(node["tube"], ctx / "tube");
  if (const YAML::Node mc = node["mocap"]) {
    const YamlCtx c = ctx / "mocap";
    checkMap(mc, c, kMocapKeys);
    if (mc["position_sigma"])
      cfg.mocap.position_sigma = readNonNegative(mc["position_sigma"], c / "position_sigma");
    if (mc["angle_sigma_deg"])
      cfg.mocap.angle_sigma = readNonNegative(mc["angle_sigma_deg"], c / "angle_sigma_deg") * kDeg;
  }
  return cfg;
}

}  // namespace fssim::devices
