#include "fssim/reactionless/maneuver.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario_section.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::reactionless {

namespace {

constexpr double kDeg = M_PI / 180.0;

const std::vector<std::string> kSpecKeys = {"goal",      "end_effector", "start",
                                            "settle",    "duration",     "max_speed",
                                            "max_accel", "naive",        "position_tol"};

}  // namespace

ManeuverSpec parseManeuverSpec(const YAML::Node& n, const YamlCtx& ctx, const Testbed& tb) {
  if (!n.IsMap()) ctx.fail(n, "expected a map (goal, end_effector, start, ...)");
  checkMap(n, ctx, kSpecKeys, {"goal"});
  ManeuverSpec spec;
  spec.line = YamlCtx::line(n);

  // Goal: a position (optionally with an orientation) or a travel along the reactionless curve.
  const YAML::Node g = n["goal"];
  const YamlCtx gc = ctx / "goal";
  if (!g.IsMap()) gc.fail(g, "expected a map: {position: [x, y]} or {travel: metres}");
  checkMap(g, gc, {"position", "travel", "theta", "theta_deg"});
  if (g["position"] && g["travel"]) gc.fail(g, "give either 'position' or 'travel', not both");
  if (!g["position"] && !g["travel"]) gc.fail(g, "missing 'position' (or 'travel')");
  if (g["position"]) {
    const Eigen::VectorXd p = readVector(g["position"], gc / "position", 2);
    spec.goal.position = p.head<2>();
  } else {
    spec.goal.travel = readDouble(g["travel"], gc / "travel");
    if (*spec.goal.travel == 0.0) (gc / "travel").fail(g["travel"], "travel must not be zero");
  }
  if (g["theta"] && g["theta_deg"])
    (gc / "theta_deg").fail(g["theta_deg"], "give either 'theta' or 'theta_deg', not both");
  if (g["theta"]) spec.goal.theta = readDouble(g["theta"], gc / "theta");
  if (g["theta_deg"]) spec.goal.theta = readDouble(g["theta_deg"], gc / "theta_deg") * kDeg;
  if (spec.goal.theta && spec.goal.travel)
    (gc / "theta").fail(g, "an orientation goal needs a position goal");

  if (const YAML::Node e = n["end_effector"]) {
    const std::string name = readString(e, ctx / "end_effector");
    const int i = tb.linkIndex(name);
    if (i < 0) {
      std::vector<std::string> names;
      for (const auto& L : tb.links) names.push_back(L.name);
      const std::string hint = closestMatch(name, names);
      (ctx / "end_effector")
          .fail(e, fmt::format("no link '{}' in testbed '{}'{}", name, tb.name,
                               hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
    if (!tb.links[i].isLeaf())
      (ctx / "end_effector").fail(e, fmt::format("link '{}' is not a leaf of its arm", name));
    spec.goal.ee_link = i;
  }
  if (n["start"]) spec.start = readNonNegative(n["start"], ctx / "start");
  if (n["settle"]) spec.settle = readNonNegative(n["settle"], ctx / "settle");
  if (n["duration"]) spec.planner.duration = readNonNegative(n["duration"], ctx / "duration");
  if (n["max_speed"]) spec.planner.max_speed = readPositive(n["max_speed"], ctx / "max_speed");
  if (n["max_accel"]) spec.planner.max_accel = readPositive(n["max_accel"], ctx / "max_accel");
  if (n["position_tol"])
    spec.planner.position_tol = readPositive(n["position_tol"], ctx / "position_tol");
  if (n["naive"]) spec.naive = readBool(n["naive"], ctx / "naive");
  // The firmware's joint-limit rule: the tightest over the links.
  for (const auto& L : tb.links)
    spec.planner.joint_limit = std::min(spec.planner.joint_limit, L.servo.joint_limit);
  return spec;
}

std::vector<VelocitySegment> tickSegments(const Plan& p, double t_start) {
  std::vector<VelocitySegment> segs;
  segs.reserve(static_cast<std::size_t>(p.qdot.size()));
  for (int i = 0; i < p.qdot.rows(); ++i) {
    for (int k = 0; k < p.qdot.cols(); ++k) {
      VelocitySegment s;
      s.link = i;
      s.t0 = t_start + k * p.tick;
      s.t1 = t_start + (k + 1) * p.tick;
      s.profile = VelocityProfile::Constant;
      s.v = p.qdot(i, k);
      s.command = 0;
      segs.push_back(s);
    }
  }
  return segs;
}

namespace {

// The ground station's one command of a planned move (for messages and the summary).
ScenarioCommand planCommand(int n, const Plan& p, double t_start, int line,
                            const std::string& type) {
  ScenarioCommand c;
  c.type = type;
  for (int i = 0; i < n; ++i) c.links.push_back(i);
  c.t0 = t_start;
  c.t1 = t_start + p.duration;
  c.line = line;
  return c;
}

// The `reactionless:` section: plans the move from the scenario's start state on the planar
// analytic model; the plan becomes the ground station's ticked commands.
SectionOutput parseSection(const YAML::Node& n, const YamlCtx& rc, const SectionInput& in) {
  const Scenario& first = in.draft;
  const Testbed& tb = first.testbed;
  const int rl_line = YamlCtx::line(n);
  auto data = std::make_shared<ManeuverData>();
  ManeuverSpec& spec = data->spec;
  spec = parseManeuverSpec(n, rc, tb);
  spec.line = rl_line;
  spec.planner.tick = 1.0 / first.ground_rate_hz;
  const double tick = spec.planner.tick;
  const double ticks_to_start = spec.start / tick;
  if (std::abs(ticks_to_start - std::round(ticks_to_start)) > 1e-6)
    throw InputError(rc.file, rl_line, (rc / "start").path,
                     fmt::format("start {} s is not a whole number of ground-station ticks ({} s)",
                                 spec.start, tick));
  if (first.bearing != BearingModel::Ideal && first.bearing != BearingModel::Contact)
    throw InputError(rc.file, rl_line, rc.path,
                     "reactionless maneuvers are planned for the planar table (bearing ideal or "
                     "contact), not the free-floating model");

  const dyn::Model model(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  data->plan =
      planReactionless(model, first.base_initial, first.q_initial, spec.goal, spec.planner);
  const Plan& plan = data->plan;
  if (!plan.feasible)
    throw InputError(rc.file, YamlCtx::line(n["goal"] ? n["goal"] : n), (rc / "goal").path,
                     fmt::format("goal refused ({}): {}", toString(plan.refusal), plan.reason));
  if (spec.naive)
    data->naive_plan =
        planNaive(model, first.base_initial, first.q_initial, plan.q.col(plan.q.cols() - 1),
                  plan.ee_link, static_cast<int>(plan.qdot.cols()), tick);

  SectionOutput out;
  out.segments = tickSegments(plan, spec.start);
  out.commands = {planCommand(tb.numJoints(), plan, spec.start, rl_line, "reactionless")};
  out.min_duration = spec.start + plan.duration;
  out.min_duration_why =
      fmt::format("ends before the reactionless move does ({} s)", spec.start + plan.duration);
  // Without a duration in the file: start + move + settle rounded up to whole ticks.
  out.default_duration = std::ceil((spec.start + plan.duration + spec.settle) / tick - 1e-9) * tick;
  out.output_subdir = "reactionless";
  out.data = std::move(data);
  return out;
}

}  // namespace

SectionSpec section() {
  return {"reactionless", {"commands"}, "a reactionless scenario plans every joint", &parseSection};
}

const ManeuverData* maneuverOf(const Scenario& s) {
  return s.section<ManeuverData>("reactionless");
}

ManeuverScenario maneuverScenario(const Scenario& s) {
  const ManeuverData* data = maneuverOf(s);
  if (!data) throw InputError(s.file, 1, "reactionless", "missing required key 'reactionless'");
  ManeuverScenario ms;
  ms.scenario = s;
  ms.spec = data->spec;
  ms.plan = data->plan;
  ms.naive_plan = data->naive_plan;
  if (ms.spec.naive) {
    // The same scenario with the naive move: a new description beside the loaded one.
    const int n = s.testbed.numJoints();
    ms.naive = s;
    ms.naive.name += "_naive";
    ms.naive.plan = CommandPlan(n, tickSegments(ms.naive_plan, ms.spec.start), {});
    ms.naive.commands = {planCommand(n, ms.naive_plan, ms.spec.start, ms.spec.line, "naive")};
    ms.naive.outputs.dir = s.outputs.dir.parent_path() / "naive";
  }
  return ms;
}


MoveMetrics measureRun(const Scenario& s, const StateSamples& st, const Plan& plan) {
  MoveMetrics mm;
  if (st.rows() == 0) return mm;
  const int cx = st.column("base_x"), cy = st.column("base_y"), cyaw = st.column("base_yaw");
  const int n = s.testbed.numJoints();
  std::vector<int> cq(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) cq[i] = st.column("q_" + s.testbed.links[i].name);

  const dyn::Model model(s.testbed, dyn::gravityFor(s.testbed, BearingModel::Ideal));
  dyn::Workspace ws(model);
  Eigen::VectorXd q(n);
  const int link = plan.ee_link;
  const Eigen::Vector3d p_L(model.links[static_cast<std::size_t>(link)].length, 0, 0);
  const double x0 = st.at(0, cx), y0 = st.at(0, cy), yaw0 = st.at(0, cyaw);
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  for (int k = 0; k < st.rows(); ++k) {
    const double x = st.at(k, cx), y = st.at(k, cy), yaw = st.at(k, cyaw);
    const double shift = std::hypot(x - x0, y - y0), rot = std::abs(yaw - yaw0);
    mm.base_shift_max = std::max(mm.base_shift_max, shift);
    mm.base_rotation_max = std::max(mm.base_rotation_max, rot);
    mm.base_shift_end = shift;
    mm.base_rotation_end = rot;
    for (int i = 0; i < n; ++i) q[i] = st.at(k, cq[i]);
    dyn::forwardKinematics(model, dyn::planarPose(x, y, yaw, model.base_com_height), q, ws);
    const Eigen::Vector3d p = dyn::pointPosition(ws, link + 1, p_L);
    if (k > 0) mm.ee_travel += (p.head<2>() - prev).norm();
    prev = p.head<2>();
    const Eigen::Matrix3d& R = ws.body[static_cast<std::size_t>(link + 1)].R_IL;
    mm.ee_end << p.x(), p.y(), std::atan2(R(1, 0), R(0, 0));
  }
  mm.ee_error = (mm.ee_end.head<2>() - plan.ee_goal.head<2>()).norm();
  return mm;
}

namespace {

std::string ratio(double a, double b) {
  return b > 0 ? fmt::format("{:.3g}", a / b) : std::string("inf");
}

nlohmann::json metricsJson(const MoveMetrics& m) {
  return {{"base_shift_max_m", m.base_shift_max},
          {"base_rotation_max_rad", m.base_rotation_max},
          {"base_shift_end_m", m.base_shift_end},
          {"base_rotation_end_rad", m.base_rotation_end},
          {"ee_travel_m", m.ee_travel},
          {"ee_error_m", m.ee_error},
          {"ee_end", {m.ee_end.x(), m.ee_end.y(), m.ee_end.z()}}};
}

}  // namespace

std::string formatManeuverSummary(const ManeuverScenario& ms, const MoveMetrics& rl,
                                  const MoveMetrics* naive) {
  const Plan& p = ms.plan;
  std::string out = fmt::format(
      "reactionless {}: end effector {} from ({:.4f}, {:.4f}) to goal ({:.4f}, {:.4f}) m, "
      "move {:.2f} s -> {:.2f} s ({} ticks, peak {:.3f} rad/s), servo {}\n",
      ms.scenario.name, ms.scenario.testbed.links[static_cast<std::size_t>(p.ee_link)].name,
      p.ee_start.x(), p.ee_start.y(), p.ee_goal.x(), p.ee_goal.y(), ms.spec.start,
      ms.spec.start + p.duration, p.qdot.cols(), p.max_joint_speed,
      ms.scenario.devices.servo == devices::ServoMode::Ideal ? "ideal" : "emulated");
  out += fmt::format("  {:<26}{:>14}{:>14}{:>12}\n", "", "reactionless", "naive", "naive/rl");
  auto row = [&](const char* name, double a, double b) {
    out += naive ? fmt::format("  {:<26}{:>14.4g}{:>14.4g}{:>12}\n", name, a, b, ratio(b, a))
                 : fmt::format("  {:<26}{:>14.4g}\n", name, a);
  };
  row("base shift max [m]", rl.base_shift_max, naive ? naive->base_shift_max : 0);
  row("base rotation max [rad]", rl.base_rotation_max, naive ? naive->base_rotation_max : 0);
  row("base shift end [m]", rl.base_shift_end, naive ? naive->base_shift_end : 0);
  row("base rotation end [rad]", rl.base_rotation_end, naive ? naive->base_rotation_end : 0);
  row("ee travel [m]", rl.ee_travel, naive ? naive->ee_travel : 0);
  row("ee error at end [m]", rl.ee_error, naive ? naive->ee_error : 0);
  row("model: base shift [m]", p.predicted_base_shift,
      naive ? ms.naive_plan.predicted_base_shift : 0);
  row("model: base rotation [rad]", p.predicted_base_rotation,
      naive ? ms.naive_plan.predicted_base_rotation : 0);
  return out;
}

std::string maneuverJson(const ManeuverScenario& ms, const MoveMetrics& rl,
                         const MoveMetrics* naive) {
  const Plan& p = ms.plan;
  nlohmann::json j;
  j["scenario"] = ms.scenario.name;
  j["servo"] = ms.scenario.devices.servo == devices::ServoMode::Ideal ? "ideal" : "emulated";
  j["end_effector"] = ms.scenario.testbed.links[static_cast<std::size_t>(p.ee_link)].name;
  j["plan"] = {{"start_s", ms.spec.start},
               {"duration_s", p.duration},
               {"ticks", p.qdot.cols()},
               {"tick_s", p.tick},
               {"peak_joint_speed_rad_s", p.max_joint_speed},
               {"ee_start", {p.ee_start.x(), p.ee_start.y(), p.ee_start.z()}},
               {"ee_goal", {p.ee_goal.x(), p.ee_goal.y(), p.ee_goal.z()}},
               {"ee_travel_m", p.ee_travel},
               {"predicted_base_shift_m", p.predicted_base_shift},
               {"predicted_base_rotation_rad", p.predicted_base_rotation}};
  std::vector<double> q_end(p.q.col(p.q.cols() - 1).data(),
                            p.q.col(p.q.cols() - 1).data() + p.q.rows());
  j["plan"]["q_end_rad"] = q_end;
  j["reactionless"] = metricsJson(rl);
  if (naive) {
    j["naive"] = metricsJson(*naive);
    j["naive"]["predicted_base_shift_m"] = ms.naive_plan.predicted_base_shift;
    j["naive"]["predicted_base_rotation_rad"] = ms.naive_plan.predicted_base_rotation;
    j["ratio_naive_over_reactionless"] = {
        {"base_shift_max", rl.base_shift_max > 0 ? naive->base_shift_max / rl.base_shift_max : 0},
        {"base_rotation_max",
         rl.base_rotation_max > 0 ? naive->base_rotation_max / rl.base_rotation_max : 0}};
  }
  j["provenance"] = provenanceJson();
  return j.dump(2) + "\n";
}

}  // namespace fssim::reactionless
