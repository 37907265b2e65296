#include "fssim/dynamics/drift_trajectory.hpp"

#include <algorithm>
#include <stdexcept>

namespace fssim::dyn {

HermiteTrajectory::HermiteTrajectory(std::vector<double> t, Eigen::MatrixXd q, Eigen::MatrixXd qdot)
    : t_(std::move(t)), q_(std::move(q)), qd_(std::move(qdot)) {
  if (t_.size() < 2 || static_cast<Eigen::Index>(t_.size()) != q_.cols() ||
      q_.cols() != qd_.cols() || q_.rows() != qd_.rows())
    throw std::invalid_argument("HermiteTrajectory: need K >= 2 samples of matching sizes");
  for (std::size_t k = 1; k < t_.size(); ++k)
    if (!(t_[k] > t_[k - 1]))
      throw std::invalid_argument("HermiteTrajectory: sample times must increase");
}

void HermiteTrajectory::evaluate(double t, Eigen::Ref<Eigen::VectorXd> q,
                                 Eigen::Ref<Eigen::VectorXd> qdot) const {
  // Segment k with t_k <= t < t_{k+1}; try the previous one and its neighbour first.
  std::size_t k = last_;
  const std::size_t K = t_.size();
  if (!(k + 1 < K && t_[k] <= t && t < t_[k + 1])) {
    if (k + 2 < K && t_[k + 1] <= t && t < t_[k + 2]) {
      ++k;
    } else {
      const auto it = std::upper_bound(t_.begin(), t_.end(), t);
      k = it == t_.begin() ? 0 : static_cast<std::size_t>(it - t_.begin()) - 1;
      k = std::min(k, K - 2);
    }
  }
  last_ = k;
  const double h = t_[k + 1] - t_[k];
  const double s = (t - t_[k]) / h;
  const double s2 = s * s, s3 = s2 * s;
  // Hermite basis and its derivative in s.
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s, h01 = -2 * s3 + 3 * s2,
               h11 = s3 - s2;
  const double d00 = 6 * s2 - 6 * s, d10 = 3 * s2 - 4 * s + 1, d01 = -6 * s2 + 6 * s,
               d11 = 3 * s2 - 2 * s;
  const auto k0 = static_cast<Eigen::Index>(k);
  q = h00 * q_.col(k0) + (h10 * h) * qd_.col(k0) + h01 * q_.col(k0 + 1) +
      (h11 * h) * qd_.col(k0 + 1);
  qdot = (d00 / h) * q_.col(k0) + d10 * qd_.col(k0) + (d01 / h) * q_.col(k0 + 1) +
         d11 * qd_.col(k0 + 1);
}

}  // namespace fssim::dyn
