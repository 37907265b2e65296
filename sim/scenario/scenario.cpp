#include "fssim/scenario/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "fssim/devices/device_set.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Slack on times compared with each other (segment overlap, whole numbers of steps) [s].
constexpr double kTimeTol = 1e-9;
// Relative slack on "a whole number of timesteps".
constexpr double kStepRatioTol = 1e-6;

const std::vector<std::string> kTopKeys = {"name",       "description",    "testbed",  "bearing",
                                           "integrator", "timestep",       "duration", "seed",
                                           "devices",    "ground_station", "initial",  "commands",
                                           "captures",   "outputs",        "render"};
const std::vector<std::string> kCommandTypes = {"step", "ramp", "sequence", "move", "target"};

// ---- Small readers ---------------------------------------------------------------------------

// A quantity given either in SI under `key` or in degrees under `key + deg_suffix`; exactly one
// may appear. Returns nullopt when neither is present.
std::optional<double> readEither(const YAML::Node& m, const YamlCtx& ctx, const std::string& key,
                                 const std::string& deg_key) {
  const YAML::Node si = m[key];
  const YAML::Node deg = m[deg_key];
  if (si && deg)
    (ctx / deg_key).fail(deg, fmt::format("give either '{}' or '{}', not both", key, deg_key));
  if (si) return readDouble(si, ctx / key);
  if (deg) return readDouble(deg, ctx / deg_key) * kDeg;
  return std::nullopt;
}

double requireEither(const YAML::Node& m, const YamlCtx& ctx, const std::string& key,
                     const std::string& deg_key) {
  const auto v = readEither(m, ctx, key, deg_key);
  if (!v) ctx.fail(m, fmt::format("missing required key '{}' (or '{}')", deg_key, key));
  return *v;
}

// The node given under `key` or `deg_key`, and the scale that turns it into SI.
std::pair<YAML::Node, double> eitherNode(const YAML::Node& m, const YamlCtx& ctx,
                                         const std::string& key, const std::string& deg_key) {
  const YAML::Node si = m[key];
  const YAML::Node deg = m[deg_key];
  if (si && deg)
    (ctx / deg_key).fail(deg, fmt::format("give either '{}' or '{}', not both", key, deg_key));
  if (si) return {si, 1.0};
  if (deg) return {deg, kDeg};
  return {YAML::Node(), 0.0};
}

std::string fmtDeg(double rad) { return fmt::format("{:.6g} deg", rad / kDeg); }

// Message part of an InputError (what() without "file:line: key 'k': ").
std::string bareMessage(const InputError& e) {
  std::string prefix = fmt::format("{}:{}: ", e.file(), e.line());
  if (!e.key().empty()) prefix += fmt::format("key '{}': ", e.key());
  const std::string w = e.what();
  return w.rfind(prefix, 0) == 0 ? w.substr(prefix.size()) : w;
}

// ---- Testbed with inline overrides ----------------------------------------------------------

// Maps merge key by key; anything else replaces what the file had.
void mergeInto(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string k = kv.first.as<std::string>();
    if (base[k] && base[k].IsMap() && kv.second.IsMap()) {
      mergeInto(base[k], kv.second);
    } else {
      base[k] = YAML::Clone(kv.second);
    }
  }
}

// Splits "arms[0].links[2].mass" into keys and indices.
std::vector<std::string> splitKeyPath(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// The override node responsible for the testbed key path `path`, if the scenario set it.
std::optional<YAML::Node> overrideAt(const YAML::Node& overrides, const std::string& path) {
  YAML::Node n;
  n.reset(overrides);  // the scenario's own nodes, which carry its line numbers
  const std::vector<std::string> keys = splitKeyPath(path);
  if (keys.empty()) return std::nullopt;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!n.IsMap()) return n;  // a replaced scalar or list holds the offending value
    const YAML::Node next = n[keys[i]];
    if (!next) return std::nullopt;
    n.reset(next);  // rebind (operator= would overwrite the node's content)
  }
  return n;
}

struct ResolvedTestbed {
  Testbed tb;
  std::string file;
};

std::filesystem::path resolveFile(const std::string& name, const std::filesystem::path& scenario,
                                  const YAML::Node& at, const YamlCtx& ctx) {
  const std::filesystem::path p(name);
  std::vector<std::filesystem::path> tried;
  if (p.is_absolute()) {
    tried.push_back(p);
  } else {
    tried.push_back(scenario.parent_path() / p);
    tried.push_back(std::filesystem::path(FSSIM_SOURCE_DIR) / p);
  }
  for (const auto& t : tried)
    if (std::filesystem::is_regular_file(t)) return t.lexically_normal();
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.lexically_normal().string();
  ctx.fail(at, fmt::format("testbed file '{}' not found (looked for {})", name, list));
}

ResolvedTestbed readTestbed(const YAML::Node& n, const YamlCtx& ctx,
                            const std::filesystem::path& scenario) {
  YAML::Node file_node;
  file_node.reset(n);
  YAML::Node overrides;
  if (n.IsMap()) {
    checkMap(n, ctx, {"file", "overrides"}, {"file"});
    file_node.reset(n["file"]);  // rebind, not assign: operator= would overwrite `n`
    overrides.reset(n["overrides"]);
    if (overrides && !overrides.IsMap())
      (ctx / "overrides").fail(overrides, "expected a map of testbed keys");
  }
  const YamlCtx fctx = n.IsMap() ? ctx / "file" : ctx;
  const std::filesystem::path path =
      resolveFile(readString(file_node, fctx), scenario, file_node, fctx);
  YAML::Node doc = YAML::Clone(loadYamlFile(path.string()));
  if (!doc.IsMap()) throw InputError(path.string(), 1, "", "a testbed file must be a map of keys");
  if (overrides) mergeInto(doc, overrides);
  try {
    return {parseTestbed(doc, path.string()), path.string()};
  } catch (const InputError& e) {
    if (overrides) {
      if (auto at = overrideAt(overrides, e.key())) {
        throw InputError(ctx.file, YamlCtx::line(*at), (ctx / "overrides" / e.key()).path,
                         bareMessage(e));
      }
    }
    throw;
  }
}

// ---- Commands ----------------------------------------------------------------------------------

// Everything planned so far for one link: open-loop segments and targets, in list order.
struct LinkItem {
  double t0, t1;
  bool open_end = false;  ///< target without an end: held until the link's next command
  int command;
  bool target = false;
  double q_target = 0.0;
  VelocitySegment seg;
  PositionTarget tgt;
};

class CommandReader {
 public:
  CommandReader(const Testbed& tb, const Eigen::VectorXd& q0, double duration)
      : tb_(tb), q0_(q0), duration_(duration), items_(tb.links.size()) {}

  void read(const YAML::Node& list, const YamlCtx& ctx) {
    if (!list.IsSequence()) ctx.fail(list, "expected a list of commands");
    for (std::size_t i = 0; i < list.size(); ++i) readOne(list[i], ctx[i]);
    closeOpenTargets();
    checkOverlaps(list, ctx);
  }

  std::vector<ScenarioCommand> commands;
  std::vector<CaptureRequest> rest_captures;

  CommandPlan plan() const {
    std::vector<VelocitySegment> segs;
    std::vector<PositionTarget> tgts;
    for (std::size_t i = 0; i < items_.size(); ++i) {
      for (const LinkItem& it : items_[i]) {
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

 private:
  int readLink(const YAML::Node& n, const YamlCtx& ctx) {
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
  double readStart(const YAML::Node& n, const YamlCtx& ctx) {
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
  std::optional<double> readEnd(const YAML::Node& n, const YamlCtx& ctx, double t0) {
    if (n["end"] && n["duration"])
      (ctx / "duration").fail(n["duration"], "give either 'end' or 'duration', not both");
    if (n["end"]) {
      const double t1 = readDouble(n["end"], ctx / "end");
      if (t1 < 0)
        (ctx / "end").fail(n["end"], fmt::format("time must not be negative, got {}", t1));
      if (!(t1 > t0))
        (ctx / "end").fail(n["end"], fmt::format("end {} s is not after the start {} s", t1, t0));
      return t1;
    }
    if (n["duration"]) return t0 + readPositive(n["duration"], ctx / "duration");
    return std::nullopt;
  }

  // Where `link` is planned to be at time t from the items listed so far [rad].
  double plannedPosition(int link, double t) const {
    std::vector<const LinkItem*> its;
    for (const auto& it : items_[link])
      if (it.t0 < t + kTimeTol) its.push_back(&it);
    std::stable_sort(its.begin(), its.end(),
                     [](const LinkItem* a, const LinkItem* b) { return a->t0 < b->t0; });
    double q = q0_[link];
    for (const LinkItem* it : its) q = it->target ? it->q_target : q + it->seg.displacement(t);
    return q;
  }

  void checkReach(int link, double q, const YAML::Node& at, const YamlCtx& ctx) const {
    const Link& L = tb_.links[link];
    const double fw = L.servo.joint_limit;
    const double lo = std::max(L.lower, -fw), hi = std::min(L.upper, fw);
    if (q < lo - kTimeTol || q > hi + kTimeTol)
      ctx.fail(at, fmt::format("link {} would go to {}, outside its reach [{}, {}] (mechanical "
                               "travel and firmware joint limit)",
                               L.name, fmtDeg(q), fmtDeg(lo), fmtDeg(hi)));
  }

  void addSegment(int link, VelocitySegment s, int cmd) {
    s.link = link;
    s.command = cmd;
    LinkItem it{s.t0, s.t1, false, cmd, false, 0.0, s, {}};
    items_[link].push_back(it);
  }

  void finishCommand(ScenarioCommand c, const YAML::Node& n, const YamlCtx& ctx, bool open) {
    if (!open && c.t1 > duration_ + kTimeTol)
      ctx.fail(n, fmt::format("command ends at {} s, after the scenario's duration {} s", c.t1,
                              duration_));
    if (c.t0 > duration_ + kTimeTol)
      ctx.fail(n, fmt::format("command starts at {} s, after the scenario's duration {} s", c.t0,
                              duration_));
    prev_end_ = c.t1;
    prev_open_ = open;
    commands.push_back(std::move(c));
  }

  void readOne(const YAML::Node& n, const YamlCtx& ctx) {
    if (!n.IsMap()) ctx.fail(n, "expected a command map with a 'type'");
    if (!n["type"]) ctx.fail(n, "missing required key 'type' (step, ramp, sequence, move, target)");
    const std::string type = readChoice(n["type"], ctx / "type", kCommandTypes);
    const int cmd = static_cast<int>(commands.size());
    ScenarioCommand c;
    c.type = type;
    c.line = YamlCtx::line(n);

    // step and ramp: one velocity segment on one link over [start, end].
    auto singleSegment = [&](std::vector<std::string> keys, VelocityProfile profile,
                             const char* v, const char* v_deg, const char* v_end,
                             const char* v_end_deg) {
      for (const char* k : {"type", "link", "start", "delay", "end", "duration"})
        keys.emplace_back(k);
      checkMap(n, ctx, keys, {"link"});
      const int link = readLink(n["link"], ctx / "link");
      VelocitySegment seg;
      seg.t0 = readStart(n, ctx);
      const auto t1 = readEnd(n, ctx, seg.t0);
      if (!t1) ctx.fail(n, "missing required key 'end' (or 'duration')");
      seg.t1 = *t1;
      seg.profile = profile;
      seg.v = requireEither(n, ctx, v, v_deg);
      if (v_end) seg.v_end = requireEither(n, ctx, v_end, v_end_deg);
      addSegment(link, seg, cmd);
      c.links = {link};
      c.t0 = seg.t0;
      c.t1 = seg.t1;
    };
    if (type == "step") {
      singleSegment({"velocity", "velocity_deg_s"}, VelocityProfile::Constant, "velocity",
                    "velocity_deg_s", nullptr, nullptr);
    } else if (type == "ramp") {
      singleSegment({"from", "from_deg_s", "to", "to_deg_s"}, VelocityProfile::Ramp, "from",
                    "from_deg_s", "to", "to_deg_s");
    } else if (type == "sequence") {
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
          kc.fail(sn,
                  "give 'velocity_deg_s' (constant) or both 'from_deg_s' and 'to_deg_s' (ramp)");
        }
        addSegment(link, s, cmd);
        t = s.t1;
      }
      c.links = {link};
      c.t1 = t;
    } else if (type == "move") {
      readMove(n, ctx, cmd, c);
    } else {
      readTarget(n, ctx, cmd, c);
      return;
    }
    finishCommand(std::move(c), n, ctx, false);
  }

  // Single-joint maneuver: from the planned position to `to`, with a profile and either a peak
  // speed or a duration.
  void readMove(const YAML::Node& n, const YamlCtx& ctx, int cmd, ScenarioCommand& c) {
    checkMap(n, ctx,
             {"type", "link", "start", "delay", "from", "from_deg", "to", "to_deg", "speed",
              "speed_deg_s", "duration", "profile", "accel", "accel_deg_s2", "capture"},
             {"link"});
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
    const std::string profile = n["profile"] ? readChoice(n["profile"], ctx / "profile",
                                                          {"constant", "trapezoid", "cosine"})
                                             : std::string("constant");
    const auto speed = readEither(n, ctx, "speed", "speed_deg_s");
    if (speed && n["duration"])
      (ctx / "duration").fail(n["duration"], "give either a speed or a duration, not both");
    if (!speed && !n["duration"])
      ctx.fail(n, "missing required key 'speed_deg_s' (or 'speed', or 'duration')");
    if (speed && !(*speed > 0))
      (ctx / (n["speed"] ? "speed" : "speed_deg_s"))
          .fail(n["speed"] ? n["speed"] : n["speed_deg_s"], "speed must be positive");
    // Duration of the maneuver when given (0: derived from the speed).
    const double T_given = n["duration"] ? readPositive(n["duration"], ctx / "duration") : 0.0;
    const auto accel = readEither(n, ctx, "accel", "accel_deg_s2");
    if (profile != "trapezoid" && accel)
      (ctx / (n["accel"] ? "accel" : "accel_deg_s2"))
          .fail(n["accel"] ? n["accel"] : n["accel_deg_s2"],
                "only a trapezoid profile takes an accel");
    if (profile == "trapezoid" && !accel)
      ctx.fail(n, "a trapezoid profile needs 'accel_deg_s2' (or 'accel')");
    if (accel && !(*accel > 0))
      (ctx / (n["accel"] ? "accel" : "accel_deg_s2"))
          .fail(n["accel"] ? n["accel"] : n["accel_deg_s2"], "acceleration must be positive");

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
                    fmt::format("{} s is too short to move {} with acceleration {}/s^2 (needs "
                                "at least {} s)",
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
    addSegment(link, s, cmd);
    c.links = {link};
    c.t0 = s.t0;
    c.t1 = s.t1;
    c.q_from = q_from;
    c.q_to = q_to;
    c.capture = n["capture"] ? readBool(n["capture"], ctx / "capture") : false;
    if (c.capture) {
      rest_captures.push_back({CaptureRequest::Trigger::Rest, s.t1,
                               fmt::format("after command {} ({} to {})", cmd + 1,
                                           tb_.links[link].name, fmtDeg(q_to))});
    }
  }

  // Joint-space position targets for one or more links, closed on telemetry.
  void readTarget(const YAML::Node& n, const YamlCtx& ctx, int cmd, ScenarioCommand c) {
    checkMap(n, ctx,
             {"type", "start", "delay", "end", "duration", "position", "position_deg", "gain",
              "max_speed", "max_speed_deg_s"});
    const double t0 = readStart(n, ctx);
    const auto t1 = readEnd(n, ctx, t0);
    auto [pos, scale] = eitherNode(n, ctx, "position", "position_deg");
    const std::string pkey = n["position"] ? "position" : "position_deg";
    if (!pos)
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
      const YamlCtx lc = ctx / pkey / kv.first.as<std::string>();
      const int link = readLink(kv.first, lc);
      g.link = link;
      g.q_target = readDouble(kv.second, lc) * scale;
      checkReach(link, g.q_target, kv.second, lc);
      LinkItem it{t0, g.t1, !t1.has_value(), cmd, true, g.q_target, {}, g};
      items_[link].push_back(it);
      c.links.push_back(link);
    }
    c.t0 = t0;
    c.t1 = g.t1;
    finishCommand(std::move(c), n, ctx, !t1.has_value());
  }

  // An open-ended target holds until the link's next command, or the end of the scenario.
  void closeOpenTargets() {
    for (std::size_t i = 0; i < items_.size(); ++i) {
      for (LinkItem& it : items_[i]) {
        if (!it.open_end) continue;
        double next = duration_;
        for (const LinkItem& o : items_[i])
          if (&o != &it && o.t0 > it.t0 + kTimeTol) next = std::min(next, o.t0);
        it.t1 = next;
        ScenarioCommand& c = commands[it.command];
        c.t1 = std::isfinite(c.t1) ? std::max(c.t1, next) : next;
      }
    }
    for (auto& c : commands)
      if (!std::isfinite(c.t1)) c.t1 = duration_;
  }

  void checkOverlaps(const YAML::Node& list, const YamlCtx& ctx) const {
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
          ctx[later].fail(list[later],
                          fmt::format("overlaps command {} ({}, {} s to {} s) for link {}: one "
                                      "link takes one command at a time",
                                      earlier, ce.type, ce.t0, ce.t1, tb_.links[i].name));
        }
      }
    }
  }

  const Testbed& tb_;
  const Eigen::VectorXd& q0_;
  double duration_;
  std::vector<std::vector<LinkItem>> items_;
  double prev_end_ = 0.0;
  bool prev_open_ = false;
};

// ---- Other sections ----------------------------------------------------------------------------

void readInitial(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb, Scenario& s) {
  checkMap(n, ctx, {"q", "q_deg", "base"});
  auto [qn, scale] = eitherNode(n, ctx, "q", "q_deg");
  if (qn) {
    const YamlCtx qc = ctx / (n["q"] ? "q" : "q_deg");
    if (!qn.IsMap()) qc.fail(qn, "expected a map of link names to joint positions");
    std::vector<std::string> names;
    for (const auto& L : tb.links) names.push_back(L.name);
    for (const auto& kv : qn) {
      const std::string name = kv.first.as<std::string>();
      const int i = tb.linkIndex(name);
      if (i < 0) {
        const std::string hint = closestMatch(name, names);
        throw InputError(
            ctx.file, YamlCtx::line(kv.first), (qc / name).path,
            fmt::format("no link '{}' in testbed '{}'{}", name, tb.name,
                        hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
      }
      const double q = readDouble(kv.second, qc / name) * scale;
      const Link& L = tb.links[i];
      if (q < L.lower || q > L.upper)
        (qc / name).fail(kv.second, fmt::format("{} is outside the joint's travel [{}, {}]",
                                                fmtDeg(q), fmtDeg(L.lower), fmtDeg(L.upper)));
      s.q_initial[i] = q;
    }
  }
  if (const YAML::Node b = n["base"]) {
    const YamlCtx bc = ctx / "base";
    checkMap(b, bc, {"x", "y", "yaw", "yaw_deg"});
    s.base_initial.x() = readDoubleOr(b, "x", bc, 0.0);
    s.base_initial.y() = readDoubleOr(b, "y", bc, 0.0);
    s.base_initial.z() = readEither(b, bc, "yaw", "yaw_deg").value_or(0.0);
    const Eigen::Vector2d half = tb.table_size / 2;
    if (std::abs(s.base_initial.x()) > half.x() || std::abs(s.base_initial.y()) > half.y())
      bc.fail(b, fmt::format("the base starts off the {} m x {} m table", tb.table_size.x(),
                             tb.table_size.y()));
  }
}

void readCaptures(const YAML::Node& n, const YamlCtx& ctx, Scenario& s) {
  checkMap(n, ctx, {"times", "at_rest_after", "rest"});
  const auto readTimes = [&](const char* key, CaptureRequest::Trigger trig) {
    const YAML::Node l = n[key];
    if (!l) return;
    const YamlCtx c = ctx / key;
    if (!l.IsSequence()) c.fail(l, "expected a list of times [s]");
    for (std::size_t i = 0; i < l.size(); ++i) {
      const double t = readDouble(l[i], c[i]);
      if (t < 0) c[i].fail(l[i], fmt::format("time must not be negative, got {}", t));
      if (t > s.duration + kTimeTol)
        c[i].fail(l[i],
                  fmt::format("time {} s is after the scenario's duration {} s", t, s.duration));
      s.captures.push_back({trig, t,
                            trig == CaptureRequest::Trigger::Time
                                ? fmt::format("t={}", t)
                                : fmt::format("at rest after t={}", t)});
    }
  };
  readTimes("times", CaptureRequest::Trigger::Time);
  readTimes("at_rest_after", CaptureRequest::Trigger::Rest);
  if (const YAML::Node r = n["rest"]) {
    const YamlCtx rc = ctx / "rest";
    checkMap(r, rc, {"qvel_tol", "hold", "timeout"});
    if (r["qvel_tol"]) s.rest.qvel_tol = readPositive(r["qvel_tol"], rc / "qvel_tol");
    if (r["hold"]) s.rest.hold = readNonNegative(r["hold"], rc / "hold");
    if (r["timeout"]) s.rest.timeout = readPositive(r["timeout"], rc / "timeout");
  }
}

void readOutputs(const YAML::Node& n, const YamlCtx& ctx, Scenario& s) {
  checkMap(n, ctx, {"dir", "telemetry", "state", "captures", "state_every"});
  if (n["dir"]) s.outputs.dir = readString(n["dir"], ctx / "dir");
  if (n["telemetry"]) s.outputs.telemetry = readBool(n["telemetry"], ctx / "telemetry");
  if (n["state"]) s.outputs.state = readBool(n["state"], ctx / "state");
  if (n["captures"]) s.outputs.captures = readBool(n["captures"], ctx / "captures");
  if (n["state_every"]) {
    s.outputs.state_every = readInt(n["state_every"], ctx / "state_every");
    if (s.outputs.state_every < 1)
      (ctx / "state_every").fail(n["state_every"], "must be a whole number of steps >= 1");
  }
}

// A whole number of `dt` in `span`, else an error at `at`.
long wholeSteps(double span, double dt, const YAML::Node& at, const YamlCtx& ctx,
                const std::string& what) {
  const double r = span / dt;
  const long k = std::lround(r);
  if (k < 1 || std::abs(r - static_cast<double>(k)) > kStepRatioTol * std::max(1.0, r))
    ctx.fail(at,
             fmt::format("{} ({} s) is not a whole number of timesteps ({} s)", what, span, dt));
  return k;
}

}  // namespace

std::filesystem::path defaultScenarioPath() {
  return std::filesystem::path(FSSIM_SOURCE_DIR) / "scenarios" / "default.yaml";
}

Scenario loadScenario(const std::filesystem::path& path) {
  return parseScenario(loadYamlFile(path.string()), path);
}

Scenario parseScenario(const YAML::Node& root, const std::filesystem::path& file) {
  const YamlCtx top{file.string(), ""};
  checkMap(root, top, kTopKeys, {"testbed", "duration"});
  Scenario s;
  s.file = file.string();
  s.name = root["name"] ? readString(root["name"], top / "name") : file.stem().string();
  if (s.name.empty() || s.name.find('/') != std::string::npos)
    (top / "name").fail(root["name"], "a scenario name must be non-empty and contain no '/'");

  ResolvedTestbed rt = readTestbed(root["testbed"], top / "testbed", file);
  s.testbed = std::move(rt.tb);
  s.testbed_file = rt.file;
  const Testbed& tb = s.testbed;

  s.bearing = root["bearing"] ? parseBearingModel(readChoice(root["bearing"], top / "bearing",
                                                             {"ideal", "contact", "free"}))
                              : tb.bearing;
  if (root["integrator"])
    s.integrator = readChoice(root["integrator"], top / "integrator", {"Euler", "RK4", "implicit"});
  s.timestep = root["timestep"] ? readPositive(root["timestep"], top / "timestep") : tb.timestep;
  const YAML::Node dt_at = root["timestep"] ? root["timestep"] : root;
  s.duration = readPositive(root["duration"], top / "duration");
  s.steps = wholeSteps(s.duration, s.timestep, root["duration"], top / "duration", "the duration");
  if (root["seed"]) {
    const YAML::Node sn = root["seed"];
    try {
      s.seed = sn.as<uint64_t>();
    } catch (const YAML::Exception&) {
      (top / "seed")
          .fail(sn, fmt::format("expected a non-negative integer, got '{}'", sn.Scalar()));
    }
  }

  s.devices_ctx = top / "devices";
  if (root["devices"]) s.devices = devices::parseDeviceConfig(root["devices"], s.devices_ctx);

  // Ground station loop: the firmware's rate unless set; a whole number of physics steps.
  s.ground_rate_hz = tb.links.empty() ? 10.0 : tb.links.front().servo.firmware_rate_hz;
  YAML::Node rate_at;
  rate_at.reset(dt_at);
  YamlCtx rate_ctx = top / "timestep";
  if (const YAML::Node g = root["ground_station"]) {
    const YamlCtx gc = top / "ground_station";
    checkMap(g, gc, {"rate_hz"});
    if (g["rate_hz"]) {
      s.ground_rate_hz = readPositive(g["rate_hz"], gc / "rate_hz");
      rate_at.reset(g["rate_hz"]);
      rate_ctx = gc / "rate_hz";
    }
  }
  s.steps_per_tick = wholeSteps(1.0 / s.ground_rate_hz, s.timestep, rate_at, rate_ctx,
                                "the ground-station period");

  s.q_initial = Eigen::VectorXd::Zero(tb.numJoints());
  if (root["initial"]) readInitial(root["initial"], top / "initial", tb, s);

  CommandReader cr(tb, s.q_initial, s.duration);
  if (root["commands"]) cr.read(root["commands"], top / "commands");
  s.commands = cr.commands;
  s.plan = cr.plan();

  if (root["captures"]) readCaptures(root["captures"], top / "captures", s);
  for (const auto& c : cr.rest_captures) s.captures.push_back(c);
  std::stable_sort(s.captures.begin(), s.captures.end(),
                   [](const CaptureRequest& a, const CaptureRequest& b) { return a.t < b.t; });

  s.outputs.dir = std::filesystem::path("out") / s.name;
  if (root["outputs"]) readOutputs(root["outputs"], top / "outputs", s);

  if (root["render"]) {
    s.render = parseRenderRequests(root["render"], top / "render");
    for (std::size_t i = 0; i < s.render.size(); ++i) {
      const RenderRequest& r = s.render[i];
      const YamlCtx rc = (top / "render")[i];
      for (double t : r.times)
        if (t > s.duration + kTimeTol)
          throw InputError(
              s.file, r.line, (rc / "times").path,
              fmt::format("time {} s is after the scenario's duration {} s", t, s.duration));
      if (r.t_end > s.duration + kTimeTol)
        throw InputError(s.file, r.line, (rc / "span").path,
                         fmt::format("the span ends at {} s, after the scenario's duration {} s",
                                     r.t_end, s.duration));
    }
  }

  // The model and the devices must accept this combination: the MJCF generator's checks (e.g.
  // pads on the table for the contact model), the devices' names, the servo-loop timestep bound.
  MjcfOptions mo;
  mo.bearing = s.bearing;
  mo.integrator = s.integrator;
  mo.timestep = s.timestep;
  MjModelPtr m;
  try {
    m = buildMujocoModel(tb, mo);
  } catch (const std::exception& e) {
    const YAML::Node at = root["bearing"] ? root["bearing"] : root["testbed"];
    (top / (root["bearing"] ? "bearing" : "testbed")).fail(at, e.what());
  }
  const devices::DeviceSet dev(tb, m.get(), s.devices, s.seed, s.devices_ctx);
  const std::string why = dev.checkTimestep(s.timestep);
  if (!why.empty()) (top / "timestep").fail(dt_at, why);
  return s;
}

}  // namespace fssim
