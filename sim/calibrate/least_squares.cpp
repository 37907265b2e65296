// The only translation unit of fssim that includes Ceres (see least_squares.hpp).
#include "fssim/calibrate/least_squares.hpp"

#include <ceres/ceres.h>

#include <cmath>
#include <memory>

namespace fssim::calib {

namespace {

// Kinematic residual of one capture, templated for Ceres Jets: measured end-effector pose
// minus the parametric forward kinematics, angle wrapped, divided by the noise sigmas.
struct KinematicResidual {
  const PlanarChain* chain;
  const KinematicObservation* obs;
  double inv_sigma_position, inv_sigma_angle;

  template <typename T>
  bool operator()(T const* const* params, T* r) const {
    using std::atan2;
    using std::cos;
    using std::sin;
    T ee[3];
    planarEndEffector(*chain, params[0], obs->base, obs->q.data(), ee);
    r[0] = (obs->ee[0] - ee[0]) * inv_sigma_position;
    r[1] = (obs->ee[1] - ee[1]) * inv_sigma_position;
    const T d = obs->ee[2] - ee[2];
    r[2] = atan2(sin(d), cos(d)) * inv_sigma_angle;
    return true;
  }
};

// One residual block of a numerically differentiated calibration.
struct NumericResidual {
  const BlockResidual* f;
  int block;
  bool operator()(double const* const* params, double* r) const { return (*f)(params[0], block, r); }
};

ceres::LossFunction* makeLoss(const RobustLoss& l) {
  if (l.kind == "huber") return new ceres::HuberLoss(l.scale);
  if (l.kind == "cauchy") return new ceres::CauchyLoss(l.scale);
  return nullptr;
}

// Dense Jacobian of all residuals at the current parameters (robust loss applied).
Eigen::MatrixXd denseJacobian(ceres::Problem& problem, double* cost) {
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = 1;
  problem.Evaluate(eo, cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[static_cast<std::size_t>(r)]; k < crs.rows[static_cast<std::size_t>(r) + 1]; ++k)
      J(r, crs.cols[static_cast<std::size_t>(k)]) = crs.values[static_cast<std::size_t>(k)];
  return J;
}

// Identifiability at the start, Levenberg-Marquardt, identifiability and covariance at the
// estimate. `x` is the problem's single parameter block.
SolveOutcome solveProblem(ceres::Problem& problem, std::vector<double>& x, int residuals,
                          const SolveSettings& settings) {
  SolveOutcome out;
  const int p = static_cast<int>(x.size());
  out.residuals = residuals;
  double cost = 0;
  out.ident_start = analyzeJacobian(denseJacobian(problem, &cost), settings.rank_tolerance);
  out.x = Eigen::Map<const Eigen::VectorXd>(x.data(), p);
  if (out.ident_start.rank < p) {
    out.refused = true;
    out.ident = out.ident_start;
    return out;
  }

  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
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

  const Eigen::MatrixXd J = denseJacobian(problem, &cost);
  out.ident = analyzeJacobian(J, settings.rank_tolerance);
  const int dof = residuals - p;
  out.sigma0 = dof > 0 ? std::sqrt(2.0 * cost / dof) : 1.0;
  if (out.ident.rank < p) return out;

  // Covariance of the estimate, (J^T J)^-1 scaled by the residual variance.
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

SolveOutcome solveKinematic(const PlanarChain& chain,
                            const std::vector<KinematicObservation>& obs,
                            const Eigen::VectorXd& x0, const SolveSettings& settings) {
  std::vector<double> x(x0.data(), x0.data() + x0.size());
  ceres::Problem problem;
  for (const KinematicObservation& o : obs) {
    auto* cf = new ceres::DynamicAutoDiffCostFunction<KinematicResidual, 16>(new KinematicResidual{
        &chain, &o, 1.0 / settings.sigma_position, 1.0 / settings.sigma_angle});
    cf->AddParameterBlock(static_cast<int>(x.size()));
    cf->SetNumResiduals(3);
    problem.AddResidualBlock(cf, makeLoss(settings.robust), x.data());
  }
  return solveProblem(problem, x, 3 * static_cast<int>(obs.size()), settings);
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
  return solveProblem(problem, x, 3 * blocks, s);
}

}  // namespace fssim::calib
