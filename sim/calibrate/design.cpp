#include "fssim/calibrate/design.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Central-difference step of the design Jacobian [m or rad]: the model is trigonometric in
// the parameters, so the O(h^2) error is ~1e-12 relative.
constexpr double kStep = 1e-6;
// Ridge on the scaled information while the greedy pass has fewer poses than parameters.
constexpr double kRidge = 1e-9;
// A swap counts as an improvement when it beats the criterion by this (relative).
constexpr double kImprove = 1e-9;
// Random campaigns averaged for the "random poses" column.
constexpr int kRandomDraws = 20;
constexpr int kPoseSize = 3;

// Uniform double in [0, 1) from 53 random bits (the same on every standard library).
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Criterion, larger is better: log det of the scaled information (D) or minus the summed
// variances of the joint offsets (A on the offsets). -inf when singular.
double criterion(const Eigen::MatrixXd& M, DesignCriterion c, const std::vector<int>& offsets) {
  const Eigen::LLT<Eigen::MatrixXd> llt(M);
  if (llt.info() != Eigen::Success) return -std::numeric_limits<double>::infinity();
  const Eigen::MatrixXd L = llt.matrixL();
  if (c == DesignCriterion::D) return 2.0 * L.diagonal().array().log().sum();
  double tr = 0.0;
  for (int j : offsets) {
    Eigen::VectorXd e = Eigen::VectorXd::Zero(M.rows());
    e[j] = 1.0;
    tr += e.dot(llt.solve(e));
  }
  return -tr;
}

Eigen::VectorXd roundTo(const Eigen::VectorXd& q, double res) {
  Eigen::VectorXd r(q.size());
  for (Eigen::Index k = 0; k < q.size(); ++k) r[k] = std::round(q[k] / res) * res;
  return r;
}

std::string fmtDeg1(long tenths) {
  return fmt::format("{}{}.{}", tenths < 0 ? "-" : "", std::labs(tenths) / 10,
                     std::labs(tenths) % 10);
}

}  // namespace

DesignCriterion parseCriterion(const std::string& s, const std::string& key) {
  if (s == "d" || s == "D") return DesignCriterion::D;
  if (s == "a-offsets") return DesignCriterion::AOffsets;
  throw InputError("<command line>", 0, key,
                   fmt::format("unknown design criterion '{}' (d or a-offsets)", s));
}

Eigen::MatrixXd poseInformation(const PlanarChain& chain, const Eigen::VectorXd& x,
                                const Eigen::VectorXd& q, const SolveSettings& settings,
                                const BasePoseModel& base) {
  const int p = static_cast<int>(x.size());
  const int nb = base.estimate ? 3 : 0;
  // Jacobian of the noise-normalized residuals in [x, b]: end effector (rows 0-2), measured
  // base pose (rows 3-5, when estimated), by central differences of planarEndEffector.
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(3 + nb, p + nb);
  const double w[3] = {1.0 / settings.sigma_position, 1.0 / settings.sigma_position,
                       1.0 / settings.sigma_angle};
  const double b0[3] = {0.0, 0.0, 0.0};
  for (int j = 0; j < p + nb; ++j) {
    Eigen::VectorXd xp = x, xm = x;
    double bp[3] = {0, 0, 0}, bm[3] = {0, 0, 0};
    if (j < p) {
      xp[j] += kStep;
      xm[j] -= kStep;
    } else {
      bp[j - p] += kStep;
      bm[j - p] -= kStep;
    }
    double ep[3], em[3];
    planarEndEffector(chain, xp.data(), j < p ? b0 : bp, q.data(), ep);
    planarEndEffector(chain, xm.data(), j < p ? b0 : bm, q.data(), em);
    for (int r = 0; r < 3; ++r) J(r, j) = -(ep[r] - em[r]) / (2.0 * kStep) * w[r];
  }
  if (nb) {
    J(3, p) = -1.0 / base.sigma_position;
    J(4, p + 1) = -1.0 / base.sigma_position;
    J(5, p + 2) = -1.0 / base.sigma_angle;
  }
  const Eigen::MatrixXd R = nb ? eliminateNuisance(J, p, kPoseSize) : J;
  return R.transpose() * R;
}

Eigen::MatrixXd predictedCovariance(const PlanarChain& chain, const Eigen::VectorXd& x,
                                    const std::vector<Eigen::VectorXd>& poses,
                                    const SolveSettings& settings, const BasePoseModel& base) {
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(x.size(), x.size());
  for (const Eigen::VectorXd& q : poses) M += poseInformation(chain, x, q, settings, base);
  // Invert in scaled form (columns normalized) so the test of singularity is unit-free.
  const Eigen::VectorXd s = M.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Ms = s.asDiagonal() * M * s.asDiagonal();
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(Ms);
  const Eigen::VectorXd d = ldlt.vectorD();
  if (ldlt.info() != Eigen::Success || d.minCoeff() <= kRankTolerance * d.maxCoeff())
    return Eigen::MatrixXd();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(x.size(), x.size());
  return s.asDiagonal() * ldlt.solve(I) * s.asDiagonal();
}

DesignResult designKinematic(const Testbed& tb, const DesignOptions& opt) {
  DesignResult d;
  Eigen::VectorXd x;
  d.chain = kinematicChain(tb, opt.kin, x, d.params);
  const PlanarChain& c = d.chain;
  const int n = c.size();
  const int p = static_cast<int>(x.size());
  const int N = opt.captures;
  // Each capture leaves 3 residuals once its base pose is marginalized.
  const int need = (p + 2) / 3;
  if (N < need)
    throw InputError("<command line>", 0, "--captures",
                     fmt::format("{} captures cannot determine {} parameters (3 residuals each): "
                                 "give at least {}",
                                 N, p, need));
  if (opt.candidates < N)
    throw InputError(
        "<command line>", 0, "--candidates",
        fmt::format("{} candidates cannot supply {} distinct poses", opt.candidates, N));
  if (!(opt.margin >= 0.0))
    throw InputError("<command line>", 0, "--margin-deg", "the margin must be >= 0");

  // The box: reach (mechanical travel and firmware limit) less the margin, on the grid.
  const double res = opt.resolution;
  d.lower.resize(n);
  d.upper.resize(n);
  for (int k = 0; k < n; ++k) {
    const Link& L = tb.links[static_cast<std::size_t>(c.links[static_cast<std::size_t>(k)])];
    const double fw = L.servo.joint_limit;
    d.lower[k] = std::ceil((std::max(L.lower, -fw) + opt.margin) / res - 1e-9) * res;
    d.upper[k] = std::floor((std::min(L.upper, fw) - opt.margin) / res + 1e-9) * res;
    if (!(d.lower[k] < d.upper[k]))
      throw InputError("<command line>", 0, "--margin-deg",
                       fmt::format("joint {}'s reach [{:.1f}, {:.1f}] deg ({}) leaves nothing "
                                   "to design from with a {:.1f} deg margin",
                                   L.name, std::max(L.lower, -fw) / kDeg,
                                   std::min(L.upper, fw) / kDeg, tb.source, opt.margin / kDeg));
  }

  // Candidates: the box's corners and edge midpoints ({lo, 0, hi}^n when 0 is inside, else
  // {lo, hi}^n), then seeded uniform draws.
  std::vector<Eigen::VectorXd> cand;
  std::vector<std::vector<double>> levels(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    levels[static_cast<std::size_t>(k)] = {d.lower[k], d.upper[k]};
    if (d.lower[k] < 0.0 && d.upper[k] > 0.0) levels[static_cast<std::size_t>(k)].push_back(0.0);
  }
  if (n <= 8) {
    std::vector<std::size_t> idx(static_cast<std::size_t>(n), 0);
    for (;;) {
      Eigen::VectorXd q(n);
      for (int k = 0; k < n; ++k)
        q[k] = levels[static_cast<std::size_t>(k)][idx[static_cast<std::size_t>(k)]];
      cand.push_back(q);
      int k = 0;
      while (k < n &&
             ++idx[static_cast<std::size_t>(k)] == levels[static_cast<std::size_t>(k)].size())
        idx[static_cast<std::size_t>(k++)] = 0;
      if (k == n) break;
    }
  }
  std::mt19937_64 rng(opt.seed);
  for (int i = 0; i < opt.candidates; ++i) {
    Eigen::VectorXd q(n);
    for (int k = 0; k < n; ++k)
      q[k] =
          std::clamp(std::round((d.lower[k] + (d.upper[k] - d.lower[k]) * unit(rng)) / res) * res,
                     d.lower[k], d.upper[k]);
    cand.push_back(q);
  }
  d.candidate_count = static_cast<int>(cand.size());

  // Scaled information of every candidate (parameters divided by their scales).
  Eigen::VectorXd scale(p);
  for (int j = 0; j < p; ++j) scale[j] = d.params[static_cast<std::size_t>(j)].scale;
  std::vector<Eigen::MatrixXd> info;
  info.reserve(cand.size());
  for (const Eigen::VectorXd& q : cand)
    info.push_back(scale.asDiagonal() * poseInformation(c, x, q, opt.kin.solve, opt.kin.base) *
                   scale.asDiagonal());
  std::vector<int> offsets;
  for (int k = 0; k < n; ++k)
    if (c.offset_param[static_cast<std::size_t>(k)] >= 0)
      offsets.push_back(c.offset_param[static_cast<std::size_t>(k)]);

  // Greedy: add the candidate that improves the criterion most (ridge while singular).
  const Eigen::MatrixXd ridge = kRidge * Eigen::MatrixXd::Identity(p, p);
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(p, p);
  std::vector<int> chosen;
  std::vector<bool> used(cand.size(), false);
  for (int i = 0; i < N; ++i) {
    int best = -1;
    double best_v = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < cand.size(); ++j) {
      if (used[j]) continue;
      const double v = criterion(M + info[j] + ridge, opt.criterion, offsets);
      if (best < 0 || v > best_v) {
        best = static_cast<int>(j);
        best_v = v;
      }
    }
    chosen.push_back(best);
    used[static_cast<std::size_t>(best)] = true;
    M += info[static_cast<std::size_t>(best)];
  }

  // Fedorov exchange: swap a chosen pose for the candidate that improves the criterion most,
  // pose by pose, until a pass improves nothing.
  double current = criterion(M, opt.criterion, offsets);
  for (int pass = 0; pass < opt.max_exchange_passes; ++pass) {
    bool improved = false;
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      const Eigen::MatrixXd M_out = M - info[static_cast<std::size_t>(chosen[i])];
      int best = -1;
      double best_v = current + kImprove * std::max(1.0, std::abs(current));
      for (std::size_t j = 0; j < cand.size(); ++j) {
        if (used[j]) continue;
        const double v = criterion(M_out + info[j], opt.criterion, offsets);
        if (v > best_v) {
          best = static_cast<int>(j);
          best_v = v;
        }
      }
      if (best < 0) continue;
      used[static_cast<std::size_t>(chosen[i])] = false;
      used[static_cast<std::size_t>(best)] = true;
      chosen[i] = best;
      M = M_out + info[static_cast<std::size_t>(best)];
      current = best_v;
      improved = true;
      ++d.exchanges;
    }
    if (!improved) break;
  }

  for (int j : chosen) d.poses.push_back(cand[static_cast<std::size_t>(j)]);
  d.covariance = predictedCovariance(c, x, d.poses, opt.kin.solve, opt.kin.base);
  if (d.covariance.size() == 0)
    throw InputError("<command line>", 0, "--captures",
                     fmt::format("no {} poses within the reach determine every parameter", N));
  d.sigma = d.covariance.diagonal().cwiseSqrt();
  d.log_det = criterion(M, DesignCriterion::D, offsets);
  // The typical random campaign of the same size, for comparison.
  d.random_sigma = Eigen::VectorXd::Zero(p);
  int counted = 0;
  for (int r = 0; r < kRandomDraws; ++r) {
    const Eigen::MatrixXd C = predictedCovariance(
        c, x, randomPoses(d, N, opt.seed + 1000u + static_cast<unsigned>(r), res), opt.kin.solve,
        opt.kin.base);
    if (C.size() == 0) continue;
    d.random_sigma += C.diagonal().cwiseSqrt();
    ++counted;
  }
  if (counted) d.random_sigma /= counted;
  return d;
}

std::vector<Eigen::VectorXd> randomPoses(const DesignResult& d, int count, unsigned seed,
                                         double resolution) {
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < count; ++i) {
    Eigen::VectorXd q(d.lower.size());
    for (Eigen::Index k = 0; k < q.size(); ++k)
      q[k] = d.lower[k] + (d.upper[k] - d.lower[k]) * unit(rng);
    out.push_back(roundTo(q, resolution).cwiseMax(d.lower).cwiseMin(d.upper));
  }
  return out;
}

std::vector<Eigen::VectorXd> visitingOrder(const std::vector<Eigen::VectorXd>& poses) {
  std::vector<Eigen::VectorXd> out;
  if (poses.empty()) return out;
  std::vector<bool> done(poses.size(), false);
  Eigen::VectorXd at = Eigen::VectorXd::Zero(poses[0].size());
  // Nearest next pose by the summed joint travel (the joints move in turn).
  for (std::size_t i = 0; i < poses.size(); ++i) {
    std::size_t best = poses.size();
    double best_d = 0.0;
    for (std::size_t j = 0; j < poses.size(); ++j) {
      if (done[j]) continue;
      const double dist = (poses[j] - at).lpNorm<1>();
      if (best == poses.size() || dist < best_d) {
        best = j;
        best_d = dist;
      }
    }
    done[best] = true;
    at = poses[best];
    out.push_back(at);
  }
  return out;
}

std::string designScenarioYaml(const Testbed& tb, const DesignResult& d,
                               const DesignScenarioOptions& opt, double* duration) {
  const std::vector<Eigen::VectorXd> order = visitingOrder(d.poses);
  const int n = d.chain.size();
  std::vector<long> at(static_cast<std::size_t>(n), 0);  // planned joint angles [0.1 deg]
  std::string cmds;
  double t = 0.0;  // end of the last move [s]
  for (std::size_t i = 0; i < order.size(); ++i) {
    std::vector<int> moving;
    std::vector<long> to(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      to[static_cast<std::size_t>(k)] = std::lround(order[i][k] / kDeg * 10.0);
      if (to[static_cast<std::size_t>(k)] != at[static_cast<std::size_t>(k)]) moving.push_back(k);
    }
    for (std::size_t m = 0; m < moving.size(); ++m) {
      const int k = moving[m];
      const std::string& name =
          tb.links[static_cast<std::size_t>(d.chain.links[static_cast<std::size_t>(k)])].name;
      const long dist =
          std::labs(to[static_cast<std::size_t>(k)] - at[static_cast<std::size_t>(k)]);
      std::string when;
      if (i == 0 && m == 0) {
        when = "start: 1.0";
        t = 1.0;
      } else {
        const double delay = m == 0 ? 3.0 : 0.3;
        when = fmt::format("delay: {:.1f}", delay);
        t += delay;
      }
      // Cosine profile at peak speed v: T = 2 distance / v.
      t += 2.0 * (static_cast<double>(dist) / 10.0) / opt.speed_deg_s;
      cmds += fmt::format(
          "  - {{type: move, link: {}, {}, to_deg: {}, speed_deg_s: {}, profile: cosine{}}}\n",
          name, when, fmtDeg1(to[static_cast<std::size_t>(k)]), opt.speed_deg_s,
          m + 1 == moving.size() ? ", capture: true" : "");
      at[static_cast<std::size_t>(k)] = to[static_cast<std::size_t>(k)];
    }
  }
  // Room for the last capture at rest (timeout 2.5 s).
  const double dur = std::ceil(t + 3.0);
  if (duration) *duration = dur;

  std::string y;
  y += fmt::format(
      "# Designed kinematic calibration campaign (docs/CALIBRATION.md, \"Experiment design\"):\n"
      "# {} poses chosen for information on the calibration parameters ({}, base poses\n"
      "# marginalized) of {},\n"
      "# within the joints' reach less the margin; each visited by moving the joints in turn,\n"
      "# then a capture at rest (VICON noise as below, plus the telemetry's joint readings).\n"
      "# Poses ordered to shorten the travel.\n",
      order.size(), opt.criterion, opt.design_testbed);
  if (!opt.command.empty()) y += fmt::format("# Written by\n#   {}\n", opt.command);
  y += fmt::format(
      "# Calibrate with\n#   fssim calibrate kinematic out/{}/captures.csv --testbed {}\n",
      opt.name, opt.design_testbed);
  y += fmt::format("name: {}\n", opt.name);
  y += fmt::format("description: {} designed poses of the arm captured at rest with VICON noise\n",
                   order.size());
  y += fmt::format("testbed: {}\n", opt.testbed);
  y += "bearing: ideal\nintegrator: RK4\ntimestep: 0.001\n";
  y += fmt::format("duration: {}\n", dur);
  y += fmt::format("seed: {}\n\n", opt.scenario_seed);
  y += "devices:\n";
  y += fmt::format("  mocap: {{position_sigma: {}, angle_sigma_deg: {}}}\n\n", opt.position_sigma,
                   opt.angle_sigma_deg);
  y += "commands:\n" + cmds + "\n";
  y += "captures:\n  rest: {qvel_tol: 0.001, hold: 0.2, timeout: 2.5}\n\n";
  y += "outputs:\n  telemetry: false\n  state_every: 100      # 10 Hz rows\n";
  return y;
}

std::string designJson(const DesignResult& d, const DesignOptions& opt) {
  nlohmann::json j;
  j["kind"] = "kinematic_design";
  j["criterion"] = opt.criterion == DesignCriterion::D ? "d" : "a-offsets";
  j["captures"] = d.poses.size();
  j["seed"] = opt.seed;
  j["candidates"] = d.candidate_count;
  j["exchanges"] = d.exchanges;
  j["margin_deg"] = opt.margin / kDeg;
  j["base_pose"] = opt.kin.base.estimate ? "estimated" : "measured";
  j["log_det_scaled_information"] = d.log_det;
  nlohmann::json ps = nlohmann::json::array();
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const Parameter& q = d.params[i];
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    ps.push_back({{"name", q.name},
                  {"unit", q.unit},
                  {"initial", q.initial * q.display},
                  {"predicted_sigma", d.sigma[k] * q.display},
                  {"random_sigma", d.random_sigma[k] * q.display}});
  }
  j["parameters"] = ps;
  nlohmann::json poses = nlohmann::json::array();
  for (const Eigen::VectorXd& q : visitingOrder(d.poses)) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < q.size(); ++k)
      row.push_back(static_cast<double>(std::lround(q[k] / kDeg * 10.0)) / 10.0);
    poses.push_back(row);
  }
  j["poses_deg"] = poses;
  j["provenance"] = provenanceJson();
  return j.dump(2) + "\n";
}

std::string formatDesign(const DesignResult& d) {
  std::string s =
      fmt::format("kinematic calibration design: {} poses from {} candidates ({} exchanges)\n",
                  d.poses.size(), d.candidate_count, d.exchanges);
  s += fmt::format("  reach used (deg):");
  for (Eigen::Index k = 0; k < d.lower.size(); ++k)
    s += fmt::format(" [{:.1f}, {:.1f}]", d.lower[k] / kDeg, d.upper[k] / kDeg);
  s += "\n";
  s += fmt::format("  {:<24} {:>6} {:>14} {:>16} {:>16}\n", "parameter", "unit", "initial",
                   "predicted sigma", "random sigma");
  for (std::size_t i = 0; i < d.params.size(); ++i) {
    const Parameter& q = d.params[i];
    const Eigen::Index k = static_cast<Eigen::Index>(i);
    s += fmt::format("  {:<24} {:>6} {:>14.6f} {:>16.6f} {:>16.6f}\n", q.name, q.unit,
                     q.initial * q.display, d.sigma[k] * q.display, d.random_sigma[k] * q.display);
  }
  s += fmt::format(
      "  (sigma0 = 1; random: mean over {} campaigns of as many uniform poses in the same "
      "reach)\n",
      kRandomDraws);
  return s;
}

}  // namespace fssim::calib
