#include "scenario/command_checks.hpp"

#include <fmt/format.h>

#include <cmath>

#include "fssim/devices/servo_drive.hpp"
#include "fssim/util/text.hpp"
#include "scenario/scenario_readers.hpp"

namespace fssim::scenario_detail {

namespace {

// A segment shorter than this fraction of a ground-station period is warned about.
constexpr double kShortFraction = 0.1;

// The keys that set a command's speed, most specific first.
const char* const kSpeedKeys[] = {"speed",           "speed_deg_s", "duration",   "velocity",
                                  "velocity_deg_s",  "to_deg_s",    "from_deg_s", "max_speed",
                                  "max_speed_deg_s", "steps"};

// Where command `c` set its speed: the key path and its line (the command's line and path when
// the command is not in the file's `commands:` list, e.g. a section's).
KeyLocation speedKey(const YAML::Node& root, const Scenario& s, int c) {
  const std::string path = fmt::format("commands[{}]", c);
  const YAML::Node list = root["commands"];
  const int line = c >= 0 && c < static_cast<int>(s.commands.size()) ? s.commands[c].line : 0;
  if (!list || !list.IsSequence() || c < 0 || c >= static_cast<int>(list.size()) ||
      !list[c].IsMap())
    return {c < 0 ? std::string("commands") : path, line};
  const YAML::Node n = list[c];
  for (const char* k : kSpeedKeys)
    if (n[k]) return {path + "." + k, YamlCtx::line(n[k])};
  return {path, YamlCtx::line(n)};
}

// " (it gives X in degrees and the speed in rad/s: did you mean 'speed_deg_s'?)" when a move
// mixes the two units, else "".
std::string unitHint(const YAML::Node& root, int c) {
  const YAML::Node list = root["commands"];
  if (!list || !list.IsSequence() || c < 0 || c >= static_cast<int>(list.size())) return "";
  const YAML::Node n = list[c];
  if (!n.IsMap()) return "";
  if (n["to_deg"] && n["speed"])
    return " (the target is in degrees, 'speed' in rad/s: did you mean 'speed_deg_s'?)";
  if (n["to"] && n["speed_deg_s"])
    return " (the target is in rad, 'speed_deg_s' in deg/s: did you mean 'speed'?)";
  return "";
}

std::string speedText(double v) {
  return fmt::format("{} rad/s ({} deg/s)", shortNumber(v, 4), shortNumber(v / kDeg, 4));
}

// A start beyond the firmware's joint-limit rule: "initial.q_deg.A" and its line (the file's
// initial section, else the scenario's line 0).
void initialLimitWarnings(const YAML::Node& root, const Scenario& s, std::vector<std::string>& out) {
  const YAML::Node init = root["initial"];
  for (std::size_t i = 0; i < s.testbed.links.size(); ++i) {
    const Link& L = s.testbed.links[i];
    const double q = s.q_initial[static_cast<int>(i)], limit = L.servo.joint_limit;
    if (std::abs(q) <= limit * (1.0 + 1e-12)) continue;
    std::string key = "initial";
    int line = 0;
    for (const char* k : {"q", "q_deg"})
      if (init && init.IsMap() && init[k] && init[k].IsMap() && init[k][L.name]) {
        key = fmt::format("initial.{}.{}", k, L.name);
        line = YamlCtx::line(init[k][L.name]);
      }
    out.push_back(InputError(s.file, line, key,
                             fmt::format("link {} starts at {}, beyond the firmware's joint-limit "
                                         "rule (|q| < {}): the firmware refuses every command "
                                         "that does not point back toward zero, a hold at zero "
                                         "speed included",
                                         L.name, fmtDeg(q), fmtDeg(limit)))
                      .what());
  }
}

}  // namespace

std::vector<std::string> commandWarnings(const YAML::Node& root, const Scenario& s) {
  std::vector<std::string> out;
  initialLimitWarnings(root, s, out);
  const auto warn = [&](int c, const std::string& message) {
    const KeyLocation at = speedKey(root, s, c);
    out.push_back(InputError(s.file, at.line, at.key, message).what());
  };
  const double period = 1.0 / s.ground_rate_hz;
  for (const VelocitySegment& seg : s.plan.segments()) {
    const Link& L = s.testbed.links[seg.link];
    const double limit = devices::servoSI(L.servo).vel_limit;
    const double peak = seg.peakSpeed();
    if (peak > limit * (1.0 + 1e-9))
      warn(seg.command,
           fmt::format("link {} is asked for {}, beyond its driver's velocity limit {} (r0x3a): "
                       "the driver clamps it there{}",
                       L.name, speedText(peak), speedText(limit), unitHint(root, seg.command)));
    if (seg.duration() < kShortFraction * period * (1.0 - 1e-9))
      warn(seg.command,
           fmt::format("link {} is to move {} in {} ms at {}, shorter than a tenth of a "
                       "ground-station period ({} ms): the ground station spreads it over the "
                       "period, at a tenth of the planned speed or less{}",
                       L.name, fmtDeg(std::abs(seg.total())), shortNumber(seg.duration() * 1e3, 3),
                       speedText(peak), shortNumber(period * 1e3, 3), unitHint(root, seg.command)));
  }
  for (const PositionTarget& g : s.plan.targets()) {
    const Link& L = s.testbed.links[g.link];
    const double limit = devices::servoSI(L.servo).vel_limit;
    if (g.max_speed > limit * (1.0 + 1e-9))
      warn(g.command, fmt::format("link {}: max_speed {} is beyond its driver's velocity limit "
                                  "{} (r0x3a): the driver clamps it there",
                                  L.name, speedText(g.max_speed), speedText(limit)));
  }
  return out;
}

}  // namespace fssim::scenario_detail
