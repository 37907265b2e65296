#include "scenario/command_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "scenario/scenario_readers.hpp"

namespace fssim::scenario_detail {

namespace {

const std::vector<std::string> kCommandTypes = {"step", "ramp", "sequence", "move", "target"};

}  // namespace

CommandReader::CommandReader(const Testbed& tb, const Eigen::VectorXd& q0)
    : tb_(tb), q0_(q0), items_(tb.links.size()) {}

void CommandReader::read(const YAML::Node& list, const YamlCtx& ctx) {
  if (!list.IsSequence()) ctx.fail(list, "expected a list of commands");
  for (std::size_t i = 0; i < list.size(); ++i) readOne(list[i], ctx[i]);
}

void CommandReader::addSection(std::vector<VelocitySegment> segs, std::vector<ScenarioCommand> cmds,
                               const YAML::Node& at, const YamlCtx& ctx) {
  const int base = static_cast<int>(commands.size());
  for (VelocitySegment& s : segs) {
    const int link = s.link;
    addSegment(link, s, base + s.command);
  }
  for (ScenarioCommand& c : cmds) record(std::move(c), at, ctx, false);
}

void CommandReader::finish(double duration) {
  closeOpenTargets(duration);
  checkWithin(duration);
  checkOverlaps();
}

CommandPlan CommandReader::plan() const {
  std::vector<VelocitySegment> segs;
  std::vector<PositionTarget> tgts;
  for (const auto& link_items : items_) {
    for (const LinkItem& it : link_items) {
      if (!it.target) {
        segs.push_back(it.seg);
        continue;
      }
      PositionTarget g = it.tgt;
      g.t1 = it.t1;
      tgts.push_back(g);
    }
  }
  return CommandPlan(static_cast<int>(items_.size()), std::move(segs), std::move(tgts));
}

int CommandReader::readLink(const YAML::Node& n, const YamlCtx& ctx) const {
  const std::string name = readString(n, ctx);
  const int i = tb_.linkIndex(name);
  if (i >= 0) return i;
  std::vector<std::string> names;
  for (const auto& L : tb_.links) names.push_back(L.name);
  const std::string hint = closestMatch(name, names);
  std::string list;
  for (const auto& s : names) list += (list.empty() ? "" : ", ") + s;
  ctx.fail(n, fmt::format("no link '{}' in testbed '{}' (links: {}){}", name, tb_.name, list,
                          hint.empty() ? "" : fmt::format("; did you mean '{}'?", hint)));
}

// Start time: `start` (absolute) or `delay` after the end of the previous command in the list.
double CommandReader::readStart(const YAML::Node& n, const YamlCtx& ctx) const {
  if (n["start"] && n["delay"])
    (ctx / "delay").fail(n["delay"], "give either 'start' or 'delay', not both");
  if (n["start"]) {
    const double t = readDouble(n["start"], ctx / "start");
    if (t < 0)
      (ctx / "start").fail(n["start"], fmt::format("time must not be negative, got {}", t));
    return t;
  }
  const double delay = n["delay"] ? readNonNegative(n["delay"], ctx / "delay") : 0.0;
  if (prev_open_)
    ctx.fail(n, "the previous command is a target without an end: give this one a 'start'");
  return prev_end_ + delay;
}

// End time from `end` (absolute) or `duration`.
std::optional<double> CommandReader::readEnd(const YAML::Node& n, const YamlCtx& ctx,
                                             double t0) const {
  if (n["end"] && n["duration"])
    (ctx / "duration").fail(n["duration"], "give either 'end' or 'duration', not both");
  if (n["end"]) {
    const double t1 = readDouble(n["end"], ctx / "end");
    if (t1 < 0) (ctx / "end").fail(n["end"], fmt::format("time must not be negative, got {}", t1));
    if (!(t1 > t0))
      (ctx / "end").fail(n["end"], fmt::format("end {} s is not after the start {} s", t1, t0));
    return t1;
  }
  if (n["duration"]) return t0 + readPositive(n["duration"], ctx / "duration");
  return std::nullopt;
}

// Where `link` is planned to be at time t from the items listed so far [rad].
double CommandReader::plannedPosition(int link, double t) const {
  std::vector<const LinkItem*> its;
  for (const auto& it : items_[link])
    if (it.t0 < t + kTimeTol) its.push_back(&it);
  std::stable_sort(its.begin(), its.end(),
                   [](const LinkItem* a, const LinkItem* b) { return a->t0 < b->t0; });
  double q = q0_[link];
  for (const LinkItem* it : its) q = it->target ? it->q_target : q + it->seg.displacement(t);
  return q;
}

void CommandReader::checkReach(int link, double q, const YAML::Node& at, const YamlCtx& ctx) const {
  const Link& L = tb_.links[link];
  const double fw = L.servo.joint_limit;
  const double lo = std::max(L.lower, -fw), hi = std::min(L.upper, fw);
  if (q < lo - kTimeTol || q > hi + kTimeTol)
    ctx.fail(at, fmt::format("link {} would go to {}, outside its reach [{}, {}] (mechanical "
                             "travel and firmware joint limit)",
                             L.name, fmtDeg(q), fmtDeg(lo), fmtDeg(hi)));
}

void CommandReader::addSegment(int link, VelocitySegment s, int cmd) {
  s.link = link;
  s.command = cmd;
  items_[link].push_back(LinkItem{s.t0, s.t1, false, cmd, false, 0.0, s, {}});
}

void CommandReader::record(ScenarioCommand c, const YAML::Node& n, const YamlCtx& ctx, bool open) {
  prev_end_ = c.t1;
  prev_open_ = open;
  sites_.push_back(Site{n, ctx, open});
  commands.push_back(std::move(c));
}

void CommandReader::readOne(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsMap()) ctx.fail(n, "expected a command map with a 'type'");
  if (!n["type"]) ctx.fail(n, "missing required key 'type' (step, ramp, sequence, move, target)");
  ScenarioCommand c;
  c.type = readChoice(n["type"], ctx / "type", kCommandTypes);
  c.line = YamlCtx::line(n);
  if (c.type == "step" || c.type == "ramp") {
    readSingleSegment(n, ctx, c, c.type == "ramp");
  } else if (c.type == "sequence") {
    readSequence(n, ctx, c);
  } else if (c.type == "move") {
    readMove(n, ctx, c);
  } else {
    readTarget(n, ctx, std::move(c));
    return;
  }
  record(std::move(c), n, ctx, false);
}

// step and ramp: one velocity segment on one link over [start, end].
void CommandReader::readSingleSegment(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c,
                                      bool ramp) {
  std::vector<std::string> keys =
      ramp ? std::vector<std::string>{"from", "from_deg_s", "to", "to_deg_s"}
           : std::vector<std::string>{"velocity", "velocity_deg_s"};
  for (const char* k : {"type", "link", "start", "delay", "end", "duration"}) keys.emplace_back(k);
  checkMap(n, ctx, keys, {"link"});
  const int link = readLink(n["link"], ctx / "link");
  VelocitySegment seg;
  seg.t0 = readStart(n, ctx);
  const auto t1 = readEnd(n, ctx, seg.t0);
  if (!t1) ctx.fail(n, "missing required key 'end' (or 'duration')");
  seg.t1 = *t1;
  seg.profile = ramp ? VelocityProfile::Ramp : VelocityProfile::Constant;
  if (ramp) {
    seg.v = requireEither(n, ctx, "from", "from_deg_s");
    seg.v_end = requireEither(n, ctx, "to", "to_deg_s");
  } else {
    seg.v = requireEither(n, ctx, "velocity", "velocity_deg_s");
  }
  addSegment(link, seg, static_cast<int>(commands.size()));
  c.links = {link};
  c.t0 = seg.t0;
  c.t1 = seg.t1;
}

void CommandReader::readSequence(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c) {
  checkMap(n, ctx, {"type", "link", "start", "delay", "steps"}, {"link", "steps"});
  const int link = readLink(n["link"], ctx / "link");
  double t = readStart(n, ctx);
  c.t0 = t;
  const YAML::Node steps = n["steps"];
  const YamlCtx sc = ctx / "steps";
  if (!steps.IsSequence() || steps.size() == 0)
    sc.fail(steps,
            "expected a non-empty list of {duration, velocity_deg_s} or "
            "{duration, from_deg_s, to_deg_s}");
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const YAML::Node sn = steps[k];
    const YamlCtx kc = sc[k];
    checkMap(sn, kc,
             {"duration", "velocity", "velocity_deg_s", "from", "from_deg_s", "to", "to_deg_s"},
             {"duration"});
    VelocitySegment s;
    s.t0 = t;
    s.t1 = t + readPositive(sn["duration"], kc / "duration");
    const auto v = readEither(sn, kc, "velocity", "velocity_deg_s");
    const auto from = readEither(sn, kc, "from", "from_deg_s");
    const auto to = readEither(sn, kc, "to", "to_deg_s");
    if (v && (from || to))
      kc.fail(sn, "a step is either a constant velocity or a ramp from/to, not both");
    if (v) {
      s.profile = VelocityProfile::Constant;
      s.v = *v;
    } else if (from && to) {
      s.profile = VelocityProfile::Ramp;
      s.v = *from;
      s.v_end = *to;
    } else {
      kc.fail(sn, "give 'velocity_deg_s' (constant) or both 'from_deg_s' and 'to_deg_s' (ramp)");
    }
    addSegment(link, s, static_cast<int>(commands.size()));
    t = s.t1;
  }
  c.links = {link};
  c.t1 = t;
}

// Single-joint maneuver: from the planned position to `to`, with a profile and either a peak
// speed or a duration.
void CommandReader::readMove(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand& c) {
  checkMap(n, ctx,
           {"type", "link", "start", "delay", "from", "from_deg", "to", "to_deg", "speed",
            "speed_deg_s", "duration", "profile", "accel", "accel_deg_s2", "capture"},
           {"link"});
  const int cmd = static_cast<int>(commands.size());
  const int link = readLink(n["link"], ctx / "link");
  const double t0 = readStart(n, ctx);
  const double q_from = plannedPosition(link, t0);
  if (const auto from = readEither(n, ctx, "from", "from_deg")) {
    const YAML::Node at = n["from"] ? n["from"] : n["from_deg"];
    if (std::abs(*from - q_from) > 1e-9)
      ctx.fail(at, fmt::format("link {} is planned to be at {} when this move starts, not {}",
                               tb_.links[link].name, fmtDeg(q_from), fmtDeg(*from)));
  }
  const double q_to = requireEither(n, ctx, "to", "to_deg");
  checkReach(link, q_to, n["to"] ? n["to"] : n["to_deg"], ctx / (n["to"] ? "to" : "to_deg"));
  const double delta = q_to - q_from;
  if (std::abs(delta) < 1e-12)
    ctx.fail(n, fmt::format("link {} is already planned to be at {}: nothing to move",
                            tb_.links[link].name, fmtDeg(q_to)));
  const VelocitySegment s = moveSegment(n, ctx, t0, delta);
  addSegment(link, s, cmd);
  c.links = {link};
  c.t0 = s.t0;
  c.t1 = s.t1;
  c.q_from = q_from;
  c.q_to = q_to;
  c.capture = n["capture"] ? readBool(n["capture"], ctx / "capture") : false;
  if (c.capture) {
    rest_captures.push_back(
        {CaptureRequest::Trigger::Rest, s.t1,
         fmt::format("after command {} ({} to {})", cmd + 1, tb_.links[link].name, fmtDeg(q_to))});
  }
}

// The velocity segment of a move by `delta` from t0: its profile with a peak speed or a
// duration (and an acceleration for the trapezoid).
VelocitySegment CommandReader::moveSegment(const YAML::Node& n, const YamlCtx& ctx, double t0,
                                           double delta) const {
  const std::string profile =
      n["profile"] ? readChoice(n["profile"], ctx / "profile", {"constant", "trapezoid", "cosine"})
                   : std::string("constant");
  const auto speed = readEither(n, ctx, "speed", "speed_deg_s");
  const char* speed_key = n["speed"] ? "speed" : "speed_deg_s";
  if (speed && n["duration"])
    (ctx / "duration").fail(n["duration"], "give either a speed or a duration, not both");
  if (!speed && !n["duration"])
    ctx.fail(n, "missing required key 'speed_deg_s' (or 'speed', or 'duration')");
  if (speed && !(*speed > 0)) (ctx / speed_key).fail(n[speed_key], "speed must be positive");
  // Duration of the maneuver when given (0: derived from the speed).
  const double T_given = n["duration"] ? readPositive(n["duration"], ctx / "duration") : 0.0;
  const auto accel = readEither(n, ctx, "accel", "accel_deg_s2");
  const char* accel_key = n["accel"] ? "accel" : "accel_deg_s2";
  if (profile != "trapezoid" && accel)
    (ctx / accel_key).fail(n[accel_key], "only a trapezoid profile takes an accel");
  if (profile == "trapezoid" && !accel)
    ctx.fail(n, "a trapezoid profile needs 'accel_deg_s2' (or 'accel')");
  if (accel && !(*accel > 0)) (ctx / accel_key).fail(n[accel_key], "acceleration must be positive");

  const double dist = std::abs(delta);
  const double sgn = delta > 0 ? 1.0 : -1.0;
  VelocitySegment s;
  s.t0 = t0;
  if (profile == "constant") {
    s.profile = VelocityProfile::Constant;
    const double T = T_given > 0 ? T_given : dist / *speed;
    s.t1 = t0 + T;
    s.v = delta / T;
  } else if (profile == "cosine") {
    // Peak speed v over T: distance v T / 2.
    s.profile = VelocityProfile::Cosine;
    const double T = T_given > 0 ? T_given : 2.0 * dist / *speed;
    s.t1 = t0 + T;
    s.v = 2.0 * delta / T;
  } else {
    s.profile = VelocityProfile::Trapezoid;
    const double a = *accel;
    double v = 0.0, T = 0.0;
    if (T_given > 0) {
      // T = d / v + v / a  ->  v^2 - a T v + a d = 0, the smaller root.
      T = T_given;
      const double disc = a * a * T * T - 4.0 * a * dist;
      if (disc < 0)
        (ctx / "duration")
            .fail(n["duration"],
                  fmt::format("{} s is too short to move {} with acceleration "
                              "{}/s^2 (needs at least {} s)",
                              T, fmtDeg(dist), fmtDeg(a), 2.0 * std::sqrt(dist / a)));
      v = 0.5 * (a * T - std::sqrt(disc));
    } else {
      v = std::min(*speed, std::sqrt(dist * a));  // triangular when the cruise is not reached
      T = dist / v + v / a;
    }
    s.t1 = t0 + T;
    s.v = sgn * v;
    s.ramp_time = v / a;
  }
  return s;
}

// Joint-space position targets for one or more links, closed on telemetry.
void CommandReader::readTarget(const YAML::Node& n, const YamlCtx& ctx, ScenarioCommand c) {
  checkMap(n, ctx,
           {"type", "start", "delay", "end", "duration", "position", "position_deg", "gain",
            "max_speed", "max_speed_deg_s"});
  const int cmd = static_cast<int>(commands.size());
  const double t0 = readStart(n, ctx);
  const auto t1 = readEnd(n, ctx, t0);
  auto [pos, scale] = eitherNode(n, ctx, "position", "position_deg");
  const std::string pkey = n["position"] ? "position" : "position_deg";
  if (scale == 0.0)
    ctx.fail(n, "missing required key 'position_deg' (or 'position'): a map link -> angle");
  if (!pos.IsMap() || pos.size() == 0)
    (ctx / pkey).fail(pos, "expected a map of link names to target positions");
  PositionTarget g;
  g.t0 = t0;
  g.t1 = t1.value_or(std::numeric_limits<double>::infinity());
  g.command = cmd;
  g.gain = n["gain"] ? readPositive(n["gain"], ctx / "gain") : 1.0;
  const auto ms = readEither(n, ctx, "max_speed", "max_speed_deg_s");
  g.max_speed = ms ? *ms : 10.0 * kDeg;
  if (!(g.max_speed > 0)) ctx.fail(n, "max_speed must be positive");
  for (const auto& kv : pos) {
    const YamlCtx lc = ctx / pkey / readString(kv.first, ctx / pkey);
    const int link = readLink(kv.first, lc);
    g.link = link;
    g.q_target = readDouble(kv.second, lc) * scale;
    checkReach(link, g.q_target, kv.second, lc);
    items_[link].push_back(LinkItem{t0, g.t1, !t1.has_value(), cmd, true, g.q_target, {}, g});
    c.links.push_back(link);
  }
  c.t0 = t0;
  c.t1 = g.t1;
  record(std::move(c), n, ctx, !t1.has_value());
}

// An open-ended target holds until the link's next command, or the end of the scenario.
void CommandReader::closeOpenTargets(double duration) {
  for (auto& link_items : items_) {
    for (LinkItem& it : link_items) {
      if (!it.open_end) continue;
      double next = duration;
      for (const LinkItem& o : link_items)
        if (&o != &it && o.t0 > it.t0 + kTimeTol) next = std::min(next, o.t0);
      it.t1 = next;
      ScenarioCommand& c = commands[it.command];
      c.t1 = std::isfinite(c.t1) ? std::max(c.t1, next) : next;
    }
  }
  for (auto& c : commands)
    if (!std::isfinite(c.t1)) c.t1 = duration;
}

void CommandReader::checkWithin(double duration) const {
  for (std::size_t k = 0; k < commands.size(); ++k) {
    const ScenarioCommand& c = commands[k];
    const Site& at = sites_[k];
    if (!at.open && c.t1 > duration + kTimeTol)
      at.ctx.fail(at.node, fmt::format("command ends at {} s, after the scenario's duration {} s",
                                       c.t1, duration));
    if (c.t0 > duration + kTimeTol)
      at.ctx.fail(at.node, fmt::format("command starts at {} s, after the scenario's duration {} s",
                                       c.t0, duration));
  }
}

void CommandReader::checkOverlaps() const {
  for (std::size_t i = 0; i < items_.size(); ++i) {
    std::vector<const LinkItem*> its;
    for (const auto& it : items_[i]) its.push_back(&it);
    std::stable_sort(its.begin(), its.end(),
                     [](const LinkItem* a, const LinkItem* b) { return a->t0 < b->t0; });
    for (std::size_t k = 1; k < its.size(); ++k) {
      const LinkItem& a = *its[k - 1];
      const LinkItem& b = *its[k];
      if (a.command == b.command) continue;  // steps of one sequence follow each other
      if (b.t0 < a.t1 - kTimeTol) {
        const int later = std::max(a.command, b.command);
        const int earlier = std::min(a.command, b.command);
        const ScenarioCommand& ce = commands[earlier];
        const Site& at = sites_[later];
        at.ctx.fail(at.node, fmt::format("overlaps command {} ({}, {} s to {} s) for link {}: "
                                         "one link takes one command at a time",
                                         earlier, ce.type, ce.t0, ce.t1, tb_.links[i].name));
      }
    }
  }
}

}  // namespace fssim::scenario_detail
