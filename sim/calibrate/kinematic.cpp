#include "fssim/calibrate/kinematic.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;

double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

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


// What the report says of the method, before anything is solved.
void describeKinematic(CalibrationReport& rep, const Testbed& tb, const CaptureSet& captures,
                       const KinematicOptions& opt) {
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
}

std::vector<KinematicObservation> observations(const PlanarChain& c, const CaptureSet& captures) {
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
  return obs;
}

// Why parameters may be undetermined: the residual count and the joints whose readings barely
// change (the usual reason).
std::string whyUndetermined(const Testbed& tb, const PlanarChain& c,
                            const std::vector<KinematicObservation>& obs, const SolveOutcome& out,
                            int p) {
  std::string s = fmt::format("{} captures give {} residuals for {} parameters", obs.size(),
                              out.residuals, p);
  for (int k = 0; k < c.size(); ++k) {
    double lo = 1e300, hi = -1e300;
    for (const KinematicObservation& o : obs) {
      lo = std::min(lo, o.q[static_cast<std::size_t>(k)]);
      hi = std::max(hi, o.q[static_cast<std::size_t>(k)]);
    }
    if (hi - lo < kMovedThreshold)
      s += "; " + fmt::format(
                      "joint {} never moved (readings span {:.3f} deg)",
                      tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])].name,
                      (hi - lo) / kDeg);
  }
  return s;
}

std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += fmt::format("{}{}", i ? ", " : "", names[i]);
  return s;
}

// Throws when a parameter is undetermined at the estimate: outliers named first (they inflate
// sigma0 and with it every standard deviation), then the parameters.
void checkDetermined(const CalibrationReport& rep, const std::string& file, int outliers,
                     const KinematicOptions& opt, const std::string& why) {
  std::vector<std::string> weak;
  for (const Parameter& q : rep.params)
    if (!q.determined) weak.push_back(q.name);
  if (weak.empty()) return;
  if (outliers > 0 && opt.solve.robust.kind.empty()) throw outlierError(rep, file, outliers);
  throw UndeterminedError(
      "the captures are too alike to determine " + joined(weak) +
          fmt::format(" (standard deviation above 10% of the parameter's scale; condition "
                      "{:.3g}; {})",
                      rep.ident.condition, why),
      weak);
}

// Residuals in metres and radians, and how far the estimated base poses moved from the
// measured ones.
void residualFigures(CalibrationReport& rep, const SolveOutcome& out,
                     const std::vector<KinematicObservation>& obs) {
  std::vector<double> pos, ang;
  for (const ObservationResidual& o : rep.per_observation) {
    pos.push_back(o.position);
    ang.push_back(o.angle);
  }
  rep.position = residualStats(pos);
  rep.angle = residualStats(ang);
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
}

// What to write back: per-link overrides and the arm's base_to_joint1.
TestbedEdits kinematicEdits(const Testbed& tb, const PlanarChain& c, const Eigen::VectorXd& x) {
  TestbedEdits edits;
  for (int k = 0; k < c.size(); ++k) {
    LinkEdit e;
    e.name = tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])].name;
    e.length = x[c.length_param[static_cast<std::size_t>(k)]];
    if (c.offset_param[static_cast<std::size_t>(k)] >= 0)
      e.offset = x[c.offset_param[static_cast<std::size_t>(k)]];
    edits.links.push_back(e);
  }
  ArmEdit a;
  a.name = tb.arms[static_cast<std::size_t>(tb.links[static_cast<std::size_t>(c.links[0])].arm)]
               .name;
  a.x = x[c.base_x_param];
  a.y = x[c.base_y_param];
  a.theta = x[c.base_theta_param];
  edits.arms.push_back(a);
  return edits;
}

}  // namespace

KinematicResult calibrateKinematic(const Testbed& tb, const CaptureSet& captures,
                                   const KinematicOptions& opt, const Testbed* truth) {
  KinematicResult res;
  CalibrationReport& rep = res.report;
  Eigen::VectorXd x0;
  res.chain = kinematicChain(tb, opt, x0, rep.params);
  const PlanarChain& c = res.chain;
  const int p = static_cast<int>(x0.size());
  describeKinematic(rep, tb, captures, opt);
  // Truth column: the same parameters described by the truth testbed, when uniform.
  if (truth) kinematicTruth(*truth, opt, rep.params);
  const std::vector<KinematicObservation> obs = observations(c, captures);
  rep.observations = static_cast<int>(obs.size());

  const SolveOutcome out = solveKinematic(c, obs, x0, opt.solve, opt.base);
  out.fillReport(rep);
  rep.base_pose = opt.base.estimate ? "estimated" : "measured";
  rep.nuisance = static_cast<int>(out.base.size());
  const std::string why = whyUndetermined(tb, c, obs, out, p);
  if (out.refused) {
    const std::vector<std::string> names = rep.undeterminedNames();
    throw UndeterminedError(
        "the captures cannot determine " + joined(names) +
            fmt::format(" (Jacobian rank {} of {}: {}). Take captures that move every joint "
                        "over its range, or group the lengths (--group thesis)",
                        out.ident_start.rank, p, why),
        names);
  }
  // Each capture's residual at the estimate (predicted from its measured base pose), with
  // outliers flagged.
  const int outliers = captureResiduals(c, out.x, obs, captures, opt.solve, rep);
  res.x = out.x;
  out.fillEstimates(rep);
  checkDetermined(rep, captures.file, outliers, opt, why);
  residualFigures(rep, out, obs);
  res.base = out.base;
  if (captures.skipped_not_at_rest > 0)
    rep.notes.push_back(
        fmt::format("{} captures not at rest were left out", captures.skipped_not_at_rest));
  const Link& L1 = tb.links[static_cast<std::size_t>(c.links[0])];
  rep.notes.push_back(
      fmt::format("joint {}'s offset is kept at {} deg: base_to_joint1.theta carries it", L1.name,
                  L1.offset / kDeg));
  noteRobustLoss(opt.solve, rep);
  res.edits = kinematicEdits(tb, c, out.x);
  return res;
}

KinematicResult calibrateKinematic(const Testbed& tb, const CsvTable& captures,
                                   const KinematicOptions& opt, const Testbed* truth) {
  const std::vector<int> chain = calibrationChain(tb, opt.arm, opt.ee);
  return calibrateKinematic(tb, readCaptures(captures, tb, chain.back(), chain), opt, truth);
}

}  // namespace fssim::calib
