// The only translation unit of fssim that includes Ceres (see least_squares.hpp).
#include "fssim/calibrate/least_squares.hpp"

#include <ceres/ceres.h>

#include <Eigen/QR>
#include <cmath>
#include <memory>

namespace fssim::calib {

void SolveOutcome::fillReport(CalibrationReport& rep) const {
  rep.residuals = residuals;
  rep.ident = ident;
  rep.iterations = iterations;
  rep.termination = termination;
  rep.converged = converged;
  rep.sigma0 = sigma0;
}

namespace {

// Kinematic residual of one capture, templated for Ceres Jets: measured end-effector pose
// minus the parametric forward kinematics, angle wrapped, divided by the noise sigmas. The
// base pose is the measured one, or the capture's estimated base pose (params[1]).
struct KinematicResidual {
  const PlanarChain* chain;
  const KinematicObservation* obs;
  double inv_sigma_position, inv_sigma_angle;
  bool estimated_base;

  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    T ee[3];
    if (estimated_base)
      planarEndEffector(*chain, params[0], params[1], obs->q.data(), ee);
    else
      planarEndEffector(*chain, params[0], obs->base, obs->q.data(), ee);
    r[0] = (obs->ee[0] - ee[0]) * inv_sigma_position;
    r[1] = (obs->ee[1] - ee[1]) * inv_sigma_position;
    const T d = obs->ee[2] - ee[2];
    r[2] = atan2(sin(d), cos(d)) * inv_sigma_angle;
    return true;
  }
};

// The measured base pose as an observation of the capture's estimated base pose b: measured
// minus b, angle wrapped, divided by the base noise sigmas.
struct BasePoseResidual {
  const double* measured;
  double inv_sigma_position, inv_sigma_angle;

  template <typename T>
  bool operator()(const T* b, T* r) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    r[0] = (measured[0] - b[0]) * inv_sigma_position;
    r[1] = (measured[1] - b[1]) * inv_sigma_position;
    const T d = measured[2] - b[2];
    r[2] = atan2(sin(d), cos(d)) * inv_sigma_angle;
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

// Dense Jacobian of all residuals at the current parameters (robust loss applied); columns:
// the parameters `x`, then the nuisance blocks in order.
Eigen::MatrixXd denseJacobian(ceres::Problem& problem, double* x,
                              const std::vector<double*>& nuisance, double* cost) {
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = 1;
  eo.parameter_blocks = {x};
  eo.parameter_blocks.insert(eo.parameter_blocks.end(), nuisance.begin(), nuisance.end());
  problem.Evaluate(eo, cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)];
         k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return J;
}

// Identifiability at the start, Levenberg-Marquardt, identifiability and covariance at the
// estimate. `x` is the block of the calibration parameters; `nuisance` the blocks (of
// `kPoseSize` values) of the nuisance parameters, marginalized in the identifiability and the
// covariance. `residuals` is the number of residuals net of the nuisance parameters.
constexpr int kPoseSize = 3;

SolveOutcome solveProblem(ceres::Problem& problem, std::vector<double>& x,
                          const std::vector<double*>& nuisance, int residuals,
                          const SolveSettings& settings) {
  SolveOutcome out;
  const int p = static_cast<int>(x.size());
  out.residuals = residuals;
  // The Jacobian of x alone, the nuisance parameters eliminated.
  auto jacobian = [&](double* cost) {
    const Eigen::MatrixXd J = denseJacobian(problem, x.data(), nuisance, cost);
    return nuisance.empty() ? J : eliminateNuisance(J, p, kPoseSize);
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
  so.function_tolerance = 1e-16;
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
    out.base.resize(static_cast<Eigen::Index>(nuisance.size()), kPoseSize);
    for (std::size_t i = 0; i < nuisance.size(); ++i)
      for (int k = 0; k < kPoseSize; ++k)
        out.base(static_cast<Eigen::Index>(i), k) = nuisance[i][k];
  }

  out.ident = analyzeJacobian(jacobian(&cost), settings.rank_tolerance);
  const int dof = residuals - p;
  out.sigma0 = dof > 0 ? std::sqrt(2.0 * cost / dof) : 1.0;
  if (out.ident.rank < p) return out;

  // Covariance of the estimate, (J^T J)^-1 scaled by the residual variance; its x block is
  // the covariance of x with the nuisance parameters marginalized.
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks = {{x.data(), x.data()}};
  if (cov.Compute(blocks, &problem)) {
    Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> C(p, p);
    cov.GetCovarianceBlock(x.data(), x.data(), C.data());
    out.covariance = C * (out.sigma0 * out.sigma0);
    const Eigen::VectorXd sd = out.covariance.diagonal().cwiseSqrt();
    out.ident.correlation = out.covariance.array() / (sd * sd.transpose()).array();
  }
  return out;
}

}  // namespace

Eigen::MatrixXd eliminateNuisance(const Eigen::MatrixXd& J, int p, int block) {
  const Eigen::Index m = J.rows();
  const int blocks = static_cast<int>((J.cols() - p) / block);
  // The nuisance block each row sees (-1: none).
  std::vector<int> owner(static_cast<std::size_t>(m), -1);
  std::vector<std::vector<Eigen::Index>> rows(static_cast<std::size_t>(blocks));
  std::vector<Eigen::Index> free_rows;
  for (Eigen::Index r = 0; r < m; ++r) {
    for (int b = 0; b < blocks && owner[static_cast<std::size_t>(r)] < 0; ++b)
      if (J.row(r).segment(p + b * block, block).cwiseAbs().maxCoeff() > 0.0)
        owner[static_cast<std::size_t>(r)] = b;
    if (owner[static_cast<std::size_t>(r)] < 0)
      free_rows.push_back(r);
    else
      rows[static_cast<std::size_t>(owner[static_cast<std::size_t>(r)])].push_back(r);
  }
  std::vector<Eigen::MatrixXd> parts;
  Eigen::Index total = static_cast<Eigen::Index>(free_rows.size());
  for (int b = 0; b < blocks; ++b) {
    const std::vector<Eigen::Index>& rb = rows[static_cast<std::size_t>(b)];
    const Eigen::Index k = static_cast<Eigen::Index>(rb.size());
    if (k == 0) continue;
    Eigen::MatrixXd A(k, block), Jx(k, p);
    for (Eigen::Index i = 0; i < k; ++i) {
      A.row(i) = J.row(rb[static_cast<std::size_t>(i)]).segment(p + b * block, block);
      Jx.row(i) = J.row(rb[static_cast<std::size_t>(i)]).head(p);
    }
    // Q = [Q1 Q2], Q1 spanning A's columns: Q2^T Jx is what the nuisance cannot absorb.
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::Index rank = qr.rank();
    const Eigen::MatrixXd Q = qr.householderQ();
    parts.push_back(Q.rightCols(k - rank).transpose() * Jx);
    total += k - rank;
  }
  Eigen::MatrixXd R(total, p);
  Eigen::Index at = 0;
  for (Eigen::Index r : free_rows) R.row(at++) = J.row(r).head(p);
  for (const Eigen::MatrixXd& P : parts) {
    R.middleRows(at, P.rows()) = P;
    at += P.rows();
  }
  return R;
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
        &chain, &o, 1.0 / settings.sigma_position, 1.0 / settings.sigma_angle, base.estimate});
    cf->AddParameterBlock(static_cast<int>(x.size()));
    cf->SetNumResiduals(3);
    if (!base.estimate) {
      problem.AddResidualBlock(cf, makeLoss(settings.robust), x.data());
      continue;
    }
    double* b = poses.data() + kPoseSize * i;
    nuisance.push_back(b);
    cf->AddParameterBlock(kPoseSize);
    problem.AddResidualBlock(cf, makeLoss(settings.robust), {x.data(), b});
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<BasePoseResidual, 3, kPoseSize>(
            new BasePoseResidual{o.base, 1.0 / base.sigma_position, 1.0 / base.sigma_angle}),
        makeLoss(settings.robust), b);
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

}  // namespace fssim::calib
