#pragma once
/// @file thruster_allocation.hpp
/// @brief Thrust allocation: the thrust of each on/off thruster (0 <= u_k <= force) that gives
/// a demanded planar base wrench [f_x, f_y, tau_z] in B with the least gas.
///
/// Thruster k at p_k with unit direction d_k (in B) contributes the column
/// b_k = [d_x; d_y; p_x d_y - p_y d_x] of B (3 x N). The thrusts solve
///
///     min_u  |W (B u - w)|^2 + mu sum_k u_k   subject to 0 <= u_k <= force,
///
/// W = diag(1, 1, 1 / r) with r the mean moment arm (forces and torques weighed alike), mu a
/// small price on gas (opposing thrusters do not fire together); the bound may be lower per
/// thruster (what an earlier allocation left). Solved by accelerated
/// projected gradient (FISTA) with a fixed iteration count: deterministic and allocation-free.
/// The demand is met when the weighted residual is within kTolerance (|demand| + force); it is
/// saturated when it is not and some thruster is at its full force (the thrusters cannot give
/// that wrench; the residual is the part not delivered).

#include <Eigen/Core>
#include <vector>

#include "fssim/model/base_actuators.hpp"

namespace fssim::control {

class ThrusterAllocation {
 public:
  explicit ThrusterAllocation(const ThrusterSet& ts);

  /// Thrusts for the wrench [f_x, f_y, tau_z] in B [N, N, N m] into `u` (count() values),
  /// each within [0, force], or within [0, upper_k] when `upper` is given (the force left
  /// after an earlier allocation). Returns false when saturated.
  bool solve(const Eigen::Vector3d& w_B, Eigen::Ref<Eigen::VectorXd> u,
             const Eigen::VectorXd* upper = nullptr);
  /// Wrench the thrusts `u` give, B u.
  Eigen::Vector3d wrench(const Eigen::Ref<const Eigen::VectorXd>& u) const { return B_ * u; }
  /// True when every planar wrench direction (+-f_x, +-f_y, +-tau_z) can be produced.
  bool fullyControllable();
  /// Largest pure wrench along axis `axis` (0: f_x, 1: f_y, 2: tau_z) in both senses, the
  /// smaller of the two [N or N m] (what the thrusters give for a demand far beyond it).
  double authority(int axis);
  int count() const { return static_cast<int>(B_.cols()); }
  const Eigen::Matrix<double, 3, Eigen::Dynamic>& matrix() const { return B_; }

  static constexpr int kIterations = 400;
  static constexpr double kTolerance = 1e-3;  ///< relative weighted residual counted as met

 private:
  Eigen::Matrix<double, 3, Eigen::Dynamic> B_, WB_;
  Eigen::Vector3d weight_ = Eigen::Vector3d::Ones();
  double force_ = 0.0, step_ = 0.0, mu_ = 0.0;
  Eigen::VectorXd y_, prev_, grad_, hi_;
};

}  // namespace fssim::control
