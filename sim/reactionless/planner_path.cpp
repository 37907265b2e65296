// The geometric path of a reactionless move: reaction-null-space steering (enough redundancy)
// or the trace of the single reactionless curve (1-D null space). Method: docs/REACTIONLESS.md.
#include "reactionless/planner_path.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace fssim::reactionless::detail {

namespace {

// Largest joint change of one steering step [rad] (keeps steps small near turning points of
// the end-effector curve, where the end effector hardly moves along the null space).
constexpr double kMaxJointStep = 0.01;
// Base-pose residual at which the tick correction stops [m, rad].
constexpr double kCorrectionTol = 1e-14;
constexpr int kCorrectionIters = 6;
// Weight of an orientation error against position errors in the steering [m/rad].
constexpr double kAngleWeight = 0.3;
// Damping of the steering's least squares through J N [m/rad].
constexpr double kDamping = 0.02;
// Longest end-effector path traced when searching the reactionless curve [m].
constexpr double kMaxTrace = 4.0;

// Pseudo-inverse solve of a wide full-row-rank system: x = G^T (G G^T)^-1 r.
Eigen::VectorXd minNormSolve(const Eigen::MatrixXd& G, const Eigen::VectorXd& r) {
  const Eigen::MatrixXd GGt = G * G.transpose();
  return G.transpose() * GGt.ldlt().solve(r);
}

// Reaction null space: orthonormal basis of null(A) (n x (n - 3)).
Eigen::MatrixXd nullSpace(const Eigen::MatrixXd& A) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const int n = static_cast<int>(A.cols());
  const int r = std::min<int>(static_cast<int>(A.rows()), n);
  return svd.matrixV().rightCols(n - r);
}

// Task error, with the orientation weighted into metres.
Eigen::VectorXd taskError(const Search& s, const Eigen::Vector3d& x) {
  Eigen::VectorXd e(s.task);
  e.head<2>() = s.goal.position - x.head<2>();
  if (s.goal.theta) e[2] = kAngleWeight * wrapAngle(*s.goal.theta - x[2]);
  return e;
}

bool reached(const Search& s, const Eigen::Vector3d& x) {
  if ((s.goal.position - x.head<2>()).norm() > s.opt.position_tol) return false;
  return !s.goal.theta || std::abs(wrapAngle(*s.goal.theta - x[2])) <= s.opt.angle_tol;
}

// One steering step from q: dq = N (J N)^+ e by damped least squares (well behaved where J N
// loses rank), limited to path_step of end-effector motion and kMaxJointStep per joint.
// Returns false when the achievable motion does not point toward the goal (stall).
bool steeringStep(PlanarMotion& pm, const Search& s, const Eigen::VectorXd& e,
                  Eigen::VectorXd& dq) {
  const Eigen::MatrixXd N = nullSpace(pm.momentumMap());
  Eigen::MatrixXd J = pm.eeJacobian(s.ee_link).topRows(s.task);
  if (s.goal.theta) J.row(2) *= kAngleWeight;
  const Eigen::MatrixXd JN = J * N;
  const Eigen::MatrixXd JJt =
      JN * JN.transpose() + kDamping * kDamping * Eigen::MatrixXd::Identity(s.task, s.task);
  const Eigen::VectorXd v = JN.transpose() * JJt.ldlt().solve(e);
  const Eigen::VectorXd dx = JN * v;
  if (e.dot(dx) <= s.opt.stall_ratio * e.squaredNorm()) return false;
  double alpha = std::min(1.0, s.opt.path_step / dx.norm());
  dq = alpha * (N * v);
  alpha = std::min(1.0, kMaxJointStep / dq.lpNorm<Eigen::Infinity>());
  dq *= alpha;
  return true;
}

// One trace of the reactionless curve from q0 in one sense.
struct Trace {
  Path path;
  double best = 1e300;     // closest approach to a position goal [m]; 0: travel reached
  int best_k = 0;          // the best point lies in segment (best_k - 1, best_k) ...
  double best_frac = 0.0;  // ... at this fraction of it
  double travelled = 0.0;  // end-effector path length so far [m]
  std::string stop;        // why the trace ended early ("" when it got what it wanted)
};

// Unit null-space direction at the state pm was evaluated at, in the sense of the trace:
// initially travel goals by the sign of the end effector's y motion, position goals toward the
// goal first (+) or away from it (-); afterwards continuing the previous step. `ee_rate` gets
// the end-effector speed per unit of it.
Eigen::VectorXd traceDirection(PlanarMotion& pm, const Search& s, double sense,
                               const Eigen::VectorXd& prev_dir, double& ee_rate) {
  Eigen::VectorXd nv = nullSpace(pm.momentumMap()).col(0);
  const Eigen::Vector2d dxn = pm.eeJacobian(s.ee_link).topRows(2) * nv;
  ee_rate = dxn.norm();
  if (prev_dir.size() == 0) {
    const Eigen::Vector2d toward = s.goal.position - s.x0.head<2>();
    const double d = s.goal.travel ? dxn.y() : dxn.dot(toward);
    if (d * sense < 0) nv = -nv;
  } else if (nv.dot(prev_dir) < 0) {
    nv = -nv;
  }
  return nv;
}

// Ends a trace early, saying why (a travel goal was then not reached).
Trace& stopTrace(const Search& s, std::string why, Trace& t) {
  t.stop = std::move(why);
  if (s.goal.travel) t.best = 1e300;
  return t;
}

// Books the end-effector segment a -> xn (knot k of the trace); true when the trace is done.
bool bookSegment(const Search& s, const Eigen::Vector2d& a, const Eigen::Vector3d& xn, int k,
                 Trace& t) {
  const Eigen::Vector2d d = xn.head<2>() - a;
  if (s.goal.travel) {
    // Stop inside the segment that completes the asked path length.
    const double target = std::abs(*s.goal.travel);
    if (t.travelled + d.norm() >= target) {
      t.best_k = k;
      t.best_frac = d.norm() > 0 ? (target - t.travelled) / d.norm() : 1.0;
      t.travelled = target;
      t.best = 0.0;
      return true;
    }
  } else {
    // Closest point of the segment to the goal.
    const double frac = d.squaredNorm() > 0
                            ? std::clamp((s.goal.position - a).dot(d) / d.squaredNorm(), 0.0, 1.0)
                            : 0.0;
    const double dist = (s.goal.position - (a + frac * d)).norm();
    if (dist < t.best) {
      t.best = dist;
      t.best_k = k;
      t.best_frac = frac;
    }
    // Past the goal and moving away: the closest approach of this sense is behind.
    if (t.best < s.opt.position_tol && dist > 4.0 * s.opt.path_step) return true;
  }
  t.travelled += d.norm();
  return false;
}

// Traces the curve from q0 in `sense`, each step corrected to keep the base at b0.
Trace traceCurve(PlanarMotion& pm, const Search& s, double sense) {
  Trace t;
  t.path.q.push_back(s.q0);
  t.path.ee.push_back(s.x0);
  t.best = (s.goal.position - s.x0.head<2>()).norm();
  Eigen::VectorXd qc = s.q0, prev_dir;
  Planar bc = s.b0;
  int worst = 0;
  for (int step = 0; step < s.opt.max_path_steps; ++step) {
    pm.at(bc, qc);
    double ee_rate = 0.0;
    const Eigen::VectorXd nv = traceDirection(pm, s, sense, prev_dir, ee_rate);
    const double ds = std::min(s.opt.path_step / std::max(ee_rate, 1e-12),
                               kMaxJointStep / nv.lpNorm<Eigen::Infinity>());
    const Eigen::VectorXd q_next = correctKnot(pm, bc, qc, qc + ds * nv, s.b0);
    if (!withinLimits(q_next, s.lim, &worst))
      return stopTrace(
          s,
          fmt::format("joint {} reaches +-{:.1f} deg after {:.4f} m",
                      s.m.links[static_cast<std::size_t>(worst)].name, s.lim / kDeg, t.travelled),
          t);
    prev_dir = q_next - qc;
    bc = pm.baseAfterSegment(bc, qc, q_next);
    qc = q_next;
    pm.at(bc, qc);
    const Eigen::Vector3d xn = pm.eePose(s.ee_link);
    const Eigen::Vector2d a = t.path.ee.back().head<2>();
    t.path.q.push_back(qc);
    t.path.ee.push_back(xn);
    if (bookSegment(s, a, xn, static_cast<int>(t.path.q.size()) - 1, t)) return t;
    if (t.travelled > kMaxTrace) return stopTrace(s, fmt::format("traced {:.1f} m", kMaxTrace), t);
  }
  return stopTrace(s, "steps exhausted", t);
}

// The trace that serves the goal: the asked sense for a travel goal; for a position goal the
// sense toward it, or the closer of both. Returns false with `plan` refused when none does.
bool chooseTrace(PlanarMotion& pm, const Search& s, Trace& tr, Plan& plan) {
  std::string why;
  if (s.goal.travel) {
    tr = traceCurve(pm, s, *s.goal.travel >= 0 ? 1.0 : -1.0);
    if (tr.best > 0) {
      plan.ee_closest = tr.travelled;
      return refuse(plan, Refusal::JointLimit,
                    fmt::format("the reactionless curve ends before {:.4f} m of travel: {}",
                                std::abs(*s.goal.travel), tr.stop));
    }
    return true;
  }
  Trace fwd = traceCurve(pm, s, +1.0);
  if (fwd.best <= s.opt.position_tol) {
    tr = std::move(fwd);
    return true;
  }
  Trace bwd = traceCurve(pm, s, -1.0);
  why = fmt::format("toward: {}; away: {}", fwd.stop.empty() ? "passed the goal" : fwd.stop,
                    bwd.stop.empty() ? "passed the goal" : bwd.stop);
  tr = fwd.best <= bwd.best ? std::move(fwd) : std::move(bwd);
  if (tr.best <= s.opt.position_tol) return true;
  plan.ee_closest = tr.best;
  const Eigen::Vector3d xc =
      tr.best_k > 0
          ? Eigen::Vector3d(tr.path.ee[tr.best_k - 1] +
                            tr.best_frac * (tr.path.ee[tr.best_k] - tr.path.ee[tr.best_k - 1]))
          : s.x0;
  return refuse(plan, Refusal::OffCurve,
                fmt::format("the goal is {:.4f} m from the reactionless curve through the start "
                            "configuration (closest point ({:.4f}, {:.4f}) m; {}): with {} joints "
                            "and 3 momentum constraints the base-fixed motions from a "
                            "configuration form a single curve",
                            tr.best, xc.x(), xc.y(), why, s.m.n));
}

}  // namespace

bool refuse(Plan& p, Refusal r, std::string reason) {
  p.feasible = false;
  p.refusal = r;
  p.reason = std::move(reason);
  return false;
}

bool withinLimits(const Eigen::VectorXd& q, double lim, int* worst) {
  int k = 0;
  (q.cwiseAbs()).maxCoeff(&k);
  if (worst) *worst = k;
  return std::abs(q[k]) <= lim;
}

std::string fmtQ(const Eigen::VectorXd& q) {
  std::string s = "[";
  for (int i = 0; i < q.size(); ++i) s += fmt::format("{}{:.1f}", i ? ", " : "", q[i] / kDeg);
  return s + "] deg";
}

Eigen::VectorXd correctKnot(PlanarMotion& pm, const Planar& b_a, const Eigen::VectorXd& q_a,
                            const Eigen::VectorXd& q_ref, const Planar& b_target) {
  Eigen::VectorXd q_b = q_ref;
  for (int it = 0; it < kCorrectionIters; ++it) {
    Planar r = pm.baseAfterSegment(b_a, q_a, q_b) - b_target;
    r[2] = wrapAngle(r[2]);
    if (r.lpNorm<Eigen::Infinity>() < kCorrectionTol) break;
    pm.at(b_a, 0.5 * (q_a + q_b));
    q_b -= minNormSolve(pm.baseRateMap(), r);
  }
  return q_b;
}

bool steerPath(PlanarMotion& pm, const Search& s, Path& path, Plan& plan) {
  path.q.assign(1, s.q0);
  path.ee.assign(1, s.x0);
  Eigen::VectorXd q = s.q0, dq;
  Planar b = s.b0;
  double best = (s.goal.position - s.x0.head<2>()).norm();
  int worst = 0;
  bool done = reached(s, s.x0);
  for (int step = 0; !done && step < s.opt.max_path_steps; ++step) {
    pm.at(b, q);
    const Eigen::VectorXd e = taskError(s, pm.eePose(s.ee_link));
    if (!steeringStep(pm, s, e, dq)) {
      plan.ee_closest = best;
      return refuse(plan, Refusal::Stalled,
                    fmt::format("the reaction null space stops pointing toward the goal at q = "
                                "{} ({:.4f} m from it)",
                                fmtQ(q), e.head<2>().norm()));
    }
    const Eigen::VectorXd q_next = correctKnot(pm, b, q, q + dq, s.b0);
    if (!withinLimits(q_next, s.lim, &worst)) {
      plan.ee_closest = best;
      return refuse(plan, Refusal::JointLimit,
                    fmt::format("joint {} would pass +-{:.1f} deg (firmware limit {:.0f} deg "
                                "less the planning margin) at q = {}, {:.4f} m from the goal",
                                s.m.links[static_cast<std::size_t>(worst)].name, s.lim / kDeg,
                                s.opt.joint_limit / kDeg, fmtQ(q), best));
    }
    b = pm.baseAfterSegment(b, q, q_next);
    q = q_next;
    pm.at(b, q);
    const Eigen::Vector3d xn = pm.eePose(s.ee_link);
    path.q.push_back(q);
    path.ee.push_back(xn);
    best = std::min(best, (s.goal.position - xn.head<2>()).norm());
    done = reached(s, xn);
  }
  if (done) return true;
  plan.ee_closest = best;
  return refuse(plan, Refusal::Stalled,
                fmt::format("steering did not converge in {} steps ({:.4f} m from the goal)",
                            s.opt.max_path_steps, best));
}

bool tracePath(PlanarMotion& pm, const Search& s, Path& path, Plan& plan) {
  Trace tr;
  if (!chooseTrace(pm, s, tr, plan)) return false;
  // Cut the trace at the closest point / asked length (inside its segment); a goal met at the
  // start keeps q0 alone.
  const auto cut = static_cast<std::ptrdiff_t>(std::max(tr.best_k, 1));
  path.q.assign(tr.path.q.begin(), tr.path.q.begin() + cut);
  path.ee.assign(tr.path.ee.begin(), tr.path.ee.begin() + cut);
  if (tr.best_k > 0) {
    const Eigen::VectorXd qa = tr.path.q[tr.best_k - 1];
    const Eigen::VectorXd qe = qa + tr.best_frac * (tr.path.q[tr.best_k] - qa);
    path.q.push_back(qe);
    pm.at(s.b0, qe);
    path.ee.push_back(pm.eePose(s.ee_link));
  }
  if (s.goal.travel) plan.ee_goal.head<2>() = path.ee.back().head<2>();
  return true;
}

}  // namespace fssim::reactionless::detail
