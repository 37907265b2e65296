#include "fssim/reactionless/planner.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::reactionless {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Largest joint change of one steering step [rad] (keeps steps small near turning points of
// the end-effector curve, where the end effector hardly moves along the null space).
constexpr double kMaxJointStep = 0.01;
// Largest joint change of one RK4 substep of the base-motion integral [rad].
constexpr double kRk4JointStep = 0.004;
// Base-pose residual at which the tick correction stops [m, rad].
constexpr double kCorrectionTol = 1e-14;
constexpr int kCorrectionIters = 6;
// Weight of an orientation error against position errors in the steering [m/rad].
constexpr double kAngleWeight = 0.3;
// Damping of the steering's least squares through J N [m/rad].
constexpr double kDamping = 0.02;
// Longest end-effector path traced when searching the reactionless curve [m].
constexpr double kMaxTrace = 4.0;

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// Cosine time profile of the path parameter: sigma in [0, 1] -> fraction of the path, with
// zero speed and acceleration at both ends (peak speed 2, peak acceleration 2 pi).
double cosineFraction(double sigma) { return sigma - std::sin(2.0 * M_PI * sigma) / (2.0 * M_PI); }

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

// The geometric path found by the steering: joint knots and end-effector poses.
struct Path {
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::Vector3d> ee;
  double ee_travel() const {
    double s = 0.0;
    for (std::size_t j = 1; j < ee.size(); ++j) s += (ee[j].head<2>() - ee[j - 1].head<2>()).norm();
    return s;
  }
};

// End point q_b near q_ref such that the straight segment q_a -> q_b takes the base from b_a
// to b_target (Newton on the predicted base pose, minimum-norm corrections through G).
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

bool withinLimits(const Eigen::VectorXd& q, double lim, int* worst) {
  int k = 0;
  (q.cwiseAbs()).maxCoeff(&k);
  if (worst) *worst = k;
  return std::abs(q[k]) <= lim;
}

}  // namespace

const char* toString(Refusal r) {
  switch (r) {
    case Refusal::None: return "none";
    case Refusal::OrientationNotAllowed: return "orientation_not_allowed";
    case Refusal::OffCurve: return "off_reactionless_curve";
    case Refusal::JointLimit: return "joint_limit";
    case Refusal::Stalled: return "stalled";
    case Refusal::TooShort: return "duration_too_short";
    case Refusal::BadInput: return "bad_input";
  }
  return "?";
}

// ---- PlanarMotion ---------------------------------------------------------------------------

PlanarMotion::PlanarMotion(const dyn::Model& m)
    : m_(m), ws_(m), A_(3, m.n), G_(3, m.n), Jfull_(6, m.nv) {}

void PlanarMotion::at(const Planar& b, const Eigen::Ref<const Eigen::VectorXd>& q) {
  dyn::forwardKinematics(m_, dyn::planarPose(b[0], b[1], b[2], m_.base_com_height), q, ws_);
  dyn::massMatrix(m_, ws_);
  // Planar momentum rows (L_z, P_x, P_y) and G = -(S^T H0 S)^-1 S^T H0m.
  const dyn::Mat63 S = dyn::planarSelection();
  A_ = S.transpose() * dyn::H0m(ws_);
  const Eigen::Matrix3d H0p = S.transpose() * dyn::H0(ws_) * S;
  G_ = -Eigen::LLT<Eigen::Matrix3d>(H0p).solve(A_);
}

Eigen::Vector3d PlanarMotion::eePose(int link) const {
  const auto& lm = m_.links[static_cast<std::size_t>(link)];
  const Eigen::Vector3d p = dyn::pointPosition(ws_, link + 1, Eigen::Vector3d(lm.length, 0, 0));
  const Eigen::Matrix3d& R = ws_.body[static_cast<std::size_t>(link + 1)].R_IL;
  return {p.x(), p.y(), std::atan2(R(1, 0), R(0, 0))};
}

Eigen::MatrixXd PlanarMotion::eeJacobian(int link) {
  const auto& lm = m_.links[static_cast<std::size_t>(link)];
  dyn::pointJacobian(m_, ws_, link + 1, Eigen::Vector3d(lm.length, 0, 0), Jfull_);
  // Rows [omega; v]: task [vx; vy; omega_z], joint columns only (base held).
  Eigen::MatrixXd J(3, m_.n);
  J.row(0) = Jfull_.block(3, 6, 1, m_.n);
  J.row(1) = Jfull_.block(4, 6, 1, m_.n);
  J.row(2) = Jfull_.block(2, 6, 1, m_.n);
  return J;
}

Planar PlanarMotion::baseAfterSegment(const Planar& b_a, const Eigen::VectorXd& q_a,
                                      const Eigen::VectorXd& q_b) {
  // db/dsigma = G(b, q_a + sigma dq) dq, sigma in [0, 1] (the base motion depends on the path,
  // not on its timing, because the equation is homogeneous in qdot).
  const Eigen::VectorXd dq = q_b - q_a;
  const int steps = std::max(2, static_cast<int>(std::ceil(dq.lpNorm<Eigen::Infinity>() /
                                                          kRk4JointStep)));
  const double h = 1.0 / steps;
  Planar b = b_a;
  Eigen::VectorXd q(m_.n);
  auto f = [&](double sigma, const Planar& bb) -> Planar {
    q = q_a + sigma * dq;
    at(bb, q);
    return G_ * dq;
  };
  for (int k = 0; k < steps; ++k) {
    const double s = k * h;
    const Planar k1 = f(s, b);
    const Planar k2 = f(s + 0.5 * h, b + 0.5 * h * k1);
    const Planar k3 = f(s + 0.5 * h, b + 0.5 * h * k2);
    const Planar k4 = f(s + h, b + h * k3);
    b += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return b;
}

int defaultEeLink(const dyn::Model& m) {
  std::vector<bool> has_child(static_cast<std::size_t>(m.n), false);
  for (const auto& l : m.links)
    if (l.parent >= 0) has_child[static_cast<std::size_t>(l.parent)] = true;
  for (int i = m.n - 1; i >= 0; --i)
    if (!has_child[static_cast<std::size_t>(i)]) return i;
  return -1;
}

Eigen::MatrixXd predictBase(PlanarMotion& pm, const Planar& b0, const Eigen::MatrixXd& q) {
  Eigen::MatrixXd b(3, q.cols());
  b.col(0) = b0;
  for (int k = 1; k < q.cols(); ++k)
    b.col(k) = pm.baseAfterSegment(b.col(k - 1), q.col(k - 1), q.col(k));
  return b;
}

namespace {

// Fills the tick-level fields of `plan` from knots q (n x (K+1)).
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

Plan refuse(Plan p, Refusal r, std::string reason) {
  p.feasible = false;
  p.refusal = r;
  p.reason = std::move(reason);
  return p;
}

std::string fmtQ(const Eigen::VectorXd& q) {
  std::string s = "[";
  for (int i = 0; i < q.size(); ++i) s += fmt::format("{}{:.1f}", i ? ", " : "", q[i] / kDeg);
  return s + "] deg";
}

}  // namespace

// ---- Planner ----------------------------------------------------------------------------------

Plan planReactionless(const dyn::Model& m, const Planar& b0, const Eigen::VectorXd& q0,
                      const Goal& goal, const PlannerOptions& opt) {
  Plan plan;
  plan.tick = opt.tick;
  const int n = m.n;
  plan.ee_link = goal.ee_link >= 0 ? goal.ee_link : defaultEeLink(m);
  if (plan.ee_link < 0 || plan.ee_link >= n)
    return refuse(plan, Refusal::BadInput, "no end-effector link");
  if (q0.size() != n) return refuse(plan, Refusal::BadInput, "start configuration size mismatch");
  const double lim = opt.joint_limit - opt.limit_margin;
  int worst = 0;
  if (!withinLimits(q0, lim, &worst))
    return refuse(plan, Refusal::BadInput,
                  fmt::format("start joint {} ({:.2f} deg) is outside the planning limit of "
                              "+-{:.1f} deg", m.links[static_cast<std::size_t>(worst)].name,
                              q0[worst] / kDeg, lim / kDeg));

  // Redundancy left after the 3 planar momentum constraints, against the task size.
  const int r = n - 3;
  const int task = goal.theta ? 3 : 2;
  if (r < 1)
    return refuse(plan, Refusal::OrientationNotAllowed,
                  fmt::format("{} joints leave no reaction null space (3 momentum constraints: "
                              "P_x, P_y, L_z)", n));
  if (goal.theta && r < 3)
    return refuse(plan, Refusal::OrientationNotAllowed,
                  fmt::format("an orientation goal needs n - 3 >= 3 free joint rates; {} joints "
                              "minus 3 momentum constraints leave {}: the orientation follows "
                              "from the position along the reactionless path", n, r));

  if (goal.travel && (r != 1 || goal.theta))
    return refuse(plan, Refusal::BadInput,
                  fmt::format("a travel goal follows the single reactionless curve of a 1-D "
                              "reaction null space (4 joints, no orientation); this testbed has "
                              "{} joints", n));

  PlanarMotion pm(m);
  pm.at(b0, q0);
  const Eigen::Vector3d x0 = pm.eePose(plan.ee_link);
  plan.ee_goal << goal.position, goal.theta ? *goal.theta : 0.0;

  // Task error, with the orientation weighted into metres.
  auto error = [&](const Eigen::Vector3d& x) {
    Eigen::VectorXd e(task);
    e.head<2>() = goal.position - x.head<2>();
    if (goal.theta) e[2] = kAngleWeight * wrapAngle(*goal.theta - x[2]);
    return e;
  };
  auto reached = [&](const Eigen::Vector3d& x) {
    if ((goal.position - x.head<2>()).norm() > opt.position_tol) return false;
    return !goal.theta || std::abs(wrapAngle(*goal.theta - x[2])) <= opt.angle_tol;
  };

  // ---- 1. Geometric path in the reaction null space. ----
  Path path;
  path.q.push_back(q0);
  path.ee.push_back(x0);
  Eigen::VectorXd q = q0;
  Planar b = b0;
  double best = (goal.position - x0.head<2>()).norm();
  bool done = reached(x0);

  if (r >= task) {
    // Enough redundancy: reaction-null-space steering, dq = N (J N)^+ e.
    for (int step = 0; !done && step < opt.max_path_steps; ++step) {
      pm.at(b, q);
      const Eigen::Vector3d x = pm.eePose(plan.ee_link);
      const Eigen::VectorXd e = error(x);
      const Eigen::MatrixXd N = nullSpace(pm.momentumMap());
      Eigen::MatrixXd J = pm.eeJacobian(plan.ee_link).topRows(task);
      if (goal.theta) J.row(2) *= kAngleWeight;
      const Eigen::MatrixXd JN = J * N;
      // Damped least squares: well behaved where J N loses rank.
      const Eigen::MatrixXd JJt =
          JN * JN.transpose() + kDamping * kDamping * Eigen::MatrixXd::Identity(task, task);
      const Eigen::VectorXd v = JN.transpose() * JJt.ldlt().solve(e);
      const Eigen::VectorXd dx = JN * v;
      if (e.dot(dx) <= opt.stall_ratio * e.squaredNorm()) {
        plan.ee_closest = best;
        return refuse(plan, Refusal::Stalled,
                      fmt::format("the reaction null space stops pointing toward the goal at q = "
                                  "{} ({:.4f} m from it)", fmtQ(q), e.head<2>().norm()));
      }
      double alpha = std::min(1.0, opt.path_step / dx.norm());
      Eigen::VectorXd dq = alpha * (N * v);
      alpha = std::min(1.0, kMaxJointStep / dq.lpNorm<Eigen::Infinity>());
      dq *= alpha;
      Eigen::VectorXd q_next = correctKnot(pm, b, q, q + dq, b0);
      if (!withinLimits(q_next, lim, &worst)) {
        plan.ee_closest = best;
        return refuse(plan, Refusal::JointLimit,
                      fmt::format("joint {} would pass +-{:.1f} deg (firmware limit {:.0f} deg "
                                  "less the planning margin) at q = {}, {:.4f} m from the goal",
                                  m.links[static_cast<std::size_t>(worst)].name, lim / kDeg,
                                  opt.joint_limit / kDeg, fmtQ(q), best));
      }
      b = pm.baseAfterSegment(b, q, q_next);
      q = q_next;
      pm.at(b, q);
      const Eigen::Vector3d xn = pm.eePose(plan.ee_link);
      path.q.push_back(q);
      path.ee.push_back(xn);
      best = std::min(best, (goal.position - xn.head<2>()).norm());
      done = reached(xn);
    }
    if (!done) {
      plan.ee_closest = best;
      return refuse(plan, Refusal::Stalled,
                    fmt::format("steering did not converge in {} steps ({:.4f} m from the goal)",
                                opt.max_path_steps, best));
    }
  } else {
    // One null-space direction per instant: the base-fixed motions from q0 form one curve
    // (the integral curve of N). Trace it (both senses for a position goal, the asked sense
    // for a travel goal) and take the closest approach or the asked path length.
    const bool travel_mode = goal.travel.has_value();
    const double travel_target = travel_mode ? std::abs(*goal.travel) : 0.0;
    struct Trace {
      Path path;
      double best = 1e300;
      int best_k = 0;
      double best_frac = 0.0;
      double travelled = 0.0;
      std::string stop;  // why the trace ended early ("" when it got what it wanted)
    };
    auto trace = [&](double sense) {
      Trace t;
      t.path.q.push_back(q0);
      t.path.ee.push_back(x0);
      t.best = (goal.position - x0.head<2>()).norm();
      Eigen::VectorXd qc = q0;
      Planar bc = b0;
      Eigen::VectorXd prev_dir;
      for (int step = 0; step < opt.max_path_steps; ++step) {
        pm.at(bc, qc);
        Eigen::VectorXd nv = nullSpace(pm.momentumMap()).col(0);
        const Eigen::Vector2d dxn = pm.eeJacobian(plan.ee_link).topRows(2) * nv;
        if (prev_dir.size() == 0) {
          // Initial sense: travel goals by the sign of the end effector's y motion, position
          // goals toward the goal first (+) or away from it (-).
          const Eigen::Vector2d toward = goal.position - x0.head<2>();
          const double s = travel_mode ? dxn.y() : dxn.dot(toward);
          if (s * sense < 0) nv = -nv;
        } else if (nv.dot(prev_dir) < 0) {
          nv = -nv;
        }
        const double ds = std::min(opt.path_step / std::max(dxn.norm(), 1e-12),
                                   kMaxJointStep / nv.lpNorm<Eigen::Infinity>());
        Eigen::VectorXd q_next = correctKnot(pm, bc, qc, qc + ds * nv, b0);
        if (!withinLimits(q_next, lim, &worst)) {
          t.stop = fmt::format("joint {} reaches +-{:.1f} deg after {:.4f} m",
                               m.links[static_cast<std::size_t>(worst)].name, lim / kDeg,
                               t.travelled);
          break;
        }
        prev_dir = q_next - qc;
        bc = pm.baseAfterSegment(bc, qc, q_next);
        qc = q_next;
        pm.at(bc, qc);
        const Eigen::Vector3d xn = pm.eePose(plan.ee_link);
        const Eigen::Vector2d a = t.path.ee.back().head<2>(), d = xn.head<2>() - a;
        t.path.q.push_back(qc);
        t.path.ee.push_back(xn);
        const int k = static_cast<int>(t.path.q.size()) - 1;
        if (travel_mode) {
          // Stop inside the segment that completes the asked path length.
          if (t.travelled + d.norm() >= travel_target) {
            t.best_k = k;
            t.best_frac = d.norm() > 0 ? (travel_target - t.travelled) / d.norm() : 1.0;
            t.travelled = travel_target;
            t.best = 0.0;
            return t;
          }
        } else {
          // Closest point of the segment from the previous end-effector position.
          const double frac =
              d.squaredNorm() > 0
                  ? std::clamp((goal.position - a).dot(d) / d.squaredNorm(), 0.0, 1.0)
                  : 0.0;
          const double dist = (goal.position - (a + frac * d)).norm();
          if (dist < t.best) {
            t.best = dist;
            t.best_k = k;
            t.best_frac = frac;
          }
          // Past the goal and moving away: the closest approach of this sense is behind.
          if (t.best < opt.position_tol && dist > 4.0 * opt.path_step) return t;
        }
        t.travelled += d.norm();
        if (t.travelled > kMaxTrace) {
          t.stop = fmt::format("traced {:.1f} m", kMaxTrace);
          break;
        }
      }
      if (t.stop.empty()) t.stop = "steps exhausted";
      if (travel_mode) t.best = 1e300;
      return t;
    };
    Trace tr;
    std::string why;
    if (travel_mode) {
      tr = trace(*goal.travel >= 0 ? 1.0 : -1.0);
      if (tr.best > 0) {
        plan.ee_closest = tr.travelled;
        return refuse(plan, Refusal::JointLimit,
                      fmt::format("the reactionless curve ends before {:.4f} m of travel: {}",
                                  travel_target, tr.stop));
      }
    } else {
      Trace fwd = trace(+1.0);
      if (fwd.best <= opt.position_tol) {
        tr = std::move(fwd);
      } else {
        Trace bwd = trace(-1.0);
        why = fmt::format("toward: {}; away: {}", fwd.stop.empty() ? "passed the goal" : fwd.stop,
                          bwd.stop.empty() ? "passed the goal" : bwd.stop);
        tr = fwd.best <= bwd.best ? std::move(fwd) : std::move(bwd);
      }
    }
    best = tr.best;
    if (best > opt.position_tol) {
      plan.ee_closest = best;
      const Eigen::Vector3d xc =
          tr.best_k > 0 ? Eigen::Vector3d(tr.path.ee[tr.best_k - 1] +
                                          tr.best_frac * (tr.path.ee[tr.best_k] -
                                                          tr.path.ee[tr.best_k - 1]))
                        : x0;
      return refuse(plan, Refusal::OffCurve,
                    fmt::format("the goal is {:.4f} m from the reactionless curve through the "
                                "start configuration (closest point ({:.4f}, {:.4f}) m; {}): with "
                                "{} joints and 3 momentum constraints the base-fixed motions "
                                "from a configuration form a single curve",
                                best, xc.x(), xc.y(), why, n));
    }
    // Cut the trace at the closest point / asked length (inside its segment, then corrected).
    path.q.assign(tr.path.q.begin(), tr.path.q.begin() + tr.best_k);
    path.ee.assign(tr.path.ee.begin(), tr.path.ee.begin() + tr.best_k);
    if (tr.best_k > 0) {
      const Eigen::VectorXd qa = tr.path.q[tr.best_k - 1];
      const Eigen::VectorXd qe = qa + tr.best_frac * (tr.path.q[tr.best_k] - qa);
      path.q.push_back(qe);
      pm.at(b0, qe);
      path.ee.push_back(pm.eePose(plan.ee_link));
    }
    if (travel_mode) {
      plan.ee_goal.head<2>() = path.ee.back().head<2>();
    }
  }
  plan.path_steps = static_cast<int>(path.q.size()) - 1;

  // ---- 2. Timing: cosine profile in joint-space arc length, within speed and accel limits. --
  const int J = static_cast<int>(path.q.size());
  std::vector<double> s(static_cast<std::size_t>(J), 0.0);
  double c = 0.0;  // max |dq_i / ds|
  for (int j = 1; j < J; ++j) {
    const Eigen::VectorXd d = path.q[j] - path.q[j - 1];
    const double len = d.norm();
    s[j] = s[j - 1] + len;
    if (len > 0) c = std::max(c, d.lpNorm<Eigen::Infinity>() / len);
  }
  const double L = s.back();
  const double T_req = std::max({2.0 * L * c / opt.max_speed,
                                 std::sqrt(2.0 * M_PI * L * c / opt.max_accel), opt.tick});
  double T = T_req;
  if (opt.duration > 0) {
    if (opt.duration < T_req - 1e-9)
      return refuse(plan, Refusal::TooShort,
                    fmt::format("duration {:.3f} s is too short: the path needs at least {:.3f} "
                                "s at {} rad/s and {} rad/s^2", opt.duration, T_req,
                                opt.max_speed, opt.max_accel));
    T = opt.duration;
  }
  const int K = static_cast<int>(std::ceil(T / opt.tick - 1e-9));

  // ---- 3. Ticks: knots at t_k on the path, each corrected to bring the base back to b0. ----
  plan.q.resize(n, K + 1);
  plan.q.col(0) = q0;
  Planar bk = b0;
  std::size_t seg = 1;
  for (int k = 1; k <= K; ++k) {
    const double sk = L * cosineFraction(static_cast<double>(k) / K);
    while (seg + 1 < s.size() && s[seg] < sk) ++seg;
    Eigen::VectorXd q_ref = path.q.back();
    if (J > 1) {
      const double len = s[seg] - s[seg - 1];
      const double f = len > 0 ? std::clamp((sk - s[seg - 1]) / len, 0.0, 1.0) : 1.0;
      q_ref = path.q[seg - 1] + f * (path.q[seg] - path.q[seg - 1]);
    }
    const Eigen::VectorXd qa = plan.q.col(k - 1);
    const Eigen::VectorXd qk = correctKnot(pm, bk, qa, q_ref, b0);
    bk = pm.baseAfterSegment(bk, qa, qk);
    plan.q.col(k) = qk;
  }
  finishPlan(pm, b0, plan);
  plan.ee_error = (plan.ee_end.head<2>() - plan.ee_goal.head<2>()).norm();
  if (goal.theta) {
    plan.ee_angle_error = std::abs(wrapAngle(plan.ee_end[2] - *goal.theta));
  } else {
    plan.ee_goal[2] = plan.ee_end[2];
  }
  for (int k = 0; k <= K; ++k) {
    if (!withinLimits(plan.q.col(k), opt.joint_limit, &worst))
      return refuse(plan, Refusal::JointLimit,
                    fmt::format("tick {} would take joint {} to {:.2f} deg", k,
                                m.links[static_cast<std::size_t>(worst)].name,
                                plan.q(worst, k) / kDeg));
  }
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
