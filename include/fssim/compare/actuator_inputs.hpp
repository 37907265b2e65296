#pragma once
/// @file actuator_inputs.hpp
/// @brief The base actuators of a recorded run (thrusters, reaction wheel, the gas they spend)
/// as inputs of the analytic drift propagator (docs/COMPARE.md, "Base actuators").
///
/// The simulation holds every actuator input constant over a physics step [t_k, t_k+1)
/// (fssim/devices/base_actuator_set.hpp): the state row at t_k records the thrusts
/// `thrust_<name>` [N] and the wheel motor torque `wheel_torque` [N m] of that step, the rotor
/// speed relative to the base `wheel_speed` [rad/s] at t_k, and `propellant_used` [kg], the gas
/// spent up to t_k+1. The analytic side takes them as the simulation applied them:
///
/// - thrusts: external base wrenches (dyn::ThrusterWrenches) held over each step;
/// - wheel: the rotor (spin inertia J_w about base z, through the base CoM) is split into a
///   part locked to the base (its mass and transverse inertia) and its spin about z_B, an
///   internal angular momentum h_int = h_s z_B with the rotor's absolute spin momentum
///   h_s = J_w (omega_0 . z_B + Omega). The motor torque tau between base and rotor is the only
///   torque on the rotor about its axis, so (Euler's equation for an axisymmetric rotor)
///
///       h_s(t) = h_s(t_k) + tau_k (t - t_k),   t in [t_k, t_k+1],
///
///   exact, and the analytic model's base inertia is the testbed's less J_w about z
///   (spinModel());
/// - gas: a point mass at the base CoM, so the base's CoM and its inertia about the CoM do not
///   change while its mass falls by the gas of each step at the step's end: the base mass over
///   step k is m_0 - (gas spent before t_k). The gas leaves with the base CoM's velocity (the
///   thrust already accounts for its exhaust velocity), so at t_k the base's velocity is
///   continuous and the momentum falls by dm [r_0 x v_0; v_0] (spendGas()).

#include <Eigen/Core>
#include <span>
#include <string>
#include <vector>

#include "fssim/dynamics/drift_terms.hpp"
#include "fssim/dynamics/model.hpp"
#include "fssim/model/testbed.hpp"
#include "fssim/scenario/state_samples.hpp"

namespace fssim::compare {

/// The actuator columns of a run recorded one row per physics step.
class RecordedActuators {
 public:
  /// Reads the fitted actuators' columns of `st` for testbed `tb`. Throws std::out_of_range
  /// when a fitted actuator's column is missing.
  RecordedActuators(const Testbed& tb, const StateSamples& st);

  bool thrusters() const { return nt_ > 0; }
  bool wheel() const { return wheel_; }
  bool any() const { return thrusters() || wheel(); }

  /// Thrust of every thruster over step k [N] (testbed order).
  std::span<const double> thrust(int k) const {
    return {thrust_.data() + static_cast<std::size_t>(k) * static_cast<std::size_t>(nt_),
            static_cast<std::size_t>(nt_)};
  }
  /// Gas spent before t_k [kg] (0 at the first row).
  double spentBefore(int k) const { return k == 0 || !thrusters() ? 0.0 : used_[k - 1]; }
  /// Motor torque on the rotor over step k [N m]; rotor speed relative to the base at t_k
  /// [rad/s].
  double wheelTorque(int k) const { return wheel_ ? torque_[k] : 0.0; }
  double wheelSpeed(int k) const { return wheel_ ? speed_[k] : 0.0; }

 private:
  int nt_ = 0;
  bool wheel_ = false;
  std::vector<double> thrust_, used_, torque_, speed_;
};

/// The analytic model of `tb` as the actuated propagation uses it: with a wheel fitted, its
/// base inertia less the rotor's spin inertia J_w about z (the spin is RotorSpin's); `tb`'s
/// model otherwise.
dyn::Model spinModel(const Testbed& tb, const Eigen::Vector3d& gravity_I);

/// Sets the base mass of `m` (a model the caller owns, e.g. spinModel()'s: a dyn::Model is
/// otherwise not changed after construction) to `mass` [kg], between evaluations; total_mass
/// follows. The gas is a point mass at the base CoM: the base's CoM and inertia stay.
void setBaseMass(dyn::Model& m, double mass);

/// Momentum h_O after the base lost `dm` [kg] of gas at its CoM r_0 moving with v_0 (base
/// velocity continuous): h_O - dm [r_0 x v_0; v_0].
dyn::Vec6 spendGas(const dyn::Vec6& h_O, double dm, const Eigen::Vector3d& r_0,
                   const Eigen::Vector3d& v_0);

/// The rotor's spin about z_B as an internal angular momentum: h_int = h_s(t) z_B with h_s
/// linear over the current step (setStep()). No allocation.
class RotorSpin final : public dyn::InternalMomentum {
 public:
  /// J_w [kg m^2].
  explicit RotorSpin(double inertia) : J_(inertia) {}
  /// h_s at the state (base twist t0 = [omega_0; v_0] in I, attitude R_IB, rotor speed
  /// `Omega` relative to the base [rad/s]): J_w (omega_0 . z_B + Omega) [N m s].
  double absoluteSpin(const Eigen::Matrix3d& R_IB, const dyn::Vec6& t0, double Omega) const {
    return J_ * (t0.head<3>().dot(R_IB.col(2)) + Omega);
  }
  /// Over the step from `t_k` on: h_s(t) = h_k + tau (t - t_k).
  void setStep(double t_k, double h_k, double tau) {
    t_k_ = t_k;
    h_k_ = h_k;
    tau_ = tau;
  }
  double spin(double t) const { return h_k_ + tau_ * (t - t_k_); }
  Eigen::Vector3d angularMomentum(double t, const dyn::BasePose& pose) const override {
    return pose.R_IB.col(2) * spin(t);
  }

 private:
  double J_ = 0.0;
  double t_k_ = 0.0, h_k_ = 0.0, tau_ = 0.0;
};

}  // namespace fssim::compare
