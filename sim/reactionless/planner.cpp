// The reactionless planner: request checks, the geometric path (planner_path.cpp), its timing
// with a cosine profile, and the 10 Hz ticks corrected to bring the base back to its start.
// Method: docs/REACTIONLESS.md.
#include "fssim/reactionless/planner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "reactionless/planner_path.hpp"

namespace fssim::reactionless {

namespace {

using detail::kDeg;
using detail::Path;
using detail::refuse;
using detail::withinLimits;
using detail::wrapAngle;

// Cosine time profile of the path parameter: sigma in [0, 1] -> fraction of the path, with
// zero speed and acceleration at both ends (peak speed 2, peak acceleration 2 pi).
double cosineFraction(double sigma) { return sigma - std::sin(2.0 * M_PI * sigma) / (2.0 * M_PI); }

// The end effector, the start configuration and the redundancy left after the 3 planar
// momentum constraints against the task. Returns false with `plan` refused.
bool checkRequest(const dyn::Model& m, const Eigen::VectorXd& q0, const Goal& goal, double lim,
                  Plan& plan) {
  const int n = m.n;
  if (plan.ee_link < 0 || plan.ee_link >= n)
    return refuse(plan, Refusal::BadInput, "no end-effector link");
  if (q0.size() != n) return refuse(plan, Refusal::BadInput, "start configuration size mismatch");
  int worst = 0;
  if (!withinLimits(q0, lim, &worst))
    return refuse(
        plan, Refusal::BadInput,
        fmt::format("start joint {} ({:.2f} deg) is outside the planning limit of "
                    "+-{:.1f} deg",
                    m.links[static_cast<std::size_t>(worst)].name, q0[worst] / kDeg, lim / kDeg));
  const int r = n - 3;
  if (r < 1)
    return refuse(plan, Refusal::OrientationNotAllowed,
                  fmt::format("{} joints leave no reaction null space (3 momentum constraints: "
                              "P_x, P_y, L_z)",
                              n));
  if (goal.theta && r < 3)
    return refuse(plan, Refusal::OrientationNotAllowed,
                  fmt::format("an orientation goal needs n - 3 >= 3 free joint rates; {} joints "
                              "minus 3 momentum constraints leave {}: the orientation follows "
                              "from the position along the reactionless path",
                              n, r));
  if (goal.travel && (r != 1 || goal.theta))
    return refuse(plan, Refusal::BadInput,
                  fmt::format("a travel goal follows the single reactionless curve of a 1-D "
                              "reaction null space (4 joints, no orientation); this testbed has "
                              "{} joints",
                              n));
  return true;
}

// Timing of the geometric path: cosine profile in joint-space arc length s, within the speed
// and acceleration limits, cut into K ticks.
struct Timing {
  std::vector<double> s;  // arc length at each knot [rad]
  int K = 0;              // ticks
};

// Returns false with `plan` refused (TooShort) when the asked duration breaks the limits.
bool timePath(const Path& path, const PlannerOptions& opt, Timing& tm, Plan& plan) {
  const std::size_t J = path.q.size();
  tm.s.assign(J, 0.0);
  double c = 0.0;  // max |dq_i / ds|
  for (std::size_t j = 1; j < J; ++j) {
    const Eigen::VectorXd d = path.q[j] - path.q[j - 1];
    const double len = d.norm();
    tm.s[j] = tm.s[j - 1] + len;
    if (len > 0) c = std::max(c, d.lpNorm<Eigen::Infinity>() / len);
  }
  const double L = tm.s.back();
  const double T_req = std::max(
      {2.0 * L * c / opt.max_speed, std::sqrt(2.0 * M_PI * L * c / opt.max_accel), opt.tick});
  double T = T_req;
  if (opt.duration > 0) {
    if (opt.duration < T_req - 1e-9)
      return refuse(plan, Refusal::TooShort,
                    fmt::format("duration {:.3f} s is too short: the path needs at least {:.3f} "
                                "s at {} rad/s and {} rad/s^2",
                                opt.duration, T_req, opt.max_speed, opt.max_accel));
    T = opt.duration;
  }
  tm.K = static_cast<int>(std::ceil(T / opt.tick - 1e-9));
  return true;
}

// Knots at t_k on the timed path, each corrected so that the straight segment to it brings the
// base back to b0.
void tickPath(PlanarMotion& pm, const Planar& b0, const Path& path, const Timing& tm, Plan& plan) {
  const int K = tm.K;
  const double L = tm.s.back();
  plan.q.resize(pm.n(), K + 1);
  plan.q.col(0) = path.q.front();
  Planar bk = b0;
  std::size_t seg = 1;
  for (int k = 1; k <= K; ++k) {
    const double sk = L * cosineFraction(static_cast<double>(k) / K);
    while (seg + 1 < tm.s.size() && tm.s[seg] < sk) ++seg;
    Eigen::VectorXd q_ref = path.q.back();
    if (path.q.size() > 1) {
      const double len = tm.s[seg] - tm.s[seg - 1];
      const double f = len > 0 ? std::clamp((sk - tm.s[seg - 1]) / len, 0.0, 1.0) : 1.0;
      q_ref = path.q[seg - 1] + f * (path.q[seg] - path.q[seg - 1]);
    }
    const Eigen::VectorXd qa = plan.q.col(k - 1);
    const Eigen::VectorXd qk = detail::correctKnot(pm, bk, qa, q_ref, b0);
    bk = pm.baseAfterSegment(bk, qa, qk);
    plan.q.col(k) = qk;
  }
}

// Fills the tick-level fields of `plan` from its knots q (n x (K+1)).
void finishPlan(PlanarMotion& pm, const Planar& b0, Plan& plan) {
  const int K = static_cast<int>(plan.q.cols()) - 1;
  plan.duration = K * plan.tick;
  plan.qdot = (plan.q.rightCols(K) - plan.q.leftCols(K)) / plan.tick;
  plan.max_joint_speed = K > 0 ? plan.qdot.cwiseAbs().maxCoeff() : 0.0;
  const Eigen::MatrixXd b = predictBase(pm, b0, plan.q);
  plan.predicted_base_shift = 0.0;
  plan.predicted_base_rotation = 0.0;
  plan.ee_travel = 0.0;
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int k = 0; k <= K; ++k) {
    plan.predicted_base_shift =
        std::max(plan.predicted_base_shift, (b.col(k).head<2>() - b0.head<2>()).norm());
    plan.predicted_base_rotation =
        std::max(plan.predicted_base_rotation, std::abs(wrapAngle(b(2, k) - b0[2])));
    pm.at(b.col(k), plan.q.col(k));
    const Eigen::Vector3d x = pm.eePose(plan.ee_link);
    if (k == 0) plan.ee_start = x;
    if (k > 0) plan.ee_travel += (x.head<2>() - prev.head<2>()).norm();
    prev = x;
  }
  plan.ee_end = prev;
}

// End errors against the goal, and the firmware limit at every tick. Returns false with `plan`
// refused (JointLimit).
bool checkResult(const dyn::Model& m, const Goal& goal, const PlannerOptions& opt, Plan& plan) {
  plan.ee_error = (plan.ee_end.head<2>() - plan.ee_goal.head<2>()).norm();
  if (goal.theta) {
    plan.ee_angle_error = std::abs(wrapAngle(plan.ee_end[2] - *goal.theta));
  } else {
    plan.ee_goal[2] = plan.ee_end[2];
  }
  int worst = 0;
  for (int k = 0; k < plan.q.cols(); ++k) {
    if (!withinLimits(plan.q.col(k), opt.joint_limit, &worst))
      return refuse(
          plan, Refusal::JointLimit,
          fmt::format("tick {} would take joint {} to {:.2f} deg", k,
                      m.links[static_cast<std::size_t>(worst)].name, plan.q(worst, k) / kDeg));
  }
  return true;
}

}  // namespace

Plan planReactionless(const dyn::Model& m, const Planar& b0, const Eigen::VectorXd& q0,
                      const Goal& goal, const PlannerOptions& opt) {
  Plan plan;
  plan.tick = opt.tick;
  plan.ee_link = goal.ee_link >= 0 ? goal.ee_link : defaultEeLink(m);
  const double lim = opt.joint_limit - opt.limit_margin;
  if (!checkRequest(m, q0, goal, lim, plan)) return plan;

  PlanarMotion pm(m);
  pm.at(b0, q0);
  const detail::Search search{
      m, goal, opt, b0, q0, pm.eePose(plan.ee_link), plan.ee_link, lim, goal.theta ? 3 : 2};
  plan.ee_goal << goal.position, goal.theta ? *goal.theta : 0.0;

  // 1. Geometric path in the reaction null space: steering with enough redundancy, else the
  // single reactionless curve.
  Path path;
  const bool found = m.n - 3 >= search.task ? detail::steerPath(pm, search, path, plan)
                                            : detail::tracePath(pm, search, path, plan);
  if (!found) return plan;
  plan.path_steps = static_cast<int>(path.q.size()) - 1;

  // 2. Timing, 3. ticks, then the tick-level figures and the checks of the result.
  Timing tm;
  if (!timePath(path, opt, tm, plan)) return plan;
  tickPath(pm, b0, path, tm, plan);
  finishPlan(pm, b0, plan);
  if (!checkResult(m, goal, opt, plan)) return plan;
  plan.feasible = true;
  return plan;
}

Plan planNaive(const dyn::Model& m, const Planar& b0, const Eigen::VectorXd& q0,
               const Eigen::VectorXd& q_end, int ee_link, int ticks, double tick) {
  Plan plan;
  plan.tick = tick;
  plan.ee_link = ee_link >= 0 ? ee_link : defaultEeLink(m);
  const int K = std::max(ticks, 1);
  plan.q.resize(m.n, K + 1);
  for (int k = 0; k <= K; ++k)
    plan.q.col(k) = q0 + cosineFraction(static_cast<double>(k) / K) * (q_end - q0);
  PlanarMotion pm(m);
  finishPlan(pm, b0, plan);
  plan.ee_goal = plan.ee_end;
  plan.feasible = true;
  return plan;
}

}  // namespace fssim::reactionless
