#include "fssim/calibrate/table_ident.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fssim/calibrate/least_squares.hpp"
#include "fssim/compare/disturbance_wrenches.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/util/error.hpp"

namespace fssim::calib {

namespace {

constexpr double kMicro = 1e-6;
constexpr int kStateSize = 6;  // x, y, yaw, vx, vy, wz of the base CoM at t = 0
// Propagator tolerance: forward differences at a relative step of 1e-6 see its error as about
// 1e-4 of the derivative (their own truncation error is 1e-6), well below the noise's share.
constexpr double kRtol = 1e-10;
// LM stops when the cost changes by less than this fraction: far below what the noise moves
// (a change of 1e-9 of a cost of m/2 is 1e-9 m/2, against the noise's sqrt(m)).
constexpr double kFunctionTolerance = 1e-9;
// LM iterations of each fit that ranks a degree by held-out error (the final fit runs to
// convergence from the chosen one's estimate).
constexpr int kSelectionIterations = 8;

// Where each parameter sits in x for a field of `degree`.
struct Layout {
  std::vector<std::pair<int, int>> terms;  // (i, j), degree 1 .. d
  int drag_base = 0, drag_link = 0, k = 0, c = 0, ax = -1, ay = -1, izz = 0, size = 0;
  Layout(int degree, bool anchor) {
    for (int d = 1; d <= degree; ++d)
      for (int i = d; i >= 0; --i) terms.emplace_back(i, d - i);
    int at = static_cast<int>(terms.size());
    drag_base = at++;
    drag_link = at++;
    k = at++;
    c = at++;
    if (anchor) {
      ax = at++;
      ay = at++;
    }
    izz = at++;
    size = at;
  }
};

// The parameters of x; what x does not hold (the tube's attach point, a measured anchor) from
// `start`.
TableIdentParams paramsOf(const Layout& L, const double* x, const TableIdentOptions& opt,
                          const TableIdentParams& start) {
  TableIdentParams p = start;
  p.field.terms.clear();
  p.field.origin = opt.origin;
  p.field.scale = opt.scale;
  for (std::size_t t = 0; t < L.terms.size(); ++t)
    p.field.terms.push_back({L.terms[t].first, L.terms[t].second, x[t] * kMicro});
  p.drag_base = x[L.drag_base];
  p.drag_link = x[L.drag_link];
  p.tube.stiffness = x[L.k];
  p.tube.damping = x[L.c];
  if (L.ax >= 0) p.tube.anchor = Eigen::Vector2d(x[L.ax], x[L.ay]);
  p.base_izz = x[L.izz];
  return p;
}

Eigen::VectorXd xOf(const Layout& L, const TableIdentParams& p) {
  Eigen::VectorXd x = Eigen::VectorXd::Zero(L.size);
  for (std::size_t t = 0; t < L.terms.size(); ++t)
    for (const devices::TableTerm& f : p.field.terms)
      if (f.i == L.terms[t].first && f.j == L.terms[t].second) x[t] = f.c / kMicro;
  x[L.drag_base] = p.drag_base;
  x[L.drag_link] = p.drag_link;
  x[L.k] = p.tube.stiffness;
  x[L.c] = p.tube.damping;
  if (L.ax >= 0) {
    x[L.ax] = p.tube.anchor.x();
    x[L.ay] = p.tube.anchor.y();
  }
  x[L.izz] = p.base_izz;
  return x;
}

std::vector<std::string> namesOf(const Layout& L) {
  std::vector<std::string> n;
  for (const auto& [i, j] : L.terms) n.push_back(fmt::format("field.x{}y{} [um]", i, j));
  for (const char* s : {"drag.base_pad [N s/m]", "drag.link_pad [N s/m]", "tube.stiffness [N/m]",
                        "tube.damping [N s/m]"})
    n.emplace_back(s);
  if (L.ax >= 0) {
    n.emplace_back("tube.anchor.x [m]");
    n.emplace_back("tube.anchor.y [m]");
  }
  n.emplace_back("base.Izz [kg m^2]");
  return n;
}

// Initial state from the first samples: the CoM pose under the first marker pose, the velocity
// of the marker over the first second.
Eigen::Matrix<double, kStateSize, 1> startState(const Testbed& tb, const CoastingRun& r) {
  Eigen::Matrix<double, kStateSize, 1> s = Eigen::Matrix<double, kStateSize, 1>::Zero();
  const Eigen::Vector3d& m0 = r.marker.front();
  const Eigen::Vector2d off = Eigen::Rotation2Dd(m0.z()) * tb.base.marker.head<2>();
  s << m0.x() - off.x(), m0.y() - off.y(), m0.z(), 0, 0, 0;
  std::size_t k = 1;
  while (k + 1 < r.t.size() && r.t[k] - r.t[0] < 1.0) ++k;
  if (k < r.t.size() && r.t[k] > r.t[0]) {
    const double dt = r.t[k] - r.t[0];
    s.segment<2>(3) = (r.marker[k] - m0).head<2>() / dt;
    s[5] = std::remainder(r.marker[k].z() - m0.z(), 2.0 * M_PI) / dt;  // across +-pi too
  }
  return s;
}

}  // namespace

devices::DeviceConfig deviceConfigOf(const Testbed& tb, const TableIdentParams& p) {
  devices::DeviceConfig cfg;
  cfg.table = p.field;
  cfg.tube = p.tube;
  devices::PadImperfection base;
  base.target = "base";
  base.drag = p.drag_base;  // a body name gives each of its pads this drag
  cfg.pads.push_back(base);
  for (const Link& L : tb.links) {
    devices::PadImperfection l;
    l.target = L.name;
    l.drag = p.drag_link;
    cfg.pads.push_back(l);
  }
  return cfg;
}

std::vector<Eigen::Vector3d> predictCoasting(const Testbed& tb0, const TableIdentParams& p,
                                             const CoastingRun& run, const double* s) {
  Testbed tb = tb0;
  // Only Izz acts on the planar motion; Ixx, Iyy keep the inertia physical (triangle inequality).
  tb.base.inertia(2, 2) = p.base_izz;
  for (int k : {0, 1}) tb.base.inertia(k, k) = std::max(tb.base.inertia(k, k), p.base_izz);
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  const devices::DisturbanceModel dist(tb, deviceConfigOf(tb, p));
  compare::DisturbanceWrenches w(dist, m);
  const Eigen::VectorXd q = run.q;
  const dyn::FunctionTrajectory held(
      m.n, [&q](double, Eigen::Ref<Eigen::VectorXd> qq, Eigen::Ref<Eigen::VectorXd> qd) {
        qq = q;
        qd.setZero();
      });
  dyn::DriftOptions o;
  o.dof = dyn::BaseDof::Planar;
  o.ode.rtol = kRtol;
  o.ode.atol = 1e-12;
  dyn::DriftPropagator prop(m, held, o, dyn::DriftTerms{{&w}, nullptr});
  const dyn::BasePose pose0 = dyn::planarPose(s[0], s[1], s[2], tb.base.com_height);
  dyn::Vec6 t0 = dyn::Vec6::Zero();
  t0[2] = s[5];
  t0[3] = s[3];
  t0[4] = s[4];
  prop.start(0.0, pose0, s[2], prop.momentum(0.0, pose0, t0));
  std::vector<Eigen::Vector3d> out;
  out.reserve(run.t.size());
  const Eigen::Vector2d mk = tb.base.marker.head<2>();
  for (double t : run.t) {
    const dyn::DriftSample d = t > prop.time() ? prop.advance(t) : prop.advance(prop.time());
    const Eigen::Vector2d pm = d.pose.p_I_B.head<2>() + Eigen::Rotation2Dd(d.yaw) * mk;
    out.emplace_back(pm.x(), pm.y(), d.yaw);
  }
  return out;
}

namespace {

// Noise-normalized residuals of a run: measured - predicted, per sample (x, y, theta).
void runResiduals(const Testbed& tb, const TableIdentParams& p, const CoastingRun& r,
                  const double* s, const TableIdentOptions& opt, double* res) {
  const auto pred = predictCoasting(tb, p, r, s);
  for (std::size_t k = 0; k < pred.size(); ++k) {
    const Eigen::Vector3d d = r.marker[k] - pred[k];
    res[3 * k] = d.x() / opt.sigma_position;
    res[3 * k + 1] = d.y() / opt.sigma_position;
    res[3 * k + 2] = std::remainder(d.z(), 2.0 * M_PI) / opt.sigma_angle;
  }
}

struct Fit {
  SolveOutcome out;
  Layout layout;
};

Fit fitRuns(const Testbed& tb, const std::vector<const CoastingRun*>& runs, int degree,
            const TableIdentParams& start, const TableIdentOptions& opt) {
  Fit f{{}, Layout(degree, opt.estimate_anchor)};
  const Layout& L = f.layout;
  Eigen::VectorXd lower = Eigen::VectorXd::Constant(L.size, -INFINITY);
  for (int i : {L.drag_base, L.drag_link, L.k, L.c}) lower[i] = 0.0;
  lower[L.izz] = 1e-3 * start.base_izz;
  Eigen::MatrixXd s0(static_cast<Eigen::Index>(runs.size()), kStateSize);
  std::vector<int> sizes;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    s0.row(static_cast<Eigen::Index>(r)) = startState(tb, *runs[r]).transpose();
    sizes.push_back(3 * static_cast<int>(runs[r]->t.size()));
  }
  const RunResidual res = [&](const double* x, const double* s, int r, double* out) {
    runResiduals(tb, paramsOf(L, x, opt, start), *runs[static_cast<std::size_t>(r)], s, opt, out);
    return true;
  };
  SolveSettings st;
  st.sigma_position = opt.sigma_position;
  st.sigma_angle = opt.sigma_angle;
  st.max_iterations = opt.max_iterations;
  st.function_tolerance = kFunctionTolerance;
  f.out = solveNumericRuns(res, sizes, xOf(L, start), lower, s0, opt.relative_step, st);
  return f;
}

// RMS position error of a run predicted by `p` from its initial state fitted on its first
// `held_out_fit_s` seconds (the parameters fixed).
double heldOutRms(const Testbed& tb, const TableIdentParams& p, const CoastingRun& run,
                  const TableIdentOptions& opt) {
  CoastingRun head = run;
  std::size_t n = 0;
  while (n < run.t.size() && run.t[n] - run.t[0] <= opt.held_out_fit_s) ++n;
  head.t.resize(std::max<std::size_t>(n, 3));
  head.marker.resize(head.t.size());
  const Eigen::Matrix<double, kStateSize, 1> s0 = startState(tb, head);
  SolveSettings st;
  st.sigma_position = opt.sigma_position;
  st.sigma_angle = opt.sigma_angle;
  st.max_iterations = opt.max_iterations;
  st.function_tolerance = kFunctionTolerance;
  const BlockResidual f = [&](const double* s, int k, double* r) {
    CoastingRun one = head;  // the prediction up to sample k (short: a few seconds)
    one.t.resize(static_cast<std::size_t>(k) + 1);
    one.marker.resize(one.t.size());
    std::vector<double> all(3 * one.t.size());
    runResiduals(tb, p, one, s, opt, all.data());
    std::copy(all.end() - 3, all.end(), r);
    return true;
  };
  const SolveOutcome o = solveNumeric(static_cast<int>(head.t.size()), f, s0, opt.relative_step, st);
  const auto pred = predictCoasting(tb, p, run, o.x.data());
  double ss = 0.0;
  for (std::size_t k = 0; k < pred.size(); ++k)
    ss += (run.marker[k] - pred[k]).head<2>().squaredNorm();
  return std::sqrt(ss / static_cast<double>(pred.size()));
}

}  // namespace

namespace {

// What the campaign could not determine: null directions of the Jacobian, and parameters whose
// standard deviation exceeds 10 % of their scale.
std::vector<std::string> undeterminedOf(const Layout& L, const SolveOutcome& o,
                                        const std::vector<std::string>& names,
                                        const TableIdentParams& start) {
  std::vector<std::string> u;
  for (const auto& dir : o.ident.null_directions) {
    std::string s = "cannot tell apart:";
    for (int i : dir) s += " " + names[static_cast<std::size_t>(i)];
    u.push_back(s);
  }
  if (o.covariance.size() == 0) return u;
  for (int i = 0; i < L.size; ++i) {
    double scale = std::max(std::abs(o.x[i]), 1.0);  // field terms: 1 um
    if (i == L.drag_base || i == L.drag_link || i == L.k || i == L.c)
      scale = std::max(std::abs(o.x[i]), 0.01);
    if (L.ax >= 0 && (i == L.ax || i == L.ay)) scale = 0.1;
    if (i == L.izz) scale = start.base_izz;
    const double sd = std::sqrt(o.covariance(i, i));
    if (sd > 0.1 * scale)
      u.push_back(fmt::format("poorly determined: {} = {:.4g} +- {:.3g}", names[static_cast<std::size_t>(i)],
                              o.x[i], sd));
  }
  return u;
}

void fillTilt(const Layout& L, const SolveOutcome& o, double scale, TableIdentResult& r) {
  const double c10 = o.x[0], c01 = o.x[1];  // the degree-1 terms come first: x1y0, x0y1
  (void)L;
  const double c = std::hypot(c10, c01), k = kMicro / scale;
  r.tilt_angle = std::asin(std::min(1.0, c * k));
  r.tilt_direction = std::atan2(-c01, -c10);
  if (o.covariance.size() == 0 || c == 0.0) return;
  Eigen::Matrix2d J;
  // d(direction)/d(c10, c01) of direction = atan2(-c01, -c10): (-c01, c10) / c^2.
  J << c10 / c * k, c01 / c * k, -c01 / (c * c), c10 / (c * c);
  r.tilt_cov = J * o.covariance.topLeftCorner<2, 2>() * J.transpose();
}

}  // namespace

TableIdentResult identifyTable(const Testbed& tb, const std::vector<CoastingRun>& runs,
                               const TableIdentParams& start, const TableIdentOptions& opt) {
  if (runs.empty()) throw InputError("", 0, "runs", "no coasting run to identify from");
  if (opt.max_degree < 1 || opt.max_degree > devices::kMaxTableDegree)
    throw InputError("", 0, "max_degree",
                     fmt::format("{} is outside 1 to {}", opt.max_degree, devices::kMaxTableDegree));
  for (const CoastingRun& r : runs)
    if (r.t.size() < 3 || r.t.size() != r.marker.size() ||
        r.q.size() != static_cast<Eigen::Index>(tb.links.size()))
      throw InputError("", 0, r.label, "a coasting run needs 3 samples or more and every joint");
  std::vector<const CoastingRun*> train, all;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    all.push_back(&runs[i]);
    if (std::find(opt.held_out.begin(), opt.held_out.end(), static_cast<int>(i)) ==
        opt.held_out.end())
      train.push_back(&runs[i]);
  }
  TableIdentResult res;
  res.degree = opt.max_degree;
  TableIdentParams warm = start;  // the final fit starts from the chosen degree's estimate
  if (!opt.held_out.empty() && opt.max_degree > 1) {
    double best = INFINITY;
    TableIdentOptions sel = opt;  // the selection's fits only rank the degrees
    sel.max_iterations = std::min(opt.max_iterations, kSelectionIterations);
    for (int d = 1; d <= opt.max_degree; ++d) {
      const Fit f = fitRuns(tb, train, d, start, sel);
      res.iterations.push_back(f.out.iterations);
      const TableIdentParams p = paramsOf(f.layout, f.out.x.data(), opt, start);
      double ss = 0.0;
      for (int h : opt.held_out)
        ss += std::pow(heldOutRms(tb, p, runs[static_cast<std::size_t>(h)], opt), 2);
      res.held_out_rms.push_back(std::sqrt(ss / static_cast<double>(opt.held_out.size())));
      if (res.held_out_rms.back() < best) {
        best = res.held_out_rms.back();
        res.degree = d;
        warm = p;
      }
    }
  }
  const Fit f = fitRuns(tb, all, res.degree, warm, opt);
  res.iterations.push_back(f.out.iterations);
  res.names = namesOf(f.layout);
  res.x = f.out.x;
  res.sigma = Eigen::VectorXd::Constant(res.x.size(), NAN);
  if (f.out.covariance.size() > 0) res.sigma = f.out.covariance.diagonal().cwiseSqrt();
  res.estimate = paramsOf(f.layout, f.out.x.data(), opt, start);
  res.ident = f.out.ident;
  res.sigma0 = f.out.sigma0;
  res.converged = f.out.converged;
  res.termination = f.out.termination;
  fillTilt(f.layout, f.out, opt.scale, res);
  res.undetermined = undeterminedOf(f.layout, f.out, res.names, start);
  return res;
}

std::string devicesSnippet(const Testbed& tb, const TableIdentParams& p,
                           const std::string& map_file) {
  std::ostringstream o;
  o << "# identified by fssim calibrate table; paste under the scenario's devices:\n";
  o << "table_map: " << map_file << "\n";
  o << "bearings:\n  pads:\n";
  for (int k = 0; k < static_cast<int>(tb.base.pads.size()); ++k)
    o << fmt::format("    base_pad{}: {{drag: {}}}\n", k, p.drag_base);
  for (const Link& L : tb.links) o << fmt::format("    {}_pad: {{drag: {}}}\n", L.name, p.drag_link);
  o << fmt::format("tube: {{stiffness: {}, damping: {}, anchor: [{}, {}], attach: [{}, {}]}}\n",
                   p.tube.stiffness, p.tube.damping, p.tube.anchor.x(), p.tube.anchor.y(),
                   p.tube.attach.x(), p.tube.attach.y());
  return o.str();
}

}  // namespace fssim::calib
