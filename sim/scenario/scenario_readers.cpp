#include "scenario/scenario_readers.hpp"

#include <fmt/format.h>

#include "fssim/model/vehicle_layout.hpp"

namespace fssim::scenario_detail {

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

void readInitial(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb, Scenario& s) {
  checkMap(n, ctx, {"q", "q_deg", "base"});
  auto [qn, scale] = eitherNode(n, ctx, "q", "q_deg");
  if (scale != 0.0) {  // a default YAML::Node() counts as defined: test the scale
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
  // The testbed's vehicles against the base and arms where this scenario starts them.
  if (const VehicleLayoutProblem p = vehicleLayoutProblem(tb, s.base_initial, s.q_initial))
    ctx.fail(n, p.what);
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
  checkMap(n, ctx, {"dir", "telemetry", "state", "captures", "state_every", "allow_large_output"});
  if (n["allow_large_output"])
    s.outputs.allow_large = readBool(n["allow_large_output"], ctx / "allow_large_output");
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
  if (!(r <= static_cast<double>(kMaxRunSteps)))  // compared in double: lround cannot overflow
    ctx.fail(at, fmt::format("{} ({} s) is {:.3g} timesteps of {} s, more than the {} a run may "
                             "take",
                             what, span, r, dt, kMaxRunSteps));
  const long k = std::lround(r);
  if (k < 1 || std::abs(r - static_cast<double>(k)) > kStepRatioTol * std::max(1.0, r))
    ctx.fail(at,
             fmt::format("{} ({} s) is not a whole number of timesteps ({} s)", what, span, dt));
  return k;
}

}  // namespace fssim::scenario_detail
