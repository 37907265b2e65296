#include "fssim/control/control_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fssim/control/ee_plan.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario_section.hpp"

namespace fssim::control {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Slack of "a whole number of timesteps" (relative).
constexpr double kStepRatioTol = 1e-6;

const std::vector<std::string> kKeys = {"mocap", "station_keeping", "joint_tracking",
                                        "end_effector"};
const std::vector<std::string> kSkKeys = {"rate_hz",       "bandwidth",    "damping",
                                          "yaw_bandwidth", "yaw_damping",  "estimator_bandwidth",
                                          "feedforward",   "wheel_unload", "hold",
                                          "abort_error",   "abort_yaw_deg", "integral_bandwidth"};
const std::vector<std::string> kJtKeys = {"links", "gain", "max_speed_deg_s", "abort_error_deg"};
const std::vector<std::string> kEeKeys = {
    "link",        "sensor",      "line",     "gain",    "settle", "max_speed_deg_s",
    "abort_error", "damping",     "null_space", "base_yaw", "feasibility"};

std::vector<std::string> linkNames(const Testbed& tb) {
  std::vector<std::string> v;
  for (const auto& L : tb.links) v.push_back(L.name);
  return v;
}

// A link given by name, with a did-you-mean.
int readLink(const YAML::Node& n, const YamlCtx& c, const Testbed& tb) {
  const std::string name = readString(n, c);
  const int i = tb.linkIndex(name);
  if (i < 0) {
    const std::string hint = closestMatch(name, linkNames(tb));
    c.fail(n, fmt::format("no link '{}' in testbed '{}'{}", name, tb.name,
                          hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
  }
  return i;
}

// The period 1 / rate must be a whole number of physics steps.
void checkWholeSteps(double rate, double dt, const YAML::Node& at, const YamlCtx& c) {
  const double k = 1.0 / (rate * dt);
  if (std::abs(k - std::round(k)) > kStepRatioTol * k || std::round(k) < 1.0)
    c.fail(at,
           fmt::format("the period 1 / {} Hz is not a whole number of timesteps ({} s)", rate, dt));
}

MocapStreamSpec readMocap(const YAML::Node& n, const YamlCtx& c, const Scenario& s) {
  checkMap(n, c, {"rate_hz", "latency", "markers"}, {"markers"});
  MocapStreamSpec m;
  m.fitted = true;
  if (n["rate_hz"]) m.rate_hz = readPositive(n["rate_hz"], c / "rate_hz");
  if (n["latency"]) m.latency = readNonNegative(n["latency"], c / "latency");
  if (m.latency > 1.0) (c / "latency").fail(n["latency"], "latency above 1 s");
  const YAML::Node mk = n["markers"];
  const YamlCtx mc = c / "markers";
  if (!mk.IsSequence() || mk.size() == 0)
    mc.fail(mk, "expected a list of markers: base and/or end-effector (leaf) links");
  for (std::size_t i = 0; i < mk.size(); ++i) {
    if (readString(mk[i], mc[i]) == "base") {
      m.base = true;
      continue;
    }
    const int l = readLink(mk[i], mc[i], s.testbed);
    if (!s.testbed.links[l].isLeaf())
      mc[i].fail(mk[i], fmt::format("link '{}' carries no end-effector marker (not a leaf)",
                                    s.testbed.links[l].name));
    m.ee_links.push_back(l);
  }
  return m;
}

// The base's motion capture, needed by `who`.
void requireBaseMarker(const MocapStreamSpec& m, const YAML::Node& at, const YamlCtx& c,
                       const std::string& who) {
  if (!m.fitted)
    c.fail(at, fmt::format("{} reads the base's motion capture, but no motion-capture stream is "
                           "fitted (add control.mocap with markers: [base])",
                           who));
  if (!m.base)
    c.fail(at, fmt::format("{} reads the base's motion capture, but control.mocap.markers does "
                           "not track 'base'",
                           who));
}

void requirePlanar(const Scenario& s, const YAML::Node& at, const YamlCtx& c, const char* who) {
  if (s.bearing == BearingModel::Free)
    c.fail(at, fmt::format("{} controls the planar base (bearing ideal or contact), not the "
                           "free-floating 6-DOF model",
                           who));
}

// A hold point the base starts beyond abort_error (or abort_yaw) from would abort the run at its
// first tick: refused before it, naming the hold.
void checkHoldReach(const StationKeepingSpec& k, const YAML::Node& m, const YamlCtx& c,
                    const Scenario& s) {
  if (!k.hold) return;
  const Eigen::Vector3d d = *k.hold - s.base_initial;
  const double dist = d.head<2>().norm();
  const double dyaw = std::abs(std::remainder(d.z(), 2.0 * M_PI));
  if (dist <= k.abort_error && dyaw <= k.abort_yaw) return;
  (c / "hold")
      .fail(m["hold"],
            fmt::format("the base starts {:.4g} m and {:.4g} deg from the hold point, beyond "
                        "abort_error {:.4g} m / abort_yaw_deg {:.4g}: the loop would abort at its "
                        "first tick (station keeping holds a point, it does not travel to one)",
                        dist, dyaw / kDeg, k.abort_error, k.abort_yaw / kDeg));
}

StationKeepingSpec readStationKeeping(const YAML::Node& n, const YamlCtx& c, const Scenario& s,
                                      const MocapStreamSpec& mocap) {
  const YAML::Node m = n.IsNull() ? YAML::Node(YAML::NodeType::Map) : n;
  checkMap(m, c, kSkKeys);
  StationKeepingSpec k;
  k.line = YamlCtx::line(n);
  const BaseActuators& a = s.testbed.base.actuators;
  if (!a.thrusters.fitted())
    c.fail(n, fmt::format("station keeping needs the base's thrusters, and testbed '{}' fits none "
                          "(base.thrusters in {})",
                          s.testbed.name, s.testbed_file));
  requireBaseMarker(mocap, n, c, "station keeping");
  requirePlanar(s, n, c, "station keeping");
  k.use_wheel = a.wheel.fitted;
  k.rate_hz = 1.0 / a.thrusters.pwm_period;
  if (m["rate_hz"]) k.rate_hz = readPositive(m["rate_hz"], c / "rate_hz");
  checkWholeSteps(k.rate_hz, s.timestep, m["rate_hz"] ? m["rate_hz"] : n, c / "rate_hz");
  // The arm's momentum the feedforward differences changes once per ground tick: a faster loop
  // holds each change over the tick (station_keeping.hpp), which needs whole loop periods in it.
  const double per_tick = k.rate_hz / s.ground_rate_hz;
  if (per_tick > 1.0 && std::abs(per_tick - std::round(per_tick)) > 1e-9)
    (c / "rate_hz")
        .fail(m["rate_hz"] ? m["rate_hz"] : n,
              fmt::format("{:g} Hz is {:g} loop periods per ground-station tick ({:g} Hz): a loop "
                          "faster than the ground station must run a whole number of times per "
                          "tick (the arm's momentum it feeds forward changes once per tick); use "
                          "{:g} or {:g} Hz",
                          k.rate_hz, per_tick, s.ground_rate_hz,
                          std::floor(per_tick) * s.ground_rate_hz,
                          std::ceil(per_tick) * s.ground_rate_hz));
  if (m["bandwidth"]) k.bandwidth = readPositive(m["bandwidth"], c / "bandwidth");
  if (m["damping"]) k.damping = readPositive(m["damping"], c / "damping");
  if (m["yaw_bandwidth"]) k.yaw_bandwidth = readPositive(m["yaw_bandwidth"], c / "yaw_bandwidth");
  if (m["yaw_damping"]) k.yaw_damping = readPositive(m["yaw_damping"], c / "yaw_damping");
  if (m["estimator_bandwidth"])
    k.estimator_bandwidth = readPositive(m["estimator_bandwidth"], c / "estimator_bandwidth");
  if (m["feedforward"])
    k.feedforward =
        readChoice(m["feedforward"], c / "feedforward", {"telemetry", "none"}) == "telemetry";
  if (m["wheel_unload"]) k.wheel_unload = readNonNegative(m["wheel_unload"], c / "wheel_unload");
  if (m["integral_bandwidth"])
    k.integral_bandwidth = readNonNegative(m["integral_bandwidth"], c / "integral_bandwidth");
  if (k.integral_bandwidth > 0.5 * std::min(k.bandwidth, k.yaw_bandwidth))
    (c / "integral_bandwidth")
        .fail(m["integral_bandwidth"] ? m["integral_bandwidth"] : n,
              fmt::format("integral_bandwidth {} rad/s above half the loop's bandwidth ({} rad/s): "
                          "the integral would destabilize the loop",
                          k.integral_bandwidth, 0.5 * std::min(k.bandwidth, k.yaw_bandwidth)));
  if (const YAML::Node h = m["hold"]) {
    const YamlCtx hc = c / "hold";
    checkMap(h, hc, {"x", "y", "yaw_deg"}, {"x", "y"});
    k.hold = Eigen::Vector3d(readDouble(h["x"], hc / "x"), readDouble(h["y"], hc / "y"),
                             h["yaw_deg"] ? readDouble(h["yaw_deg"], hc / "yaw_deg") * kDeg : 0.0);
  }
  if (m["abort_error"]) k.abort_error = readPositive(m["abort_error"], c / "abort_error");
  if (m["abort_yaw_deg"])
    k.abort_yaw = readPositive(m["abort_yaw_deg"], c / "abort_yaw_deg") * kDeg;
  checkHoldReach(k, m, c, s);
  return k;
}

JointTrackingSpec readJointTracking(const YAML::Node& n, const YamlCtx& c, const Scenario& s) {
  const YAML::Node m = n.IsNull() ? YAML::Node(YAML::NodeType::Map) : n;
  checkMap(m, c, kJtKeys);
  JointTrackingSpec j;
  j.line = YamlCtx::line(n);
  if (const YAML::Node l = m["links"]) {
    const YamlCtx lc = c / "links";
    if (!l.IsSequence() || l.size() == 0) lc.fail(l, "expected a non-empty list of link names");
    for (std::size_t i = 0; i < l.size(); ++i) {
      const int k = readLink(l[i], lc[i], s.testbed);
      if (std::find(j.links.begin(), j.links.end(), k) != j.links.end())
        lc[i].fail(l[i], "link listed twice");
      j.links.push_back(k);
    }
  } else {
    for (int i = 0; i < s.testbed.numJoints(); ++i) j.links.push_back(i);
  }
  if (m["gain"]) j.gain = readPositive(m["gain"], c / "gain");
  if (m["max_speed_deg_s"])
    j.max_speed = readPositive(m["max_speed_deg_s"], c / "max_speed_deg_s") * kDeg;
  if (m["abort_error_deg"])
    j.abort_error = readPositive(m["abort_error_deg"], c / "abort_error_deg") * kDeg;
  return j;
}

void readLine(const YAML::Node& n, const YamlCtx& c, EeTrackingSpec& e) {
  checkMap(n, c, {"start", "duration", "length", "direction_deg", "to"});
  if (n["start"]) e.start = readNonNegative(n["start"], c / "start");
  if (n["duration"]) e.duration = readPositive(n["duration"], c / "duration");
  if (n["to"] && (n["length"] || n["direction_deg"]))
    c.fail(n, "give either 'to: [dx, dy]' or 'length' with 'direction_deg', not both");
  if (n["to"]) {
    e.delta = readVector(n["to"], c / "to", 2);
  } else {
    const double len = n["length"] ? readPositive(n["length"], c / "length") : 0.2;
    const double dir =
        n["direction_deg"] ? readDouble(n["direction_deg"], c / "direction_deg") * kDeg : M_PI / 2;
    e.delta = len * Eigen::Vector2d(std::cos(dir), std::sin(dir));
  }
  if (!(e.delta.norm() > 0.0)) (c / "to").fail(n, "the line must have a length");
}

// damping, null_space, base_yaw of the end-effector loop (resolved_rate.hpp).
void readEeLaw(const YAML::Node& m, const YamlCtx& c, const Scenario& s, EeTrackingSpec& e) {
  const Testbed& tb = s.testbed;
  if (const YAML::Node d = m["damping"]) {
    const YamlCtx dc = c / "damping";
    checkMap(d, dc, {"max", "threshold"});
    if (d["max"]) e.damping_max = readNonNegative(d["max"], dc / "max");
    if (d["threshold"]) e.damping_threshold = readPositive(d["threshold"], dc / "threshold");
  }
  if (const YAML::Node ns = m["null_space"]) {
    const YamlCtx nc = c / "null_space";
    checkMap(ns, nc, {"gain", "posture_deg", "posture", "limits", "manipulability"});
    if (ns["gain"]) e.null_gain = readNonNegative(ns["gain"], nc / "gain");
    if (ns["posture"]) e.posture_weight = readNonNegative(ns["posture"], nc / "posture");
    if (ns["limits"]) e.limit_weight = readNonNegative(ns["limits"], nc / "limits");
    if (ns["manipulability"])
      e.manipulability_weight = readNonNegative(ns["manipulability"], nc / "manipulability");
    if (const YAML::Node pd = ns["posture_deg"]) {
      const YamlCtx pc = nc / "posture_deg";
      std::vector<std::string> names;
      for (int l : e.links) names.push_back(tb.links[static_cast<std::size_t>(l)].name);
      checkMap(pd, pc, names, names);
      for (const std::string& nm : names) e.posture.push_back(readDouble(pd[nm], pc / nm) * kDeg);
    }
    if (e.null_gain >= s.ground_rate_hz)
      (nc / "gain").fail(ns["gain"], "null-space gain x the ground station's period must be < 1");
  }
  if (const YAML::Node by = m["base_yaw"]) {
    const YamlCtx bc = c / "base_yaw";
    const YAML::Node bm = by.IsNull() ? YAML::Node(YAML::NodeType::Map) : by;
    checkMap(bm, bc, {"gain", "yaw_deg"});
    e.hold_base_yaw = true;
    if (bm["gain"]) e.base_yaw_gain = readPositive(bm["gain"], bc / "gain");
    if (bm["yaw_deg"]) e.base_yaw = readDouble(bm["yaw_deg"], bc / "yaw_deg") * kDeg;
  }
}

void readEeFeasibility(const YAML::Node& m, const YamlCtx& c, EeTrackingSpec& e) {
  const YAML::Node f = m["feasibility"];
  if (!f) return;
  const YamlCtx fc = c / "feasibility";
  checkMap(f, fc,
           {"check", "joint_margin_deg", "speed_margin", "singular_min", "reach_margin",
            "tolerance"});
  if (f["check"]) e.check = readBool(f["check"], fc / "check");
  if (f["joint_margin_deg"])
    e.joint_margin = readNonNegative(f["joint_margin_deg"], fc / "joint_margin_deg") * kDeg;
  if (f["speed_margin"]) e.speed_margin = readPositive(f["speed_margin"], fc / "speed_margin");
  if (e.speed_margin > 1.0) (fc / "speed_margin").fail(f["speed_margin"], "above 1");
  if (f["singular_min"]) e.singular_min = readNonNegative(f["singular_min"], fc / "singular_min");
  if (f["reach_margin"]) e.reach_margin = readNonNegative(f["reach_margin"], fc / "reach_margin");
  if (f["tolerance"]) e.plan_tolerance = readPositive(f["tolerance"], fc / "tolerance");
}

EeTrackingSpec readEe(const YAML::Node& n, const YamlCtx& c, const Scenario& s,
                      const MocapStreamSpec& mocap) {
  const YAML::Node m = n.IsNull() ? YAML::Node(YAML::NodeType::Map) : n;
  checkMap(m, c, kEeKeys, {"line"});
  EeTrackingSpec e;
  e.line = YamlCtx::line(n);
  const Testbed& tb = s.testbed;
  requirePlanar(s, n, c, "the end-effector loop");
  for (int i = tb.numJoints() - 1; i >= 0 && e.link < 0; --i)
    if (tb.links[i].isLeaf()) e.link = i;
  if (m["link"]) {
    e.link = readLink(m["link"], c / "link", tb);
    if (!tb.links[e.link].isLeaf())
      (c / "link")
          .fail(m["link"],
                fmt::format("link '{}' is not a leaf of its arm", tb.links[e.link].name));
  }
  e.links = tb.arms[tb.links[e.link].arm].links;
  if (m["sensor"])
    e.mocap_sensor = readChoice(m["sensor"], c / "sensor", {"mocap", "telemetry"}) == "mocap";
  const YAML::Node at = m["sensor"] ? m["sensor"] : n;
  if (e.mocap_sensor && !mocap.tracks(e.link))
    (c / "sensor")
        .fail(at, fmt::format("the end-effector loop reads the motion capture of end effector "
                              "'{}', but {} (add it to control.mocap.markers, or use sensor: "
                              "telemetry)",
                              tb.links[e.link].name,
                              mocap.fitted ? "control.mocap.markers does not track it"
                                           : "no motion-capture stream is fitted"));
  // Both sensors need the base pose: the Jacobian depends on the base yaw.
  requireBaseMarker(mocap, at, c / "sensor", "the end-effector loop");
  readLine(m["line"], c / "line", e);
  if (m["gain"]) e.gain = readPositive(m["gain"], c / "gain");
  if (m["settle"]) e.settle = readNonNegative(m["settle"], c / "settle");
  if (m["max_speed_deg_s"])
    e.max_speed = readPositive(m["max_speed_deg_s"], c / "max_speed_deg_s") * kDeg;
  if (m["abort_error"]) e.abort_error = readPositive(m["abort_error"], c / "abort_error");
  e.line_line = YamlCtx::line(m["line"]);
  readEeLaw(m, c, s, e);
  readEeFeasibility(m, c, e);
  if (e.check) {
    const EePlan p = planEeLine(e, s);
    if (!p.feasible()) throw InputError(c.file, e.line_line, c.path + ".line", p.reason);
  }
  return e;
}

// Links that a loop commands take no other command: not the file's, not two loops'.
void checkOwnership(const ControlSpec& spec, const YAML::Node& n, const YamlCtx& c,
                    const Scenario& s) {
  std::vector<int> ee = spec.end_effector ? spec.end_effector->links : std::vector<int>{};
  if (spec.joint_tracking)
    for (int l : spec.joint_tracking->links)
      if (std::find(ee.begin(), ee.end(), l) != ee.end())
        (c / "joint_tracking" / "links")
            .fail(n["joint_tracking"],
                  fmt::format("link '{}' is commanded by the end-effector loop",
                              s.testbed.links[l].name));
  for (const ScenarioCommand& cmd : s.commands)
    for (int l : cmd.links)
      if (std::find(ee.begin(), ee.end(), l) != ee.end())
        throw InputError(s.file, cmd.line, "commands",
                         fmt::format("link '{}' is commanded by the end-effector loop "
                                     "(control.end_effector, line {}): remove this command",
                                     s.testbed.links[l].name, spec.end_effector->line));
  // Joint tracking follows the plan's motions (its velocity segments); a target is a position
  // loop of the ground station's own, which the tracking loop would override unseen.
  if (!spec.joint_tracking) return;
  const std::vector<int>& jt = spec.joint_tracking->links;
  for (const ScenarioCommand& cmd : s.commands)
    if (cmd.type == "target")
      for (int l : cmd.links)
        if (std::find(jt.begin(), jt.end(), l) != jt.end())
          throw InputError(s.file, cmd.line, "commands",
                           fmt::format("link '{}' is tracked by control.joint_tracking (line {}), "
                                       "which follows the plan's motions: a target command on "
                                       "it would be overridden; use a move, or leave the link "
                                       "out of joint_tracking.links",
                                       s.testbed.links[l].name, spec.joint_tracking->line));
}

SectionOutput parseSection(const YAML::Node& n, const YamlCtx& ctx, const SectionInput& in) {
  auto spec = std::make_shared<ControlSpec>(parseControlSpec(n, ctx, in.draft));
  SectionOutput out;
  if (const auto& e = spec->end_effector) {
    ScenarioCommand c;
    c.type = "ee_line";
    c.links = e->links;
    c.t0 = e->start;
    c.t1 = e->start + e->duration;
    c.line = e->line;
    out.commands.push_back(c);
    out.min_duration = e->start + e->duration;
    out.min_duration_why =
        fmt::format("ends before the end-effector line does ({} s)", e->start + e->duration);
    out.default_duration = e->start + e->duration + e->settle;
  }
  out.data = std::move(spec);
  return out;
}

}  // namespace

bool MocapStreamSpec::tracks(int leaf_link) const {
  return fitted && std::find(ee_links.begin(), ee_links.end(), leaf_link) != ee_links.end();
}

ControlSpec parseControlSpec(const YAML::Node& n, const YamlCtx& ctx, const Scenario& draft) {
  if (!n.IsMap())
    ctx.fail(n, "expected a map (mocap, station_keeping, joint_tracking, end_effector)");
  checkMap(n, ctx, kKeys);
  ControlSpec spec;
  spec.file = ctx.file;
  spec.line = YamlCtx::line(n);
  if (n["mocap"]) spec.mocap = readMocap(n["mocap"], ctx / "mocap", draft);
  if (n["station_keeping"])
    spec.station_keeping =
        readStationKeeping(n["station_keeping"], ctx / "station_keeping", draft, spec.mocap);
  if (n["joint_tracking"])
    spec.joint_tracking = readJointTracking(n["joint_tracking"], ctx / "joint_tracking", draft);
  if (n["end_effector"])
    spec.end_effector = readEe(n["end_effector"], ctx / "end_effector", draft, spec.mocap);
  if (!spec.station_keeping && !spec.joint_tracking && !spec.end_effector)
    ctx.fail(n, "no controller configured (station_keeping, joint_tracking, end_effector)");
  checkOwnership(spec, n, ctx, draft);
  return spec;
}

SectionSpec section() { return {"control", {}, "", &parseSection}; }

const ControlSpec* controlOf(const Scenario& s) { return s.section<ControlSpec>("control"); }

std::vector<char> loopLinks(const ControlSpec& spec, int n) {
  std::vector<char> owned(static_cast<std::size_t>(n), 0);
  if (spec.joint_tracking)
    for (int l : spec.joint_tracking->links) owned[static_cast<std::size_t>(l)] = 1;
  if (spec.end_effector)
    for (int l : spec.end_effector->links) owned[static_cast<std::size_t>(l)] = 1;
  return owned;
}

}  // namespace fssim::control
