#pragma once
/// @file drift_terms.hpp
/// @brief Optional terms of the base-drift propagator (fssim/dynamics/drift.hpp) beyond momentum
/// conservation: external wrenches on the bodies, and an internal angular momentum carried by
/// the base (a reaction wheel).
///
/// Momentum balance of the whole system, h_O = [angular momentum about the I origin; linear
/// momentum], in I (docs/NOTATION.md, "Drift propagator"):
///
///     d/dt h_O = sum_b [n_b + r_b x f_b; f_b] + sum_b [r_b x m_b g; m_b g]
///
/// with w_b = [n_b; f_b] the external wrench on body b (moment about its CoM r_b, in I) summed
/// over every ExternalWrenches source, and g the model's gravity. Wrench pairs between bodies
/// cancel in the sum. An internal angular momentum h_int (in I; it has no linear part) enters
/// the momentum of the state, not its balance:
///
///     h_0 = [L_O - r_0 x P; P] = H0 t0 + H0m qmdot + [h_int; 0].

#include <Eigen/Core>
#include <functional>
#include <span>

#include "fssim/dynamics/model.hpp"

namespace fssim::dyn {

/// A source of external wrenches on the bodies, evaluated in every stage of the integration.
/// Thrusters (a time-dependent wrench on the base), bearing and table disturbances (a function
/// of the bodies' poses and velocities) and the like implement it.
class ExternalWrenches {
 public:
  virtual ~ExternalWrenches() = default;
  /// Writes the wrench on every body at time `t` [s] into `w_out` (n + 1 entries: 0 = base,
  /// i + 1 = link i), each [n about the body CoM; f], in I [N m; N]. `ws` holds the state:
  /// frames, CoMs (forwardKinematics) and body twists (twists). Must not allocate.
  virtual void wrenches(double t, const Workspace& ws, std::span<Vec6> w_out) = 0;
};

/// Angular momentum stored inside the system and not seen by the rigid-body model (a spinning
/// rotor), as a function of time and the base pose.
class InternalMomentum {
 public:
  virtual ~InternalMomentum() = default;
  /// h_int at time `t` [s] for base pose `pose`: angular momentum in I [N m s]. Must not
  /// allocate.
  virtual Eigen::Vector3d angularMomentum(double t, const BasePose& pose) const = 0;
};

/// A reaction wheel spinning about the base's z axis: h_int = R_IB (0, 0, h_w(t)), with h_w the
/// wheel's spin angular momentum relative to the base [N m s] (J_w times the wheel speed
/// relative to the base). Its mass and transverse inertia belong to the base body of the model.
class BaseWheel final : public InternalMomentum {
 public:
  using Fn = std::function<double(double)>;
  explicit BaseWheel(Fn h_w) : h_w_(std::move(h_w)) {}
  Eigen::Vector3d angularMomentum(double t, const BasePose& pose) const override {
    return pose.R_IB.col(2) * h_w_(t);
  }

 private:
  Fn h_w_;
};

}  // namespace fssim::dyn
