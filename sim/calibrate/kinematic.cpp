#include "fssim/calibrate/kinematic.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Typical magnitudes of the angle and the base-to-joint-1 position parameters, for the
// "determined" test (sigma < 0.1 scale) [rad, m].
constexpr double kAngleScale = 10.0 * kDeg;
constexpr double kPlacementScale = 0.1;
// Straightness of a joint frame accepted as "unrotated" / "about z".
constexpr double kFrameTol = 1e-9;

// The thesis's kinematic calibration of its 4-link arm (Figure 64), by chain position.
constexpr double kThesisLength[4] = {0.382532, 0.382532, 0.382532, 0.335136};
constexpr double kThesisOffsetDeg[4] = {0.0, 5.801469, -3.402930, -1.391795};
constexpr double kThesisBase[3] = {0.205857, 0.015531, 18.211043 * kDeg};

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

std::string linkList(const Testbed& tb, const std::vector<int>& links) {
  std::string s;
  for (int i : links)
    s += fmt::format("{}{}", s.empty() ? "" : ",", tb.links[static_cast<std::size_t>(i)].name);
  return s;
}

const Arm& findArm(const Testbed& tb, const std::string& arm) {
  if (arm.empty()) {
    if (tb.arms.size() == 1) return tb.arms[0];
    std::string names;
    for (const Arm& a : tb.arms) names += fmt::format("{}{}", names.empty() ? "" : ", ", a.name);
    throw InputError(
        tb.source, 0, "arms",
        fmt::format("the testbed has {} arms ({}): name one with --arm", tb.arms.size(), names));
  }
  for (const Arm& a : tb.arms)
    if (a.name == arm) return a;
  throw InputError(tb.source, 0, "arms", fmt::format("no arm named '{}'", arm));
}

// Estimate of a group of links: the mean of their values; `uniform` when they agree.
double groupValue(const std::vector<double>& v, bool* uniform) {
  double s = 0;
  for (double x : v) s += x;
  const double mean = s / static_cast<double>(v.size());
  if (uniform) {
    *uniform = true;
    for (double x : v)
      if (std::abs(x - v[0]) > 1e-12) *uniform = false;
  }
  return mean;
}

}  // namespace

std::vector<int> calibrationChain(const Testbed& tb, const std::string& arm_name,
                                  const std::string& ee) {
  const Arm& arm = findArm(tb, arm_name);
  std::vector<int> leaves;
  for (int i : arm.links)
    if (tb.links[static_cast<std::size_t>(i)].isLeaf()) leaves.push_back(i);
  int leaf = -1;
  if (ee.empty()) {
    if (leaves.size() != 1)
      throw InputError(tb.source, 0, "arms",
                       fmt::format("arm '{}' has {} end effectors ({}): name one with --ee",
                                   arm.name, leaves.size(), linkList(tb, leaves)));
    leaf = leaves[0];
  } else {
    for (int i : leaves)
      if (tb.links[static_cast<std::size_t>(i)].name == ee) leaf = i;
    if (leaf < 0)
      throw InputError(tb.source, 0, "arms",
                       fmt::format("'{}' is not an end effector of arm '{}' (leaves: {})", ee,
                                   arm.name, linkList(tb, leaves)));
  }
  std::vector<int> chain;
  for (int i = leaf; i >= 0; i = tb.links[static_cast<std::size_t>(i)].parent) chain.push_back(i);
  std::reverse(chain.begin(), chain.end());
  // The planar model: revolute joints about z, each joint at its parent's distal point.
  for (int i : chain) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    if (L.joint != JointType::Revolute || (L.axis - Eigen::Vector3d::UnitZ()).norm() > kFrameTol)
      throw InputError(tb.source, 0, L.name,
                       "the kinematic calibration needs revolute joints about the link's z axis");
    const Transform& T = L.T_parent_joint;
    const bool planar_R = std::abs(T.R(2, 2) - 1.0) < kFrameTol;
    bool placed = planar_R;
    if (L.parent >= 0) {
      const double a_parent = tb.links[static_cast<std::size_t>(L.parent)].length;
      placed = (T.R - Eigen::Matrix3d::Identity()).norm() < kFrameTol &&
               std::abs(T.p.x() - a_parent) < kFrameTol && std::abs(T.p.y()) < kFrameTol;
    }
    if (!placed)
      throw InputError(tb.source, 0, L.name,
                       "the kinematic calibration needs each joint at its parent's distal point "
                       "(a, 0, 0), unrotated (no 'attach'), and joint 1 rotated about z only");
  }
  return chain;
}

PlanarChain kinematicChain(const Testbed& tb, const KinematicOptions& opt, Eigen::VectorXd& x,
                           std::vector<Parameter>& params) {
  PlanarChain c;
  c.links = calibrationChain(tb, opt.arm, opt.ee);
  const Arm& arm =
      tb.arms[static_cast<std::size_t>(tb.links[static_cast<std::size_t>(c.links[0])].arm)];
  const Face& F = tb.base.faces[static_cast<std::size_t>(arm.face)];
  c.face_yaw = F.yaw;
  c.marker_x = tb.base.marker.x();
  c.marker_y = tb.base.marker.y();
  const int n = c.size();
  c.length_param.assign(static_cast<std::size_t>(n), -1);
  c.offset_param.assign(static_cast<std::size_t>(n), -1);
  for (int k = 0; k < n; ++k) {
    const Link& L = tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])];
    c.length_fixed.push_back(L.length);
    c.offset_fixed.push_back(L.offset);
  }
  params.clear();
  std::vector<double> x0;
  const bool thesis4 = n == 4;
  auto add = [&](Parameter p) {
    x0.push_back(p.initial);
    params.push_back(std::move(p));
    return static_cast<int>(params.size()) - 1;
  };
  // Lengths: per link, or grouped like the thesis (all but the last share one).
  std::vector<std::vector<int>> groups;
  if (opt.group == Group::Thesis && n > 1) {
    std::vector<int> first;
    for (int k = 0; k + 1 < n; ++k) first.push_back(k);
    groups = {first, {n - 1}};
  } else {
    for (int k = 0; k < n; ++k) groups.push_back({k});
  }
  for (const auto& g : groups) {
    Parameter p;
    std::vector<int> links;
    std::vector<double> vals, thesis;
    for (int k : g) {
      links.push_back(c.links[static_cast<std::size_t>(k)]);
      vals.push_back(c.length_fixed[static_cast<std::size_t>(k)]);
      if (thesis4) thesis.push_back(kThesisLength[k]);
    }
    p.name = fmt::format("length[{}]", linkList(tb, links));
    p.unit = "m";
    p.links = links;
    p.initial = groupValue(vals, nullptr);
    p.scale = std::abs(p.initial);
    bool uniform = false;
    if (thesis4) {
      const double tv = groupValue(thesis, &uniform);
      if (uniform) p.thesis = tv;
    }
    const int idx = add(p);
    for (int k : g) c.length_param[static_cast<std::size_t>(k)] = idx;
  }
  // Offsets of joints 2..n (joint 1's is carried by base_to_joint1.theta).
  for (int k = 1; k < n; ++k) {
    Parameter p;
    const int li = c.links[static_cast<std::size_t>(k)];
    p.name = fmt::format("offset[{}]", tb.links[static_cast<std::size_t>(li)].name);
    p.unit = "deg";
    p.display = 1.0 / kDeg;
    p.links = {li};
    p.initial = c.offset_fixed[static_cast<std::size_t>(k)];
    p.scale = kAngleScale;
    if (thesis4) p.thesis = kThesisOffsetDeg[k] * kDeg;
    c.offset_param[static_cast<std::size_t>(k)] = add(p);
  }
  // Base to joint 1, in the face frame F.
  const Eigen::Matrix3d R_BF =
      Eigen::AngleAxisd(F.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d p_F = R_BF.transpose() * arm.T_base_joint1.p;
  const Eigen::Matrix3d R_FJ = R_BF.transpose() * arm.T_base_joint1.R;
  const double th_F = std::atan2(R_FJ(1, 0), R_FJ(0, 0));
  const char* names[3] = {"base_to_joint1.x", "base_to_joint1.y", "base_to_joint1.theta"};
  const double init[3] = {p_F.x(), p_F.y(), th_F};
  int* idx[3] = {&c.base_x_param, &c.base_y_param, &c.base_theta_param};
  for (int k = 0; k < 3; ++k) {
    Parameter p;
    p.name = names[k];
    p.unit = k < 2 ? "m" : "deg";
    p.display = k < 2 ? 1.0 : 1.0 / kDeg;
    p.initial = init[k];
    p.scale = k < 2 ? std::max(std::abs(init[k]), kPlacementScale) : kAngleScale;
    if (thesis4) p.thesis = kThesisBase[k];
    *idx[k] = add(p);
  }
  c.base_x_fixed = p_F.x();
  c.base_y_fixed = p_F.y();
  c.base_theta_fixed = th_F;
  x = Eigen::Map<const Eigen::VectorXd>(x0.data(), static_cast<Eigen::Index>(x0.size()));
  return c;
}

namespace {

// Per-capture residuals into rep.per_observation (normalized by the solver's sigmas), outliers
// flagged; returns their number.
int captureResiduals(const PlanarChain& c, const Eigen::VectorXd& x,
                     const std::vector<KinematicObservation>& obs, const CaptureSet& captures,
                     const SolveSettings& solve, CalibrationReport& rep) {
  rep.per_observation.clear();
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const KinematicObservation& o = obs[i];
    double ee[3];
    planarEndEffector(c, x.data(), o.base, o.q.data(), ee);
    ObservationResidual r;
    r.line = captures.captures[i].line;
    const double dx = o.ee[0] - ee[0], dy = o.ee[1] - ee[1];
    r.position = std::hypot(dx, dy);
    r.angle = wrap(o.ee[2] - ee[2]);
    const double nx = dx / solve.sigma_position, ny = dy / solve.sigma_position,
                 na = r.angle / solve.sigma_angle;
    r.normalized = std::sqrt((nx * nx + ny * ny + na * na) / 3.0);
    rep.per_observation.push_back(r);
  }
  const int n = flagOutliers(rep.per_observation);
  if (n > 0)
    rep.notes.push_back(
        fmt::format("{} of {} captures flagged as outliers (per_capture in the "
                    "JSON report)",
                    n, obs.size()));
  return n;
}

// The error for captures flagged as outliers: their lines, the worst one's miss, the median.
InputError outlierError(const CalibrationReport& rep, const std::string& file, int outliers) {
  std::string lines;
  const ObservationResidual* worst = nullptr;
  std::vector<double> e;
  for (const ObservationResidual& r : rep.per_observation) {
    e.push_back(r.normalized);
    if (!r.outlier) continue;
    lines += fmt::format("{}{}", lines.empty() ? "" : ", ", r.line);
    if (!worst || r.normalized > worst->normalized) worst = &r;
  }
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
  return InputError(
      file, worst->line, "",
      fmt::format("{} of {} captures are outliers (line{} {}; the worst misses by {:.4g} m, "
                  "{:.4g} deg: {:.3g} noise sigmas, the median capture {:.3g}): remove them, or "
                  "calibrate with a robust loss (--robust huber:3)",
                  outliers, rep.per_observation.size(), outliers > 1 ? "s" : "", lines,
                  worst->position, worst->angle / kDeg, worst->normalized, e[e.size() / 2]));
}

}  // namespace

KinematicResult calibrateKinematic(const Testbed& tb, const CaptureSet& captures,
                                   const KinematicOptions& opt, const Testbed* truth) {
  KinematicResult res;
  CalibrationReport& rep = res.report;
  Eigen::VectorXd x0;
  res.chain = kinematicChain(tb, opt, x0, rep.params);
  const PlanarChain& c = res.chain;
  const int n = c.size();
  const int p = static_cast<int>(x0.size());
  rep.kind = "kinematic";
  rep.input = captures.file;
  rep.testbed = tb.source;
  rep.prediction = opt.base.estimate
                       ? "planar forward kinematics of the chain (fssim/calibrate/planar_fk.hpp) "
                         "from each capture's estimated base pose"
                       : "planar forward kinematics of the chain (fssim/calibrate/planar_fk.hpp) "
                         "from the measured base pose";
  rep.derivatives = "automatic (Ceres Jets)";
  if (captures.captures.empty())
    throw InputError(captures.file, 0, "", "no captures to calibrate from");

  // Truth column: the same parameters described by the truth testbed, when uniform.
  if (truth) {
    Eigen::VectorXd xt;
    std::vector<Parameter> pt;
    kinematicChain(*truth, opt, xt, pt);
    for (Parameter& q : rep.params) {
      for (std::size_t j = 0; j < pt.size(); ++j) {
        if (pt[j].name != q.name) continue;
        bool uniform = true;
        if (q.name.rfind("length[", 0) == 0) {
          std::vector<double> v;
          for (int li : pt[j].links) v.push_back(truth->links[static_cast<std::size_t>(li)].length);
          groupValue(v, &uniform);
        }
        if (uniform) q.truth = xt[static_cast<Eigen::Index>(j)];
      }
    }
  }

  std::vector<KinematicObservation> obs;
  for (const Capture& cap : captures.captures) {
    KinematicObservation o;
    for (int k = 0; k < 3; ++k) {
      o.base[k] = cap.base[k];
      o.ee[k] = cap.ee[k];
    }
    for (int li : c.links) o.q.push_back(cap.q[li]);
    obs.push_back(std::move(o));
  }
  rep.observations = static_cast<int>(obs.size());

  const SolveOutcome out = solveKinematic(c, obs, x0, opt.solve, opt.base);
  out.fillReport(rep);
  rep.base_pose = opt.base.estimate ? "estimated" : "measured";
  rep.nuisance = static_cast<int>(out.base.size());

  // Joints whose readings barely change: the usual reason for an undetermined parameter.
  std::vector<std::string> still;
  for (int k = 0; k < n; ++k) {
    double lo = 1e300, hi = -1e300;
    for (const KinematicObservation& o : obs) {
      lo = std::min(lo, o.q[static_cast<std::size_t>(k)]);
      hi = std::max(hi, o.q[static_cast<std::size_t>(k)]);
    }
    if (hi - lo < kMovedThreshold)
      still.push_back(
          fmt::format("joint {} never moved (readings span {:.3f} deg)",
                      tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])].name,
                      (hi - lo) / kDeg));
  }
  auto why = [&] {
    std::string s = fmt::format("{} captures give {} residuals for {} parameters", obs.size(),
                                out.residuals, p);
    for (const std::string& w : still) s += "; " + w;
    return s;
  };
  if (out.refused) {
    const std::vector<std::string> names = rep.undeterminedNames();
    std::string msg = "the captures cannot determine ";
    for (std::size_t i = 0; i < names.size(); ++i)
      msg += fmt::format("{}{}", i ? ", " : "", names[i]);
    msg += fmt::format(
        " (Jacobian rank {} of {}: {}). Take captures that move every joint over "
        "its range, or group the lengths (--group thesis)",
        out.ident_start.rank, p, why());
    throw UndeterminedError(msg, names);
  }

  // Each capture's residual at the estimate (predicted from its measured base pose), with
  // outliers flagged: they inflate sigma0 and with it every standard deviation, so they are
  // named before any parameter is called undetermined.
  const int outliers = captureResiduals(c, out.x, obs, captures, opt.solve, rep);

  // Estimates, standard deviations, determined-ness.
  res.x = out.x;
  std::vector<std::string> weak;
  for (int j = 0; j < p; ++j) {
    Parameter& q = rep.params[static_cast<std::size_t>(j)];
    q.estimate = out.x[j];
    q.sigma = out.covariance.size() ? std::sqrt(out.covariance(j, j)) : kNaN;
    q.determined = std::isfinite(q.sigma) && q.sigma < 0.1 * q.scale;
    if (!q.determined) weak.push_back(q.name);
  }
  for (const auto& d : rep.ident.null_directions)
    for (int j : d) rep.params[static_cast<std::size_t>(j)].determined = false;
  weak.clear();
  for (const Parameter& q : rep.params)
    if (!q.determined) weak.push_back(q.name);
  if (!weak.empty() && outliers > 0 && opt.solve.robust.kind.empty())
    throw outlierError(rep, captures.file, outliers);
  if (!weak.empty()) {
    std::string msg = "the captures are too alike to determine ";
    for (std::size_t i = 0; i < weak.size(); ++i)
      msg += fmt::format("{}{}", i ? ", " : "", weak[i]);
    msg += fmt::format(
        " (standard deviation above 10% of the parameter's scale; condition {:.3g}; "
        "{})",
        rep.ident.condition, why());
    throw UndeterminedError(msg, weak);
  }

  // Residuals in metres and radians.
  std::vector<double> pos, ang;
  for (const ObservationResidual& o : rep.per_observation) {
    pos.push_back(o.position);
    ang.push_back(o.angle);
  }
  rep.position = residualStats(pos);
  rep.angle = residualStats(ang);
  // How far the estimated base poses moved from the measured ones.
  res.base = out.base;
  if (out.base.size()) {
    std::vector<double> bpos, bang;
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const Eigen::Index r = static_cast<Eigen::Index>(i);
      bpos.push_back(std::hypot(out.base(r, 0) - obs[i].base[0], out.base(r, 1) - obs[i].base[1]));
      bang.push_back(wrap(out.base(r, 2) - obs[i].base[2]));
    }
    rep.base_position = residualStats(bpos);
    rep.base_angle = residualStats(bang);
  }
  if (captures.skipped_not_at_rest > 0)
    rep.notes.push_back(
        fmt::format("{} captures not at rest were left out", captures.skipped_not_at_rest));
  const Link& L1 = tb.links[static_cast<std::size_t>(c.links[0])];
  rep.notes.push_back(
      fmt::format("joint {}'s offset is kept at {} deg: base_to_joint1.theta carries it", L1.name,
                  L1.offset / kDeg));
  if (!opt.solve.robust.kind.empty())
    rep.notes.push_back(fmt::format("robust loss {} at {} noise sigmas", opt.solve.robust.kind,
                                    opt.solve.robust.scale));

  // What to write back: per-link overrides and the arm's base_to_joint1.
  for (int k = 0; k < n; ++k) {
    LinkEdit e;
    e.name = tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])].name;
    e.length = out.x[c.length_param[static_cast<std::size_t>(k)]];
    if (c.offset_param[static_cast<std::size_t>(k)] >= 0)
      e.offset = out.x[c.offset_param[static_cast<std::size_t>(k)]];
    res.edits.links.push_back(e);
  }
  ArmEdit a;
  a.name = tb.arms[static_cast<std::size_t>(L1.arm)].name;
  a.x = out.x[c.base_x_param];
  a.y = out.x[c.base_y_param];
  a.theta = out.x[c.base_theta_param];
  res.edits.arms.push_back(a);
  return res;
}

}  // namespace fssim::calib
