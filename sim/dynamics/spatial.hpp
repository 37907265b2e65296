#pragma once
// Small 3-D helpers shared by the dynamics sources (internal).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fssim::dyn::detail {

/// [a]x: skew(a) * b = a x b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}

/// R X R^T for symmetric X, result symmetric.
inline Eigen::Matrix3d rotateSym(const Eigen::Matrix3d& R, const Eigen::Matrix3d& X) {
  const Eigen::Matrix3d RX = R * X;
  Eigen::Matrix3d Y;
  for (int r = 0; r < 3; ++r)
    for (int c = r; c < 3; ++c) {
      Y(r, c) = RX.row(r).dot(R.row(c));
      Y(c, r) = Y(r, c);
    }
  return Y;
}

/// Rotational inertia of a point mass m at offset d: m (|d|^2 1 - d d^T).
inline Eigen::Matrix3d pointInertia(double m, const Eigen::Vector3d& d) {
  Eigen::Matrix3d J = -m * d * d.transpose();
  J.diagonal().array() += m * d.squaredNorm();
  return J;
}

}  // namespace fssim::dyn::detail
