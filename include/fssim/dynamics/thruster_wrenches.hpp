#pragma once
/// @file thruster_wrenches.hpp
/// @brief The base thrusters (fssim/model/base_actuators.hpp) as a source of external wrenches
/// for the drift propagator (fssim/dynamics/drift_terms.hpp): thruster k at p_k in B pushes
/// the base with F_k d_k (d_k a unit vector in B), so the base's wrench about its CoM r_0, in I,
/// is
///
///     f = sum_k F_k R_IB d_k,   n = sum_k (R_IB p_k) x (F_k R_IB d_k),
///
/// and the links get none. The thrusts F_k are held until the next setThrust(): valves switch
/// at the physics steps, so a caller advances the propagator from one switching time to the
/// next (the state rows' times), setting the thrusts of that interval before each advance.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "fssim/dynamics/drift_terms.hpp"
#include "fssim/model/base_actuators.hpp"

namespace fssim::dyn {

class ThrusterWrenches final : public ExternalWrenches {
 public:
  explicit ThrusterWrenches(const ThrusterSet& ts);
  /// Thrust of every thruster [N] (count() values), held from now on. No allocation.
  void setThrust(std::span<const double> F);
  int count() const { return static_cast<int>(p_B_.size()); }
  /// Base wrench [n; f] of the thrusts set, for base attitude R_IB.
  Vec6 baseWrench(const Eigen::Matrix3d& R_IB) const;
  void wrenches(double t, const Workspace& ws, std::span<Vec6> w_out) override;

 private:
  std::vector<Eigen::Vector3d> p_B_, d_B_;
  std::vector<double> F_;
};

}  // namespace fssim::dyn
