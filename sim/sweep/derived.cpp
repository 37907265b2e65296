#include "fssim/sweep/derived.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fssim/compare/comparison.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/model.hpp"

namespace fssim::sweep {

namespace {

// Slack when matching a window time with a row time, relative to the timestep.
constexpr double kRowSlack = 1e-6;

const std::vector<std::string> kNames = {"mass_ratio",      "inertia_ratio", "base_rotation",
                                         "base_shift",      "ee_travel",     "ee_error",
                                         "fixed_base_error"};

// Base pose and joint positions of one state row.
struct RowState {
  dyn::BasePose pose;
  double yaw = 0.0;
  Eigen::VectorXd q;
};

class RowReader {
 public:
  RowReader(const Scenario& s, const StateSamples& st) : st_(st) {
    ct_ = st.column("t");
    cx_ = st.column("base_x");
    cqw_ = st.column("base_qw");
    cyaw_ = st.column("base_yaw");
    for (const Link& L : s.testbed.links) cq_.push_back(st.column("q_" + L.name));
    dt_ = s.timestep;
  }

  // The row at time t: rows are one physics step apart from t = 0.
  int row(double t) const {
    const int k = static_cast<int>(std::lround(t / dt_));
    if (k < 0 || k >= st_.rows() || std::abs(st_.at(k, ct_) - t) > kRowSlack * dt_)
      throw std::invalid_argument(fmt::format(
          "derived metrics need one state row per physics step (no row at t = {} s)", t));
    return k;
  }

  RowState at(int k) const {
    RowState r;
    const Eigen::Quaterniond qt(st_.at(k, cqw_), st_.at(k, cqw_ + 1), st_.at(k, cqw_ + 2),
                                st_.at(k, cqw_ + 3));
    r.pose.R_IB = qt.normalized().toRotationMatrix();
    r.pose.p_I_B = Eigen::Vector3d(st_.at(k, cx_), st_.at(k, cx_ + 1), st_.at(k, cx_ + 2));
    r.yaw = st_.at(k, cyaw_);
    r.q.resize(static_cast<int>(cq_.size()));
    for (std::size_t i = 0; i < cq_.size(); ++i) r.q[static_cast<int>(i)] = st_.at(k, cq_[i]);
    return r;
  }

 private:
  const StateSamples& st_;
  int ct_ = 0, cx_ = 0, cqw_ = 0, cyaw_ = 0;
  std::vector<int> cq_;
  double dt_ = 0.0;
};

// End-effector points (leaf distal points) in I for a base pose and joint positions.
std::vector<Eigen::Vector3d> endEffectors(const dyn::Model& m, const Testbed& tb,
                                          const dyn::BasePose& pose, const Eigen::VectorXd& q,
                                          dyn::Workspace& ws) {
  dyn::forwardKinematics(m, pose, q, ws);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < tb.numJoints(); ++i)
    if (tb.links[i].isLeaf())
      out.push_back(dyn::pointPosition(ws, i + 1, Eigen::Vector3d(tb.links[i].length, 0, 0)));
  return out;
}

double planar(const Eigen::Vector3d& v) { return std::hypot(v.x(), v.y()); }

}  // namespace

const std::vector<std::string>& derivedNames() { return kNames; }

bool derivedPerManeuver(const std::string& name) {
  return name != "mass_ratio" && name != "inertia_ratio";
}

double massRatio(const Testbed& tb) {
  double m = 0.0;
  for (const Link& L : tb.links) m += L.mass;
  return tb.base.mass / m;
}

double inertiaRatio(const Testbed& tb) {
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  dyn::Workspace ws(m);
  dyn::forwardKinematics(m, dyn::BasePose{}, Eigen::VectorXd::Zero(m.n), ws);
  const Eigen::Vector3d r0 = ws.body[0].r_I;
  double I_m = 0.0;
  for (int i = 0; i < m.n; ++i) {
    const dyn::BodyState& b = ws.body[static_cast<std::size_t>(i + 1)];
    const double d = planar(b.r_I - r0);
    I_m += b.I_I(2, 2) + m.links[static_cast<std::size_t>(i)].mass * d * d;
  }
  return ws.body[0].I_I(2, 2) / I_m;
}

std::vector<ManeuverFigures> maneuverFigures(const Scenario& s, const RunResult& r) {
  const RowReader rows(s, r.state);
  const dyn::Model m(s.testbed, dyn::gravityFor(s.testbed, s.bearing));
  dyn::Workspace ws(m);
  std::vector<ManeuverFigures> out;
  for (const compare::Maneuver& w : compare::maneuverWindows(s, r.t_end)) {
    ManeuverFigures f;
    f.t0 = w.t0;
    f.t1 = w.t1;
    const RowState a = rows.at(rows.row(w.t0));
    const RowState b = rows.at(rows.row(w.t1));
    f.base_rotation = std::abs(b.yaw - a.yaw);
    f.base_shift = planar(b.pose.p_I_B - a.pose.p_I_B);
    const auto p0 = endEffectors(m, s.testbed, a.pose, a.q, ws);
    const auto p_fix = endEffectors(m, s.testbed, a.pose, b.q, ws);
    const auto p1 = endEffectors(m, s.testbed, b.pose, b.q, ws);
    for (std::size_t e = 0; e < p0.size(); ++e) {
      f.ee_travel = std::max(f.ee_travel, (p_fix[e] - p0[e]).norm());
      f.ee_error = std::max(f.ee_error, (p_fix[e] - p1[e]).norm());
    }
    f.fixed_base_error = f.ee_error / f.ee_travel;
    out.push_back(f);
  }
  return out;
}

double derivedValue(const std::string& name, int maneuver, const Scenario& s,
                    const std::vector<ManeuverFigures>& maneuvers) {
  if (name == "mass_ratio") return massRatio(s.testbed);
  if (name == "inertia_ratio") return inertiaRatio(s.testbed);
  const auto pick = [&](const ManeuverFigures& f) {
    if (name == "base_rotation") return f.base_rotation;
    if (name == "base_shift") return f.base_shift;
    if (name == "ee_travel") return f.ee_travel;
    if (name == "ee_error") return f.ee_error;
    if (name == "fixed_base_error") return f.fixed_base_error;
    throw std::invalid_argument("unknown derived quantity '" + name + "'");
  };
  if (maneuver >= 0) {
    if (maneuver >= static_cast<int>(maneuvers.size()))
      throw std::out_of_range(
          fmt::format("maneuver {} does not exist (the run has {})", maneuver, maneuvers.size()));
    return pick(maneuvers[static_cast<std::size_t>(maneuver)]);
  }
  if (maneuvers.empty()) throw std::out_of_range("the run has no maneuvers");
  double v = pick(maneuvers.front());
  for (const auto& f : maneuvers) v = std::max(v, pick(f));
  return v;
}

}  // namespace fssim::sweep
