// The only translation unit of fssim that includes Ceres (see least_squares.hpp).
#include "fssim/calibrate/least_squares.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <memory>
#include <mutex>

namespace fssim::calib {

void SolveOutcome::fillReport(CalibrationReport& rep) const {
  rep.residuals = residuals;
  rep.ident = ident;
  rep.iterations = iterations;
  rep.termination = termination;
  rep.converged = converged;
  rep.sigma0 = sigma0;
}

void SolveOutcome::fillEstimates(CalibrationReport& rep) const {
  for (std::size_t j = 0; j < rep.params.size(); ++j) {
    Parameter& q = rep.params[j];
    const Eigen::Index i = static_cast<Eigen::Index>(j);
    q.estimate = x[i];
    q.sigma = covariance.size() ? std::sqrt(covariance(i, i)) : kNaN;
    q.determined = std::isfinite(q.sigma) && q.sigma < 0.1 * q.scale;
  }
  for (const auto& d : rep.ident.null_directions)
    for (int j : d) rep.params[static_cast<std::size_t>(j)].determined = false;
}

void noteRobustLoss(const SolveSettings& settings, CalibrationReport& rep) {
  if (!settings.robust.kind.empty())
    rep.notes.push_back(fmt::format("robust loss {} at {} noise sigmas", settings.robust.kind,
                                    settings.robust.scale));
}

namespace {

// Kinematic residual of one capture, templated for Ceres Jets: measured end-effector pose
// minus the parametric forward kinematics, angle wrapped, divided by the noise sigmas. The
// base pose is the measured one, or the capture's estimated base pose b (params[1]); then 3
// more residuals follow, the measured base pose as an observation of b (measured minus b,
// divided by the base noise sigmas). One block per capture, so a robust loss weighs the capture
// as a whole: with the loss on two separate blocks, an outlying capture could trade its error
// between them along a direction where both are in the loss's linear part, a flat valley in
// which Levenberg-Marquardt does not converge.
struct KinematicResidual {
  const PlanarChain* chain;
  const KinematicObservation* obs;
  double inv_sigma_position, inv_sigma_angle;
  bool estimated_base;
  double inv_sigma_base_position, inv_sigma_base_angle;

  template <typename T>
  static T wrapped(const T& d) {
    using std::atan2;
    using std::cos;
    using std::sin;
    return atan2(sin(d), cos(d));
  }

  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    T ee[3];
    if (estimated_base)
      planarEndEffector(*chain, params[0], params[1], obs->q.data(), ee);
    else
      planarEndEffector(*chain, params[0], obs->base, obs->q.data(), ee);
    r[0] = (obs->ee[0] - ee[0]) * inv_sigma_position;
    r[1] = (obs->ee[1] - ee[1]) * inv_sigma_position;
    r[2] = wrapped(T(obs->ee[2]) - ee[2]) * inv_sigma_angle;
    if (estimated_base) {
      const T* b = params[1];
      r[3] = (obs->base[0] - b[0]) * inv_sigma_base_position;
      r[4] = (obs->base[1] - b[1]) * inv_sigma_base_position;
      r[5] = wrapped(T(obs->base[2]) - b[2]) * inv_sigma_base_angle;
    }
    return true;
  }
};

// One residual block of a numerically differentiated calibration.
struct NumericResidual {
  const BlockResidual* f;
  int block;
  bool operator()(double const* const* params, double* r) const {
    return (*f)(params[0], block, r);
  }
};

ceres::LossFunction* makeLoss(const RobustLoss& l) {
  if (l.kind == "huber") return new ceres::HuberLoss(l.scale);
  if (l.kind == "cauchy") return new ceres::CauchyLoss(l.scale);
  return nullptr;
}

// Jacobian rows in compressed form: the columns and values of each row's non-zeros.
struct SparseRows {
  int cols = 0;
  std::vector<int> start;  // row r: entries start[r] .. start[r + 1] - 1
  std::vector<int> col;
  std::vector<double> val;
  int rows() const { return static_cast<int>(start.size()) - 1; }
};

// The Jacobian of all residuals at the current parameters (robust loss applied), sparse;
// columns: the parameters `x`, then the nuisance blocks in order.
SparseRows sparseJacobian(ceres::Problem& problem, double* x, const std::vector<double*>& nuisance,
                          double* cost) {
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = 1;
  eo.parameter_blocks = {x};
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), nuisance.begin(), nuisance.end());
  problem.Evaluate(eo, cost, nullptr, nullptr, &crs);
  return {crs.num_cols, std::move(crs.rows), std::move(crs.cols), std::move(crs.values)};
}

// The first p columns of a sparse Jacobian with the nuisance blocks eliminated (see
// eliminateNuisance() in the header): memory and time linear in the number of rows.
Eigen::MatrixXd eliminateSparse(const SparseRows& J, int p, int block) {
  const int m = J.rows();
  const int blocks = (J.cols - p) / block;
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(blocks));
  std::vector<int> free_rows;
  for (int r = 0; r < m; ++r) {
    int owner = -1;
    for (int k = J.start[static_cast<std::size_t>(r)];
         k < J.start[static_cast<std::size_t>(r) + 1] && owner < 0; ++k)
      if (J.col[static_cast<std::size_t>(k)] >= p && J.val[static_cast<std::size_t>(k)] != 0.0)
        owner = (J.col[static_cast<std::size_t>(k)] - p) / block;
    if (owner < 0)
      free_rows.push_back(r);
    else
      rows[static_cast<std::size_t>(owner)].push_back(r);
  }
  // Row r's first p columns into `Jx` row i, its block-b columns into `A` row i.
  auto scatter = [&](int r, int b, Eigen::Index i, Eigen::MatrixXd& Jx, Eigen::MatrixXd* A) {
    for (int k = J.start[static_cast<std::size_t>(r)]; k < J.start[static_cast<std::size_t>(r) + 1];
         ++k) {
      const int c = J.col[static_cast<std::size_t>(k)];
      const double v = J.val[static_cast<std::size_t>(k)];
      if (c < p)
        Jx(i, c) = v;
      else if (A && c >= p + b * block && c < p + (b + 1) * block)
        (*A)(i, c - p - b * block) = v;
    }
  };
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index total = static_cast<Eigen::Index>(free_rows.size());
  for (int b = 0; b < blocks; ++b) {
    const std::vector<int>& rb = rows[static_cast<std::size_t>(b)];
    const Eigen::Index k = static_cast<Eigen::Index>(rb.size());
    if (k == 0) continue;
    Eigen::MatrixXd A = Eigen::MatrixXd::Zero(k, block), Jx = Eigen::MatrixXd::Zero(k, p);
    for (Eigen::Index i = 0; i < k; ++i) scatter(rb[static_cast<std::size_t>(i)], b, i, Jx, &A);
    // Q = [Q1 Q2], Q1 spanning A's columns: Q2^T Jx is what the nuisance cannot absorb.
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::Index rank = qr.rank();
    const Eigen::MatrixXd Q = qr.householderQ();
    parts.push_back(Q.rightCols(k - rank).transpose() * Jx);
    total += k - rank;
  }
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(total, p);
  Eigen::Index at = 0;
  for (int r : free_rows) {
    Eigen::MatrixXd row = Eigen::MatrixXd::Zero(1, p);
    scatter(r, 0, 0, row, nullptr);
    R.row(at++) = row;
  }
  for (const Eigen::MatrixXd& P : parts) {
    R.middleRows(at, P.rows()) = P;
    at += P.rows();
  }
  return R;
}

// (R^T R)^-1 from the SVD of R (full column rank): V S^-2 V^T.
Eigen::MatrixXd inverseNormal(const Eigen::MatrixXd& R) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(R, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const Eigen::MatrixXd& V = svd.matrixV();
  return V * s.cwiseAbs2().cwiseInverse().asDiagonal() * V.transpose();
}

// Ceres logs through glog, whose warnings go to stderr before InitGoogleLogging: fssim reports
// the solver's outcome itself, so Ceres' own log lines are dropped (fatal ones excepted).
void silenceCeresLog() {
  static std::once_flag once;
  std::call_once(once, [] {
    FLAGS_minloglevel = google::GLOG_FATAL;
    FLAGS_logtostderr = false;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
  });
}

// Identifiability at the start, Levenberg-Marquardt, identifiability and covariance at the
// estimate. `x` is the block of the calibration parameters; `nuisance` the blocks (of
// `kPoseSize` values) of the nuisance parameters, marginalized in the identifiability and the
// covariance. `residuals` is the number of residuals net of the nuisance parameters.
constexpr int kPoseSize = 3;

SolveOutcome solveProblem(ceres::Problem& problem, std::vector<double>& x,
                          const std::vector<double*>& nuisance, int residuals,
                          const SolveSettings& settings, int nuisance_size = kPoseSize) {
  SolveOutcome out;
  const int p = static_cast<int>(x.size());
  out.residuals = residuals;
  // The Jacobian of x alone, the nuisance parameters eliminated.
  silenceCeresLog();
  auto jacobian = [&](double* cost) {
    return eliminateSparse(sparseJacobian(problem, x.data(), nuisance, cost), p, nuisance_size);
  };
  double cost = 0;
  out.ident_start = analyzeJacobian(jacobian(&cost), settings.rank_tolerance);
  out.x = Eigen::Map<const Eigen::VectorXd>(x.data(), p);
  if (out.ident_start.rank < p) {
    out.refused = true;
    out.ident = out.ident_start;
    return out;
  }

  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  if (!nuisance.empty()) {
    // Nuisance blocks first: each LM step eliminates them (Schur complement), then solves x.
    so.linear_solver_type = ceres::DENSE_SCHUR;
    auto ordering = std::make_shared<ceres::ParameterBlockOrdering>();
    for (double* b : nuisance) ordering->AddElementToGroup(b, 0);
    ordering->AddElementToGroup(x.data(), 1);
    so.linear_solver_ordering = ordering;
  }
  so.max_num_iterations = settings.max_iterations;
  so.function_tolerance = settings.function_tolerance;
  so.gradient_tolerance = 1e-16;
  so.parameter_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.iterations = static_cast<int>(summary.iterations.size()) - 1;
  out.termination = ceres::TerminationTypeToString(summary.termination_type);
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  out.x = Eigen::Map<const Eigen::VectorXd>(x.data(), p);
  if (!nuisance.empty()) {
    out.base.resize(static_cast<Eigen::Index>(nuisance.size()), nuisance_size);
    for (std::size_t i = 0; i < nuisance.size(); ++i)
      for (int k = 0; k < nuisance_size; ++k)
        out.base(static_cast<Eigen::Index>(i), k) = nuisance[i][k];
  }

  const Eigen::MatrixXd R = jacobian(&cost);
  out.ident = analyzeJacobian(R, settings.rank_tolerance);
  const int dof = residuals - p;
  out.sigma0 = dof > 0 ? std::sqrt(2.0 * cost / dof) : 1.0;
  if (out.ident.rank < p) return out;

  // Covariance of the estimate scaled by the residual variance: the x block of (J^T J)^-1,
  // which is the inverse of the Schur complement of the nuisance block, R^T R. Only p x p
  // work beyond the elimination: no dense matrix of the whole problem.
  out.covariance = inverseNormal(R) * (out.sigma0 * out.sigma0);
  const Eigen::VectorXd sd = out.covariance.diagonal().cwiseSqrt();
  out.ident.correlation = out.covariance.array() / (sd * sd.transpose()).array();
  return out;
}

}  // namespace

Eigen::MatrixXd eliminateNuisance(const Eigen::MatrixXd& J, int p, int block) {
  SparseRows S;
  S.cols = static_cast<int>(J.cols());
  S.start.push_back(0);
  for (Eigen::Index r = 0; r < J.rows(); ++r) {
    for (Eigen::Index c = 0; c < J.cols(); ++c) {
      if (J(r, c) == 0.0) continue;
      S.col.push_back(static_cast<int>(c));
      S.val.push_back(J(r, c));
    }
    S.start.push_back(static_cast<int>(S.col.size()));
  }
  return eliminateSparse(S, p, block);
}

SolveOutcome solveKinematic(const PlanarChain& chain, const std::vector<KinematicObservation>& obs,
                            const Eigen::VectorXd& x0, const SolveSettings& settings,
                            const BasePoseModel& base) {
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  // The estimated base poses start at the measured ones.
  std::vector<double> poses;
  for (const KinematicObservation& o : obs) poses.insert(poses.end(), o.base, o.base + kPoseSize);
  std::vector<double*> nuisance;
  ceres::Problem problem;
  for (std::size_t i = 0; i < obs.size(); ++i) {
    const KinematicObservation& o = obs[i];
    auto* cf = new ceres::DynamicAutoDiffCostFunction<KinematicResidual, 16>(new KinematicResidual{
        &chain, &o, 1.0 / settings.sigma_position, 1.0 / settings.sigma_angle, base.estimate,
        1.0 / base.sigma_position, 1.0 / base.sigma_angle});
    cf->AddParameterBlock(static_cast<int>(x.size()));
    if (!base.estimate) {
      cf->SetNumResiduals(3);
      problem.AddResidualBlock(cf, makeLoss(settings.robust), x.data());
      continue;
    }
    double* b = poses.data() + kPoseSize * i;
    nuisance.push_back(b);
    cf->AddParameterBlock(kPoseSize);
    cf->SetNumResiduals(6);
    problem.AddResidualBlock(cf, makeLoss(settings.robust), {x.data(), b});
  }
  return solveProblem(problem, x, nuisance, 3 * static_cast<int>(obs.size()), settings);
}

SolveOutcome solveNumeric(int blocks, const BlockResidual& f, const Eigen::VectorXd& x0,
                          double relative_step, const SolveSettings& settings) {
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  ceres::Problem problem;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = relative_step;
  for (int b = 0; b < blocks; ++b) {
    auto* cf = new ceres::DynamicNumericDiffCostFunction<NumericResidual, ceres::CENTRAL>(
        new NumericResidual{&f, b}, ceres::TAKE_OWNERSHIP, nd);
    cf->AddParameterBlock(static_cast<int>(x.size()));
    cf->SetNumResiduals(3);
    problem.AddResidualBlock(cf, makeLoss(settings.robust), x.data());
  }
  SolveSettings s = settings;
  s.rank_tolerance = kRankToleranceNumeric;
  return solveProblem(problem, x, {}, 3 * blocks, s);
}

namespace {
struct RunResidualFunctor {
  const RunResidual* f;
  int run;
  bool operator()(double const* const* p, double* r) const { return (*f)(p[0], p[1], run, r); }
};
}  // namespace

SolveOutcome solveNumericRuns(const RunResidual& f, const std::vector<int>& sizes,
                              const Eigen::VectorXd& x0, const Eigen::VectorXd& lower,
                              const Eigen::MatrixXd& nuisance0, double relative_step,
                              const SolveSettings& settings) {
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  const int nb = static_cast<int>(nuisance0.cols());
  std::vector<double> nu(static_cast<std::size_t>(nuisance0.size()));
  for (Eigen::Index i = 0; i < nuisance0.rows(); ++i)
    for (int k = 0; k < nb; ++k) nu[static_cast<std::size_t>(i * nb + k)] = nuisance0(i, k);
  ceres::Problem problem;
  ceres::NumericDiffOptions nd;
  nd.relative_step_size = relative_step;
  std::vector<double*> nuisance;
  int residuals = 0;
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    auto* cf = new ceres::DynamicNumericDiffCostFunction<RunResidualFunctor, ceres::FORWARD>(
        new RunResidualFunctor{&f, static_cast<int>(b)}, ceres::TAKE_OWNERSHIP, nd);
    cf->AddParameterBlock(static_cast<int>(x.size()));
    cf->AddParameterBlock(nb);
    cf->SetNumResiduals(sizes[b]);
    double* n = nu.data() + b * static_cast<std::size_t>(nb);
    nuisance.push_back(n);
    problem.AddResidualBlock(cf, makeLoss(settings.robust), {x.data(), n});
    residuals += sizes[b] - nb;
  }
  for (Eigen::Index i = 0; i < lower.size(); ++i)
    if (std::isfinite(lower[i])) problem.SetParameterLowerBound(x.data(), static_cast<int>(i), lower[i]);
  SolveSettings s = settings;
  s.rank_tolerance = kRankToleranceNumeric;
  return solveProblem(problem, x, nuisance, residuals, s, nb);
}

}  // namespace fssim::calib
