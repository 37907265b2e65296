#include "fssim/calibrate/report.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {
// A null-space direction involves the parameters whose component exceeds this.
constexpr double kNullComponent = 0.1;

std::string joinNames(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& n : v) s += fmt::format("{}{}", s.empty() ? "" : ", ", n);
  return s;
}

// A value in the parameter's shown unit, or "-" when absent.
std::string shown(const Parameter& p, double v) {
  if (!std::isfinite(v)) return "-";
  return fmt::format("{:.6f}", v * p.display);
}

nlohmann::json jsonNumber(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
}  // namespace

Group parseGroup(const std::string& s) {
  if (s == "thesis") return Group::Thesis;
  if (s == "per-link") return Group::PerLink;
  throw InputError("--group", 0, "", fmt::format("unknown grouping '{}' (thesis, per-link)", s));
}

RobustLoss parseRobust(const std::string& s) {
  RobustLoss r;
  if (s.empty()) return r;
  const auto colon = s.find(':');
  r.kind = s.substr(0, colon);
  if (r.kind != "huber" && r.kind != "cauchy")
    throw InputError("--robust", 0, "",
                     fmt::format("unknown loss '{}' (huber:SCALE, cauchy:SCALE)", r.kind));
  if (colon == std::string::npos)
    throw InputError("--robust", 0, "", fmt::format("'{}' needs a scale, e.g. {}:3", s, r.kind));
  std::size_t used = 0;
  try {
    r.scale = std::stod(s.substr(colon + 1), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != s.size() - colon - 1 || !(r.scale > 0) || !std::isfinite(r.scale))
    throw InputError("--robust", 0, "", fmt::format("scale in '{}' must be a positive number", s));
  return r;
}

Identifiability analyzeJacobian(const Eigen::MatrixXd& J, double tolerance) {
  Identifiability id;
  const Eigen::Index p = J.cols();
  // Columns the residuals ignore are undetermined on their own; the others are normalized so
  // that the singular values compare parameters of different units.
  Eigen::MatrixXd Jn = J;
  std::vector<int> ignored;
  const double max_col = p > 0 ? J.colwise().norm().maxCoeff() : 0.0;
  for (Eigen::Index j = 0; j < p; ++j) {
    const double nj = J.col(j).norm();
    if (!(nj > 1e-14 * max_col) || !(nj > 0)) {
      ignored.push_back(static_cast<int>(j));
      Jn.col(j).setZero();
    } else {
      Jn.col(j) /= nj;
    }
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(Jn, Eigen::ComputeFullV);
  Eigen::VectorXd s = Eigen::VectorXd::Zero(p);
  s.head(svd.singularValues().size()) = svd.singularValues();
  id.singular_values = s;
  const double smax = p > 0 ? s[0] : 0.0;
  id.rank = 0;
  for (Eigen::Index k = 0; k < p; ++k)
    if (s[k] > tolerance * smax) ++id.rank;
  id.condition =
      (p > 0 && s[p - 1] > 0) ? smax / s[p - 1] : std::numeric_limits<double>::infinity();
  for (int j : ignored) id.null_directions.push_back({j});
  for (Eigen::Index k = id.rank; k < p; ++k) {
    const Eigen::VectorXd v = svd.matrixV().col(k);
    std::vector<int> involved;
    for (Eigen::Index j = 0; j < p; ++j)
      if (std::abs(v[j]) > kNullComponent &&
          std::find(ignored.begin(), ignored.end(), j) == ignored.end())
        involved.push_back(static_cast<int>(j));
    if (!involved.empty()) id.null_directions.push_back(involved);
  }
  return id;
}

ResidualStats residualStats(const std::vector<double>& r) {
  ResidualStats st;
  if (r.empty()) return st;
  double sum = 0, mx = 0;
  for (double v : r) {
    sum += v;
    mx = std::max(mx, std::abs(v));
  }
  st.mean = sum / static_cast<double>(r.size());
  double ss = 0;
  for (double v : r) ss += (v - st.mean) * (v - st.mean);
  st.std = r.size() > 1 ? std::sqrt(ss / static_cast<double>(r.size() - 1)) : 0.0;
  st.max_abs = mx;
  return st;
}

int flagOutliers(std::vector<ObservationResidual>& r) {
  if (r.empty()) return 0;
  std::vector<double> e;
  for (const ObservationResidual& o : r) e.push_back(o.normalized);
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
  const double median = e[e.size() / 2];
  int n = 0;
  for (ObservationResidual& o : r) {
    o.outlier = o.normalized > kOutlierSigmas && o.normalized > kOutlierFactor * median;
    n += o.outlier;
  }
  return n;
}

std::vector<std::string> CalibrationReport::undeterminedNames() const {
  std::vector<bool> in(params.size(), false);
  for (const auto& d : ident.null_directions)
    for (int j : d) in[static_cast<std::size_t>(j)] = true;
  std::vector<std::string> names;
  for (std::size_t j = 0; j < params.size(); ++j)
    if (in[j]) names.push_back(params[j].name);
  return names;
}

std::string formatReport(const CalibrationReport& r) {
  std::string s;
  s += fmt::format("{} calibration of {} from {}: {} {}, {} residuals, {} parameters\n", r.kind,
                   r.testbed, r.input, r.observations,
                   r.kind == "kinematic" ? "captures" : "maneuvers", r.residuals, r.params.size());
  s += fmt::format("  prediction: {}\n  derivatives: {}\n", r.prediction, r.derivatives);
  s += fmt::format("  solver: {} after {} iterations ({}), residual sigma0 {:.4g} noise sigmas\n",
                   r.converged ? "converged" : "NOT converged", r.iterations, r.termination,
                   r.sigma0);
  s += fmt::format("  {:<24} {:>7} {:>12} {:>12} {:>11} {:>12} {:>8} {:>12}  {}\n", "parameter",
                   "unit", "initial", "estimate", "std dev", "truth", "err/sd", "thesis",
                   "determined");
  for (const Parameter& p : r.params) {
    const double z =
        (std::isfinite(p.truth) && p.sigma > 0) ? (p.estimate - p.truth) / p.sigma : kNaN;
    s += fmt::format("  {:<24} {:>7} {:>12} {:>12} {:>11} {:>12} {:>8} {:>12}  {}\n", p.name,
                     p.unit, shown(p, p.initial), shown(p, p.estimate), shown(p, p.sigma),
                     shown(p, p.truth), std::isfinite(z) ? fmt::format("{:.2f}", z) : "-",
                     shown(p, p.thesis), p.determined ? "yes" : "NO");
  }
  s += fmt::format("  position residuals [m]: mean {:.6f}, std {:.6f}, max {:.6f}\n",
                   r.position.mean, r.position.std, r.position.max_abs);
  s += fmt::format("  angle residuals [deg]: mean {:.6f}, std {:.6f}, max {:.6f}\n",
                   r.angle.mean * 180 / M_PI, r.angle.std * 180 / M_PI,
                   r.angle.max_abs * 180 / M_PI);
  if (r.nuisance > 0)
    s += fmt::format(
        "  base poses estimated ({} nuisance parameters), minus measured: position "
        "mean {:.6f} m, max {:.6f} m; angle std {:.6f} deg, max {:.6f} deg\n",
        r.nuisance, r.base_position.mean, r.base_position.max_abs, r.base_angle.std * 180 / M_PI,
        r.base_angle.max_abs * 180 / M_PI);
  else if (!r.base_pose.empty())
    s += fmt::format("  base poses: {} (taken as exact)\n", r.base_pose);
  std::string sv;
  for (Eigen::Index k = 0; k < r.ident.singular_values.size(); ++k)
    sv += fmt::format("{}{:.3g}", k ? " " : "", r.ident.singular_values[k]);
  s += fmt::format("  identifiability: rank {} of {}, condition {:.3g}; singular values {}\n",
                   r.ident.rank, r.params.size(), r.ident.condition, sv);
  for (const auto& d : r.ident.null_directions) {
    std::vector<std::string> names;
    for (int j : d) names.push_back(r.params[static_cast<std::size_t>(j)].name);
    s += "  cannot tell apart: " + joinNames(names) + "\n";
  }
  // Strongly correlated pairs: determined, but mostly as a combination.
  for (Eigen::Index i = 0; i < r.ident.correlation.rows(); ++i)
    for (Eigen::Index j = i + 1; j < r.ident.correlation.cols(); ++j)
      if (std::abs(r.ident.correlation(i, j)) > 0.95)
        s += fmt::format("  correlated {:+.3f}: {} and {}\n", r.ident.correlation(i, j),
                         r.params[static_cast<std::size_t>(i)].name,
                         r.params[static_cast<std::size_t>(j)].name);
  for (const std::string& n : r.notes) s += "  note: " + n + "\n";
  return s;
}

std::string reportJson(const CalibrationReport& r) {
  nlohmann::ordered_json j;
  j["kind"] = r.kind;
  j["input"] = r.input;
  j["testbed"] = r.testbed;
  if (!r.truth_file.empty()) j["truth"] = r.truth_file;
  j["prediction"] = r.prediction;
  j["derivatives"] = r.derivatives;
  j["observations"] = r.observations;
  j["residuals"] = r.residuals;
  j["solver"] = {{"converged", r.converged},
                 {"iterations", r.iterations},
                 {"termination", r.termination},
                 {"sigma0", jsonNumber(r.sigma0)}};
  nlohmann::ordered_json ps = nlohmann::ordered_json::array();
  for (const Parameter& p : r.params) {
    nlohmann::ordered_json e;
    e["name"] = p.name;
    e["si_unit"] = p.unit == "deg" ? "rad" : p.unit;
    e["initial"] = jsonNumber(p.initial);
    e["estimate"] = jsonNumber(p.estimate);
    e["sigma"] = jsonNumber(p.sigma);
    e["truth"] = jsonNumber(p.truth);
    e["thesis"] = jsonNumber(p.thesis);
    e["determined"] = p.determined;
    ps.push_back(e);
  }
  j["parameters"] = ps;
  j["position_residual_m"] = {{"mean", jsonNumber(r.position.mean)},
                              {"std", jsonNumber(r.position.std)},
                              {"max", jsonNumber(r.position.max_abs)}};
  j["angle_residual_rad"] = {{"mean", jsonNumber(r.angle.mean)},
                             {"std", jsonNumber(r.angle.std)},
                             {"max", jsonNumber(r.angle.max_abs)}};
  if (!r.base_pose.empty()) {
    j["base_pose"] = r.base_pose;
    j["nuisance_parameters"] = r.nuisance;
    if (r.nuisance > 0) {
      j["base_correction_position_m"] = {{"mean", jsonNumber(r.base_position.mean)},
                                         {"std", jsonNumber(r.base_position.std)},
                                         {"max", jsonNumber(r.base_position.max_abs)}};
      j["base_correction_angle_rad"] = {{"mean", jsonNumber(r.base_angle.mean)},
                                        {"std", jsonNumber(r.base_angle.std)},
                                        {"max", jsonNumber(r.base_angle.max_abs)}};
    }
  }
  nlohmann::ordered_json id;
  id["rank"] = r.ident.rank;
  id["condition"] = jsonNumber(r.ident.condition);
  std::vector<double> sv(r.ident.singular_values.data(),
                         r.ident.singular_values.data() + r.ident.singular_values.size());
  id["singular_values"] = sv;
  nlohmann::ordered_json nd = nlohmann::ordered_json::array();
  for (const auto& d : r.ident.null_directions) {
    std::vector<std::string> names;
    for (int k : d) names.push_back(r.params[static_cast<std::size_t>(k)].name);
    nd.push_back(names);
  }
  id["cannot_tell_apart"] = nd;
  j["identifiability"] = id;
  if (!r.per_observation.empty()) {
    nlohmann::ordered_json po = nlohmann::ordered_json::array();
    for (const ObservationResidual& o : r.per_observation)
      po.push_back({{"line", o.line},
                    {"position_m", jsonNumber(o.position)},
                    {"angle_rad", jsonNumber(o.angle)},
                    {"normalized", jsonNumber(o.normalized)},
                    {"outlier", o.outlier}});
    j["per_capture"] = po;
  }
  j["notes"] = r.notes;
  return j.dump(2) + "\n";
}

}  // namespace fssim::calib
