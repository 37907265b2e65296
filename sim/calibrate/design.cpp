#include "fssim/calibrate/design.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "fssim/model/yaml_util.hpp"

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

namespace {

void checkDesignInput(const DesignOptions& opt, int p) {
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
}

// The box: reach (mechanical travel and firmware limit) less the margin, on the grid.
void reachBox(const Testbed& tb, const DesignOptions& opt, DesignResult& d) {
  const PlanarChain& c = d.chain;
  const int n = c.size();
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
}

// Candidates: the box's corners and edge midpoints ({lo, 0, hi}^n when 0 is inside, else
// {lo, hi}^n), then seeded uniform draws.
std::vector<Eigen::VectorXd> candidatePoses(const DesignResult& d, const DesignOptions& opt) {
  const int n = static_cast<int>(d.lower.size());
  const double res = opt.resolution;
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
  return cand;
}

// The poses chosen among the candidates, with their summed scaled information M.
struct Selection {
  std::vector<int> chosen;
  std::vector<bool> used;
  Eigen::MatrixXd M;
};

// Greedy: add the candidate that improves the criterion most (ridge while singular).
Selection greedy(const std::vector<Eigen::MatrixXd>& info, int N, DesignCriterion crit,
                 const std::vector<int>& offsets) {
  const Eigen::Index p = info.empty() ? 0 : info[0].rows();
  const Eigen::MatrixXd ridge = kRidge * Eigen::MatrixXd::Identity(p, p);
  Selection s{{}, std::vector<bool>(info.size(), false), Eigen::MatrixXd::Zero(p, p)};
  for (int i = 0; i < N; ++i) {
    int best = -1;
    double best_v = -std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < info.size(); ++j) {
      if (s.used[j]) continue;
      const double v = criterion(s.M + info[j] + ridge, crit, offsets);
      if (best < 0 || v > best_v) {
        best = static_cast<int>(j);
        best_v = v;
      }
    }
    s.chosen.push_back(best);
    s.used[static_cast<std::size_t>(best)] = true;
    s.M += info[static_cast<std::size_t>(best)];
  }
  return s;
}

// Fedorov exchange: swap a chosen pose for the candidate that improves the criterion most,
// pose by pose, until a pass improves nothing. Returns the number of swaps.
int exchange(const std::vector<Eigen::MatrixXd>& info, const DesignOptions& opt,
             const std::vector<int>& offsets, Selection& s) {
  int exchanges = 0;
  double current = criterion(s.M, opt.criterion, offsets);
  for (int pass = 0; pass < opt.max_exchange_passes; ++pass) {
    bool improved = false;
    for (std::size_t i = 0; i < s.chosen.size(); ++i) {
      const Eigen::MatrixXd M_out = s.M - info[static_cast<std::size_t>(s.chosen[i])];
      int best = -1;
      double best_v = current + kImprove * std::max(1.0, std::abs(current));
      for (std::size_t j = 0; j < info.size(); ++j) {
        if (s.used[j]) continue;
        const double v = criterion(M_out + info[j], opt.criterion, offsets);
        if (v > best_v) {
          best = static_cast<int>(j);
          best_v = v;
        }
      }
      if (best < 0) continue;
      s.used[static_cast<std::size_t>(s.chosen[i])] = false;
      s.used[static_cast<std::size_t>(best)] = true;
      s.chosen[i] = best;
      s.M = M_out + info[static_cast<std::size_t>(best)];
      current = best_v;
      improved = true;
      ++exchanges;
    }
    if (!improved) break;
  }
  return exchanges;
}

// The typical random campaign of the same size, for comparison: its mean standard deviations.
Eigen::VectorXd randomSigma(const DesignResult& d, const Eigen::VectorXd& x,
                            const DesignOptions& opt) {
  Eigen::VectorXd sigma = Eigen::VectorXd::Zero(x.size());
  int counted = 0;
  for (int r = 0; r < kRandomDraws; ++r) {
    const Eigen::MatrixXd C = predictedCovariance(
        d.chain, x,
        randomPoses(d, opt.captures, opt.seed + 1000u + static_cast<unsigned>(r), opt.resolution),
        opt.kin.solve, opt.kin.base);
    if (C.size() == 0) continue;
    sigma += C.diagonal().cwiseSqrt();
    ++counted;
  }
  if (counted) sigma /= counted;
  return sigma;
}

}  // namespace

DesignResult designKinematic(const Testbed& tb, const DesignOptions& opt) {
  DesignResult d;
  Eigen::VectorXd x;
  d.chain = kinematicChain(tb, opt.kin, x, d.params);
  const PlanarChain& c = d.chain;
  const int n = c.size();
  const int p = static_cast<int>(x.size());
  checkDesignInput(opt, p);
  reachBox(tb, opt, d);
  const std::vector<Eigen::VectorXd> cand = candidatePoses(d, opt);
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

  Selection s = greedy(info, opt.captures, opt.criterion, offsets);
  d.exchanges += exchange(info, opt, offsets, s);
  for (int j : s.chosen) d.poses.push_back(cand[static_cast<std::size_t>(j)]);
  d.covariance = predictedCovariance(c, x, d.poses, opt.kin.solve, opt.kin.base);
  if (d.covariance.size() == 0)
    throw InputError("<command line>", 0, "--captures",
                     fmt::format("no {} poses within the reach determine every parameter",
                                 opt.captures));
  d.sigma = d.covariance.diagonal().cwiseSqrt();
  d.log_det = criterion(s.M, DesignCriterion::D, offsets);
  d.random_sigma = randomSigma(d, x, opt);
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

}  // namespace fssim::calib
