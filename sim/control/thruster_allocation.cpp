#include "fssim/control/thruster_allocation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace fssim::control {

namespace {
// Price of gas relative to the weighted force scale (small: it breaks ties, e.g. between
// firing a pair against each other and not firing).
constexpr double kGasPrice = 1e-4;
}  // namespace

ThrusterAllocation::ThrusterAllocation(const ThrusterSet& ts) : force_(ts.force) {
  const int n = ts.count();
  if (n == 0) throw std::invalid_argument("ThrusterAllocation: no thrusters");
  B_.resize(3, n);
  double arm = 0.0;
  for (int k = 0; k < n; ++k) {
    const Thruster& t = ts.units[static_cast<std::size_t>(k)];
    const Eigen::Vector3d& p = t.position;
    const Eigen::Vector3d& d = t.direction;
    B_.col(k) << d.x(), d.y(), p.x() * d.y() - p.y() * d.x();
    arm += std::hypot(p.x(), p.y());
  }
  arm /= n;
  weight_ << 1.0, 1.0, arm > 0.0 ? 1.0 / arm : 1.0;
  WB_ = weight_.asDiagonal() * B_;
  // Step 1 / L, L = 2 |W B|^2 (Lipschitz constant of the quadratic's gradient).
  const Eigen::Matrix3d G = WB_ * WB_.transpose();
  const double L = 2.0 * Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(G).eigenvalues().maxCoeff();
  step_ = 1.0 / L;
  mu_ = kGasPrice * force_;
  y_.setZero(n);
  prev_.setZero(n);
  grad_.setZero(n);
  hi_.setConstant(n, force_);
}

bool ThrusterAllocation::solve(const Eigen::Vector3d& w_B, Eigen::Ref<Eigen::VectorXd> u,
                               const Eigen::VectorXd* upper) {
  if (upper != nullptr)
    hi_ = *upper;
  else
    hi_.setConstant(force_);
  const Eigen::Vector3d ww = weight_.cwiseProduct(w_B);
  // FISTA from zero thrust.
  u.setZero();
  prev_.setZero();
  y_.setZero();
  double tk = 1.0;
  for (int it = 0; it < kIterations; ++it) {
    const Eigen::Vector3d r = WB_ * y_ - ww;
    grad_.noalias() = 2.0 * (WB_.transpose() * r);
    grad_.array() += mu_;
    u = (y_ - step_ * grad_).cwiseMax(0.0).cwiseMin(hi_);
    const double tn = 0.5 * (1.0 + std::sqrt(1.0 + 4.0 * tk * tk));
    y_ = u + ((tk - 1.0) / tn) * (u - prev_);
    prev_ = u;
    tk = tn;
  }
  // Saturated: the demand is not met and some thruster is at its full force (a residual with
  // every thrust below its bound is the price on gas or the iteration's, not a limit).
  const double res = (WB_ * u - ww).norm();
  if (res <= kTolerance * (ww.norm() + force_)) return true;
  return ((hi_ - u).array() > force_ * 1e-6).all();
}

bool ThrusterAllocation::fullyControllable() {
  Eigen::VectorXd u(count());
  for (int axis = 0; axis < 3; ++axis) {
    for (double sgn : {1.0, -1.0}) {
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      // A small demand along the axis (a tenth of one thruster's force or torque).
      w[axis] = sgn * 0.1 * force_ / weight_[axis];
      solve(w, u);
      if ((wrench(u) - w).cwiseProduct(weight_).norm() > 1e-2 * w.cwiseProduct(weight_).norm())
        return false;
    }
  }
  return true;
}

double ThrusterAllocation::authority(int axis) {
  Eigen::VectorXd u(count());
  double a = std::numeric_limits<double>::infinity();
  for (double sgn : {1.0, -1.0}) {
    Eigen::Vector3d w = Eigen::Vector3d::Zero();
    w[axis] = sgn * 1e3 * force_ / weight_[axis];  // far beyond any thruster set
    solve(w, u);
    a = std::min(a, sgn * wrench(u)[axis]);
  }
  return std::max(a, 0.0);
}

}  // namespace fssim::control
