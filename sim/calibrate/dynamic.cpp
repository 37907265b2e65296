#include "fssim/calibrate/dynamic.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/model.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {

// The thesis's dynamic calibration of its 4-link arm (Figure 65), by position in the arm.
constexpr double kThesisIzz = 0.034634;
constexpr double kThesisB[4] = {0.191266, 0.191266, 0.191266, 0.167568};

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

enum class Kind { Izz, B, Mass };

struct DynParam {
  Kind kind;
  std::vector<int> links;
};

double linkValue(const Link& L, Kind k) {
  switch (k) {
    case Kind::Izz: return L.inertia(2, 2);
    case Kind::B: return L.length - L.com.x();
    case Kind::Mass: return L.mass;
  }
  return kNaN;
}

void setLinkValue(Link& L, Kind k, double v) {
  switch (k) {
    case Kind::Izz: L.inertia(2, 2) = v; break;
    case Kind::B: L.com.x() = L.length - v; break;
    case Kind::Mass: L.mass = v; break;
  }
}

// The value of a parameter in `tb` when all its links agree, else NaN.
double uniformValue(const Testbed& tb, const DynParam& p, const std::vector<std::string>& names) {
  double v = kNaN;
  for (const std::string& n : names) {
    const int i = tb.linkIndex(n);
    if (i < 0) return kNaN;
    const double x = linkValue(tb.links[static_cast<std::size_t>(i)], p.kind);
    if (std::isnan(v))
      v = x;
    else if (std::abs(x - v) > 1e-12)
      return kNaN;
  }
  return v;
}

}  // namespace

Pose2d predictManeuver(const Testbed& tb, const Maneuver& m, const dyn::Dopri5Options& ode) {
  const dyn::Model model(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  const Eigen::VectorXd q0 = m.q_before, dq = m.q_after - m.q_before;
  // Joints linear in time over [0, 1] s: the end pose does not depend on the timing.
  const dyn::FunctionTrajectory traj(
      model.n, [&](double t, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> qd) {
        q = q0 + t * dq;
        qd = dq;
      });
  dyn::DriftOptions opt;
  opt.dof = dyn::BaseDof::Planar;
  opt.attitude = dyn::AttitudeMode::Propagated;
  opt.ode = ode;
  dyn::DriftPropagator prop(model, traj, opt);
  // Base CoM from the marker: p_B = p_marker - R(theta) m_xy.
  const Eigen::Vector2d m_xy = tb.base.marker.head<2>();
  const double th0 = m.base_before[2];
  const Eigen::Rotation2Dd R0(th0);
  const Eigen::Vector2d pB0 = m.base_before.head<2>() - R0 * m_xy;
  const dyn::BasePose pose0 = dyn::planarPose(pB0.x(), pB0.y(), th0, tb.base.com_height);
  const std::vector<dyn::DriftSample> s = prop.run(0.0, pose0, th0, dyn::Vec6::Zero(), {1.0});
  const double th1 = s.back().yaw;
  const Eigen::Vector2d pB1 = s.back().pose.p_I_B.head<2>();
  const Eigen::Vector2d marker1 = pB1 + Eigen::Rotation2Dd(th1) * m_xy;
  return Pose2d(marker1.x(), marker1.y(), th1);
}

namespace {

const Arm& dynamicArm(const Testbed& tb, const std::string& name) {
  if (name.empty()) {
    if (tb.arms.size() != 1)
      throw InputError(tb.source, 0, "arms", "the testbed has several arms: name one with --arm");
    return tb.arms[0];
  }
  for (const Arm& a : tb.arms)
    if (a.name == name) return a;
  throw InputError(tb.source, 0, "arms", fmt::format("no arm named '{}'", name));
}

// The parameter layout: Izz per link (or one for the arm), b and the masses per link (or the
// inner links grouped, each leaf on its own).
std::vector<DynParam> dynamicLayout(const Testbed& tb, const std::vector<int>& links,
                                    const DynamicOptions& opt) {
  std::vector<std::vector<int>> all_group, b_groups;
  if (opt.group == Group::Thesis) {
    all_group = {links};
    std::vector<int> inner;
    for (int i : links)
      if (tb.links[static_cast<std::size_t>(i)].isLeaf())
        b_groups.push_back({i});
      else
        inner.push_back(i);
    if (!inner.empty()) b_groups.insert(b_groups.begin(), inner);
  } else {
    for (int i : links) all_group.push_back({i});
    b_groups = all_group;
  }
  std::vector<DynParam> layout;
  for (const auto& g : all_group) layout.push_back({Kind::Izz, g});
  for (const auto& g : b_groups) layout.push_back({Kind::B, g});
  if (opt.masses)
    for (const auto& g : b_groups) layout.push_back({Kind::Mass, g});
  return layout;
}

// One parameter of the layout, started at the mean of its links' values in `tb`.
Parameter dynamicParameter(const Testbed& tb, const DynParam& d, const std::vector<int>& links,
                           const Testbed* truth) {
  const bool thesis4 = links.size() == 4;
  Parameter p;
  std::vector<std::string> names;
  std::string list;
  double sum = 0;
  for (int i : d.links) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    names.push_back(L.name);
    list += fmt::format("{}{}", list.empty() ? "" : ",", L.name);
    sum += linkValue(L, d.kind);
  }
  const char* stem = d.kind == Kind::Izz ? "Izz" : d.kind == Kind::B ? "b" : "mass";
  p.name = fmt::format("{}[{}]", stem, list);
  p.unit = d.kind == Kind::Izz ? "kg m^2" : d.kind == Kind::B ? "m" : "kg";
  p.links = d.links;
  p.initial = sum / static_cast<double>(d.links.size());
  p.scale = std::abs(p.initial);
  if (truth) p.truth = uniformValue(*truth, d, names);
  if (thesis4 && d.kind == Kind::Izz) p.thesis = kThesisIzz;
  if (thesis4 && d.kind == Kind::B) {
    double v = kNaN;
    for (int i : d.links) {
      const auto pos = std::find(links.begin(), links.end(), i) - links.begin();
      const double t = kThesisB[pos];
      v = (std::isnan(v) || v == t) ? t : kNaN;
      if (std::isnan(v)) break;
    }
    p.thesis = v;
  }
  return p;
}

// Residuals of every maneuver at the estimate [m, rad].
void maneuverResiduals(CalibrationReport& rep, const Testbed& est, const ManeuverSet& maneuvers,
                       const DynamicOptions& opt) {
  std::vector<double> pos, ang;
  for (const Maneuver& m : maneuvers.maneuvers) {
    const Pose2d pred = predictManeuver(est, m, opt.ode);
    pos.push_back(std::hypot(m.base_after[0] - pred[0], m.base_after[1] - pred[1]));
    ang.push_back(wrap(m.base_after[2] - pred[2]));
  }
  rep.position = residualStats(pos);
  rep.angle = residualStats(ang);
}

// Write back the determined parameters only; the others are named in a note.
void dynamicEdits(const Testbed& tb, const std::vector<DynParam>& layout, DynamicResult& res) {
  CalibrationReport& rep = res.report;
  std::vector<std::string> kept;
  for (std::size_t j = 0; j < layout.size(); ++j) {
    const Parameter& q = rep.params[j];
    if (!q.determined) {
      kept.push_back(q.name);
      continue;
    }
    for (int i : layout[j].links) {
      const Link& L = tb.links[static_cast<std::size_t>(i)];
      auto it = std::find_if(res.edits.links.begin(), res.edits.links.end(),
                             [&](const LinkEdit& e) { return e.name == L.name; });
      if (it == res.edits.links.end()) {
        res.edits.links.push_back(LinkEdit{L.name, {}, {}, {}, {}, {}});
        it = res.edits.links.end() - 1;
      }
      if (layout[j].kind == Kind::Izz) it->izz = q.estimate;
      if (layout[j].kind == Kind::B) it->com_x = L.length - q.estimate;
      if (layout[j].kind == Kind::Mass) it->mass = q.estimate;
    }
  }
  if (!kept.empty()) {
    std::string s;
    for (const std::string& k : kept) s += fmt::format("{}{}", s.empty() ? "" : ", ", k);
    rep.notes.push_back(fmt::format("not determined, kept at the input values: {}", s));
  }
}

}  // namespace

DynamicResult calibrateDynamic(const Testbed& tb, const ManeuverSet& maneuvers,
                               const DynamicOptions& opt, const Testbed* truth) {
  DynamicResult res;
  CalibrationReport& rep = res.report;
  rep.kind = "dynamic";
  rep.input = maneuvers.file;
  rep.testbed = tb.source;
  rep.prediction =
      "analytic base-drift propagator, planar, attitude propagated, zero momentum "
      "(fssim/dynamics/drift.hpp)";
  rep.derivatives = fmt::format("central differences through the propagator, relative step {:g}",
                                opt.relative_step);
  if (maneuvers.maneuvers.empty())
    throw InputError(maneuvers.file, 0, "", "no maneuvers to calibrate from");

  const std::vector<int>& links = dynamicArm(tb, opt.arm).links;
  const std::vector<DynParam> layout = dynamicLayout(tb, links, opt);
  std::vector<double> x0;
  for (const DynParam& d : layout) {
    rep.params.push_back(dynamicParameter(tb, d, links, truth));
    x0.push_back(rep.params.back().initial);
  }
  const Eigen::VectorXd x_start =
      Eigen::Map<const Eigen::VectorXd>(x0.data(), static_cast<Eigen::Index>(x0.size()));
  rep.observations = static_cast<int>(maneuvers.maneuvers.size());

  // Residual of one maneuver: measured base pose after minus the prediction, noise-normalized.
  const double isp = 1.0 / opt.solve.sigma_position, isa = 1.0 / opt.solve.sigma_angle;
  auto applied = [&](const double* x) {
    Testbed t = tb;
    for (std::size_t j = 0; j < layout.size(); ++j)
      for (int i : layout[j].links) setLinkValue(t.links[static_cast<std::size_t>(i)], layout[j].kind, x[j]);
    return t;
  };
  const BlockResidual f = [&](const double* x, int block, double* r) {
    const Maneuver& m = maneuvers.maneuvers[static_cast<std::size_t>(block)];
    Pose2d pred;
    try {
      pred = predictManeuver(applied(x), m, opt.ode);
    } catch (const std::exception&) {
      return false;  // non-physical parameters (the model refuses them)
    }
    r[0] = (m.base_after[0] - pred[0]) * isp;
    r[1] = (m.base_after[1] - pred[1]) * isp;
    r[2] = wrap(m.base_after[2] - pred[2]) * isa;
    return true;
  };
  const SolveOutcome out = solveNumeric(rep.observations, f, x_start, opt.relative_step, opt.solve);
  out.fillReport(rep);
  if (out.refused) {
    const std::vector<std::string> names = rep.undeterminedNames();
    std::string msg = "the maneuvers cannot determine ";
    for (std::size_t i = 0; i < names.size(); ++i) msg += fmt::format("{}{}", i ? ", " : "", names[i]);
    msg += fmt::format(" (Jacobian rank {} of {}; {} maneuvers give {} residuals). Move every "
                       "joint in turn, or group the parameters (--group thesis)",
                       out.ident_start.rank, x0.size(), rep.observations, out.residuals);
    throw UndeterminedError(msg, names);
  }
  res.x = out.x;
  out.fillEstimates(rep);
  maneuverResiduals(rep, applied(out.x.data()), maneuvers, opt);
  dynamicEdits(tb, layout, res);
  noteRobustLoss(opt.solve, rep);
  return res;
}

DynamicResult calibrateDynamic(const Testbed& tb, const CsvTable& table, const DynamicOptions& opt,
                               const Testbed* truth) {
  std::vector<int> all;
  for (int i = 0; i < tb.numJoints(); ++i) all.push_back(i);
  const ManeuverSet man = isManeuverTable(table) ? readManeuvers(table, tb, all)
                                                 : maneuversFromCaptures(table, tb, all);
  return calibrateDynamic(tb, man, opt, truth);
}

}  // namespace fssim::calib
