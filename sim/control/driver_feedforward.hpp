#pragma once
// Internal to sim/control: the links' drivers (Copley PI velocity loops, servo_drive.hpp) as the
// ground station models them, for the loops' feedforward and the end-effector plan's lag.
//
// Driver of link i: torque tau_i = B_i (v_set - qdot) + K_i (q_set - q), q_set the integral of
// the velocity setpoints, B_i = Kt Kp, K_i = Kt Ki (servoSI). For the links to move along
// q_d(t), the setpoints must lead them by delta = q_set - q_d with
//
//     B delta' + K delta = tau_d(t),   tau_d = H*_p qddot_d + c*_p(q_d, qdot_d)
//
// the joint torques of that motion on the free-floating base at zero momentum (planar:
// a_b = -(S^T H0 S)^-1 S^T (H0m qddot_d + c_0), tau_d = Hm qddot_d + c_m + H0m^T S a_b; c the
// bias forces, dyn::biasForces). A planar wrench w = [f_x, f_y, tau_z] on the base (station
// keeping's thrusters and wheel, in B, the moment about the base CoM) loads the joints too,
// through the coupling of the base and the arm:
//
//     a_b = (S^T H0 S)^-1 (w - S^T (H0m qddot_d + c_0)),   tau_d = Hm qddot_d + c_m + H0m^T S a_b
//
// c_0, c_m evaluated at the base rate b: free floating, that of zero momentum,
// b = -(S^T H0 S)^-1 S^T H0m qdot_d; given w, at rest (b = 0), the rate station keeping holds
// (its hold pose, rate 0: the lead is a plan's feedforward, of the motion the loops aim for, and
// this class is given no measured base rate; the residual rate under station keeping, mm/s and
// mrad/s, gives Coriolis terms of order b qdot, below the rest). With b = 0,
// w = S^T (H0m qddot_d + c_0) the base's reaction (the wrench that holds it still) gives a_b = 0
// and tau_d = Hm qddot_d + c_m, the fixed-base inverse dynamics (tests/control/
// driver_feedforward_test.cpp). The model is evaluated at the base pose (0, 0, 0), so I is B
// there. Over one tick of
// h with tau_d held at its mid-tick value (w the tick's),
// delta(t + h) = tau_d / K + (delta(t) - tau_d / K) exp(-K h / B) per link.

#include <Eigen/Core>
#include <functional>
#include <memory>

#include "fssim/dynamics/model.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::control {

/// B_i = Kt Kp [N m s/rad] and K_i = Kt Ki [N m/rad] of link i's driver.
struct DriverGains {
  double B = 0.0, K = 0.0;
};
DriverGains driverGains(const Testbed& tb, int link);

class DriverFeedforward {
 public:
  /// The desired joint vector (all links) at time t [rad]: q_d(t).
  using Trajectory = std::function<void(double t, Eigen::VectorXd& q)>;
  /// Over the links of `s`'s testbed; none of the lead when the scenario's servos are ideal.
  DriverFeedforward(const Scenario& s, Trajectory q_d);
  ~DriverFeedforward();
  /// Advances delta from t to t + h (call once per tick, in time order) [s], the base given the
  /// planar wrench `w_B` [N, N, N m] (in B, about its CoM) over the tick (none: free floating).
  void advance(double t, double h, const Eigen::Vector3d* w_B = nullptr);
  /// The lead delta of link i at the last advance's end [rad].
  double lead(int i) const { return delta_[i]; }
  /// The joint torques tau_d of the motion at time t (all links) [N m], the base given `w_B`.
  const Eigen::VectorXd& torques(double t, const Eigen::Vector3d* w_B = nullptr);
  /// The base's planar acceleration a_b of the last torques(), in B [m/s^2, m/s^2, rad/s^2].
  const Eigen::Vector3d& baseAcceleration() const { return a_b_; }

 private:
  std::unique_ptr<dyn::Model> m_;
  std::unique_ptr<dyn::Workspace> ws_;
  Trajectory qd_;
  bool active_ = true;
  Eigen::VectorXd B_, K_, delta_, q_, qp_, qm_, qdot_, qddot_, c_, tau_;
  Eigen::Vector3d a_b_ = Eigen::Vector3d::Zero();
};

}  // namespace fssim::control
