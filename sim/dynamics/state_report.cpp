#include "fssim/dynamics/state_report.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::dyn {

namespace {

using json = nlohmann::ordered_json;

json rows(const Eigen::MatrixXd& M) {
  json a = json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    a.push_back(row);
  }
  return a;
}

json list(const Eigen::VectorXd& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

// Largest magnitude of a state value [rad, m, rad/s, m/s]: beyond it sin/cos keep no digits
// of the angle and products of rates overflow to inf/NaN (1e308 gave a report of nulls).
constexpr double kMaxStateValue = 1e6;

// An InputError naming `key` when a value of `v` is NaN, infinite or beyond kMaxStateValue (the
// command line's "'nan' is not a finite number", for callers that pass numbers: Python).
void requireFinite(const Eigen::VectorXd& v, const StateQuery& q, const std::string& key) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]))
      throw InputError(q.source, 0, key,
                       fmt::format("value {} is {}: not a finite number", i + 1, v[i]));
    if (std::abs(v[i]) > kMaxStateValue)
      throw InputError(q.source, 0, key,
                       fmt::format("value {} is {:g}: beyond +-{:g} (rad, m, rad/s, m/s)", i + 1,
                                   v[i], kMaxStateValue));
  }
}

// `v`, or zeros when empty; an InputError naming `key` when it has not n values.
Eigen::VectorXd jointValues(const Eigen::VectorXd& v, int n, const StateQuery& q,
                            const std::string& key, const char* what) {
  requireFinite(v, q, key);
  if (v.size() == 0) return Eigen::VectorXd::Zero(n);
  if (v.size() != n)
    throw InputError(q.source, 0, key,
                     fmt::format("expected {} joint {}, got {}", n, what, v.size()));
  return v;
}

// Base pose from x, y, yaw or x, y, z, qw, qx, qy, qz.
BasePose basePose(const Testbed& tb, const StateQuery& q, bool& planar) {
  planar = true;
  const Eigen::VectorXd& b = q.base;
  requireFinite(b, q, q.base_key);
  if (b.size() == 0) return planarPose(0, 0, 0, tb.base.com_height);
  if (b.size() == 3) return planarPose(b[0], b[1], b[2], tb.base.com_height);
  if (b.size() != 7)
    throw InputError(q.source, 0, q.base_key,
                     "expected x,y,yaw (3 values) or x,y,z,qw,qx,qy,qz (7 values)");
  const Eigen::Quaterniond qb(b[3], b[4], b[5], b[6]);
  if (!(qb.norm() > 1e-9))
    throw InputError(q.source, 0, q.base_key, "the base quaternion must not be zero");
  BasePose pose;
  pose.R_IB = qb.normalized().toRotationMatrix();
  pose.p_I_B = b.head<3>();
  planar = false;
  return pose;
}

}  // namespace

StateReport evaluateState(const Testbed& tb, const StateQuery& query) {
  StateReport r;
  r.testbed = tb.name;
  r.bearing = query.bearing.value_or(tb.bearing);
  const Model m(tb, gravityFor(tb, r.bearing));
  const int n = m.n;
  r.q = jointValues(query.q, n, query, query.q_key, "values");
  r.qdot = jointValues(query.qdot, n, query, query.qdot_key, "rates");
  r.pose = basePose(tb, query, r.planar_input);
  for (const auto& L : m.links) r.joints.push_back(L.name);

  Workspace ws(m);
  forwardKinematics(m, r.pose, r.q, ws);
  massMatrix(m, ws);
  // Base twist from zero momentum (Eq. 29), 6-DOF and planar; C at u = [t0; qdot].
  r.t0 = baseTwistFromMomentum(ws, r.qdot, Vec6::Zero());
  r.planar_rate = planarBaseRateFromMomentum(ws, r.qdot, Vec6::Zero());
  const bool use_planar = r.bearing == BearingModel::Ideal;
  if (query.base_twist) requireFinite(*query.base_twist, query, "base_twist");
  r.t0_used = query.base_twist ? *query.base_twist
              : use_planar     ? Vec6(planarSelection() * r.planar_rate)
                               : r.t0;
  twists(m, r.t0_used, r.qdot, ws);
  coriolisMatrix(m, ws);

  r.gravity_I = m.gravity_I;
  r.total_mass = m.total_mass;
  r.com_I = systemCom(m, ws);
  r.momentum_com = momentumAbout(m, ws, r.com_I);
  r.H0 = H0(ws);
  r.H0m = H0m(ws);
  r.Hm = Hm(ws);
  r.C = ws.C;
  return r;
}

json stateReportJson(const StateReport& r) {
  json names = json::array();
  for (const auto& name : r.joints) names.push_back(name);
  json out;
  out["testbed"] = r.testbed;
  out["bearing"] = toString(r.bearing);
  out["conventions"] = {
      {"frames", "all vectors and matrices in the inertial frame I (table centre, z up)"},
      {"u",
       "generalized velocity u = [t0; qdot]; t0 = [omega_0 (3); rdot_0 (3)], the base "
       "twist at the base CoM, angular first, both in I"},
      {"H", "H = [[H0 (6x6), H0m (6xn)], [H0m^T, Hm (nxn)]] for u; armature on diag(Hm) only"},
      {"C",
       "convective matrix at u = [base_twist_used; qdot]: bias = C u + gravity terms, "
       "dH/dt = C + C^T"},
      {"matrices", "lists of rows"},
      {"joints", "q without offsets (MuJoCo qpos), in link order"},
      {"planar", "ideal bearings: base rates [xdot, ydot, yawdot], t0 = S [xdot, ydot, yawdot]"},
      {"units", "SI: m, kg, s, rad"}};
  out["joints"] = names;
  out["q"] = list(r.q);
  out["qdot"] = list(r.qdot);
  out["base_pose"] = {
      {"p_I_B", list(r.pose.p_I_B)}, {"R_IB", rows(r.pose.R_IB)}, {"planar_input", r.planar_input}};
  out["gravity_I"] = list(r.gravity_I);
  out["total_mass"] = r.total_mass;
  out["system_com_I"] = list(r.com_I);
  out["H0"] = rows(r.H0);
  out["H0m"] = rows(r.H0m);
  out["Hm"] = rows(r.Hm);
  out["C"] = rows(r.C);
  out["base_twist_from_momentum"] = {
      {"note", "zero total momentum: t0 = -H0^-1 H0m qdot (6-DOF base)"}, {"t0", list(r.t0)}};
  out["planar_base_rate_from_momentum"] = {
      {"note",
       "zero planar momentum (P_x, P_y, L_z): [xdot, ydot, yawdot] = "
       "-(S^T H0 S)^-1 S^T H0m qdot"},
      {"rate", list(r.planar_rate)}};
  out["base_twist_used"] = list(r.t0_used);
  out["provenance"] = provenanceJson();
  return out;
}

}  // namespace fssim::dyn
