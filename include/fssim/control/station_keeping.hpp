#pragma once
/// @file station_keeping.hpp
/// @brief Base station keeping on the planar table: position and attitude held through
/// thruster allocation and the reaction wheel, on the streamed motion capture, with the arm's
/// reaction fed forward from telemetry through the analytic model (docs/CONTROL.md).
///
/// Estimation. Every delivered mocap frame updates, per axis (x, y, yaw of the base CoM, from
/// the marker), an alpha-beta observer of position and velocity with a double pole at
/// exp(-estimator_bandwidth T_f) (alpha = 1 - p^2, beta = (1 - p)^2, T_f the frame period);
/// at a tick the estimate is carried forward over the frame's latency.
///
/// Control, at each tick (period T): with e = estimate - hold and the planar composite inertia
/// of the base with the arm held by its servos, M_c = S^T H0 S = [M_t m; m^T M_yy] (analytic
/// model at the heard joint positions), the demanded planar wrench in I is w = w_fb + w_ff,
///
///     w_ff = (S^T H0m qmdot_k - S^T H0m qmdot_{k-1}) / T_ff,   T_ff = max(T, T_g),
///
/// the arm's reaction over the coming period: the change of the arm's momentum relative to the
/// base at the joint velocities qmdot_k the ground station has just commanded and the
/// configuration from telemetry. Both change once per ground tick T_g: a faster loop (a whole
/// number of periods per ground tick, checked on load) evaluates the change once per ground tick
/// and holds it over the tick (not a spike of T_g / T times the reaction in one period).
///
/// Desired acceleration, per loop (the position vector; the yaw, its own omega, zeta), with
/// e_p = e + omega_i int e dt: the PD a_d = -omega^2 e_p - 2 zeta omega edot while
/// |e_p| <= 8 a_max zeta^2 / omega^2, the errors whose approach the actuators can brake; beyond,
/// the braking curve a_d = -2 zeta omega (edot + sqrt(2 a_max / |e_p|) e_p), with
/// a_max = kBrakeShare x authority / inertia (the force authority over M_t's entry, the torque
/// authority over M_yy; the rest left to the arm's reaction). w_fb = M_c a_d, unless the force
/// must be cut (its loop gated, or beyond what the feedforward left of the force authority): then
/// f is what is left and the torque is the one that gives a_yaw with the force delivered,
/// tau = (M_yy - m^T M_t^-1 m) a_yaw + m^T M_t^-1 f (the Schur complement; M_c a_d's coupling
/// m^T a_xy would ask yaw torque for a translation that will not happen).
///
/// Allocation: the torque goes to the wheel first (motor torque tau_m = tau_u - tau_z within its
/// limit, tau_u = -wheel_unload J_w Omega once |Omega| exceeds half the speed limit); the
/// thrusters take the force (in B) and the rest of the torque (thruster_allocation.hpp). w_ff is
/// allocated first and w_fb gets what is left: beyond the actuators they give the reaction in
/// phase. While w_ff alone exceeds the authority on an axis (the smallest pure force along +-x,
/// +-y in B; the thrusters' pure torque plus the wheel's limit) that axis' feedback is gated. A
/// tick whose wrench the thrusters cannot give counts as saturated.
///
/// Gas: the ground station counts what it commands, budget - sum T sum_k u_k / c_e, c_e =
/// force / massFlow() = isp g0 the exhaust speed. Once the count reaches zero the thrusters stay
/// shut, the force authority is zero, and the wheel alone holds the yaw (no unloading; a note
/// says when).
///
/// Integral (integral_bandwidth omega_i, 0: none; omega_i <= omega / 2, checked on load): it
/// removes the offset F / (M omega^2) a constant force F (table tilt, air-tube drag) leaves under
/// the PD (issue 27). Anti-windup: it integrates a loop's error only while that loop is linear
/// (within its PD range) and the allocation neither saturated nor gated.
///
/// Stability is checked on load: bandwidth x period at most kMaxBandwidthPeriod (the sampled
/// PD with the one-period valve schedule keeps its damping). Divergence: the true base farther
/// than abort_error (or abort_yaw) from the hold pose stops the run.

#include <Eigen/Core>
#include <memory>

#include "fssim/control/control_spec.hpp"
#include "fssim/control/controller.hpp"
#include "fssim/control/thruster_allocation.hpp"
#include "fssim/dynamics/model.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::control {

/// Alpha-beta observer of one coordinate (position, velocity) from sampled positions.
class AlphaBeta {
 public:
  AlphaBeta() = default;
  /// Double pole at exp(-bandwidth T) for samples T apart; `wrap` for an angle.
  AlphaBeta(double bandwidth, double T, bool wrap);
  /// Sample z taken at time t.
  void update(double t, double z);
  bool started() const { return started_; }
  double position(double t) const { return x_ + v_ * (t - t_); }  ///< extrapolated to t
  double velocity() const { return v_; }

 private:
  double alpha_ = 1.0, beta_ = 0.0, T_ = 0.01;
  bool wrap_ = false, started_ = false;
  double x_ = 0.0, v_ = 0.0, t_ = 0.0;
};

class StationKeeping final : public Controller {
 public:
  /// Largest bandwidth x period accepted (either loop).
  static constexpr double kMaxBandwidthPeriod = 0.5;
  /// Share of the actuators' authority the approach brakes with (the rest: the arm's reaction,
  /// the feedback's own lag behind the braking curve, disturbances).
  static constexpr double kBrakeShare = 0.5;

  StationKeeping(const StationKeepingSpec& spec, const Scenario& s, const CompiledModel& cm,
                 double mocap_rate);
  const char* name() const override { return "station_keeping"; }
  double period() const override { return T_; }
  void sense(const Sensors& s) override;
  void tick(const Sensors& s, Commands& out) override;
  void observeTruth(double t, const mjModel* m, const mjData* d) override;
  std::string divergence() const override { return why_; }
  ControllerReport report() const override;
  std::vector<std::string> columns() const override;
  void sample(double* out) const override;

  const Eigen::Vector3d& hold() const { return hold_; }  ///< x, y [m], yaw [rad]

 private:
  Eigen::Vector3d feedforward(const Sensors& s, const dyn::BasePose& pose);
  template <class V>
  static V approach(const V& e_p, const V& v, double w, double zeta, double a_max, bool& linear);
  Eigen::Vector3d feedback(const Eigen::Matrix3d& M_c, const Eigen::Vector3d& a_d,
                           const Eigen::Vector3d& w_ff, double force, double torque);
  double allocate(const Eigen::Vector3d& w_ff, const Eigen::Vector3d& w_fb, double yaw,
                  double Omega);
  double wheelOnly(double tau_z);

  StationKeepingSpec spec_;
  double T_ = 0.1;
  Eigen::Vector3d hold_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d marker_xy_ = Eigen::Vector2d::Zero();  // base marker in B
  double z_ = 0.0;                                       // base CoM height
  AlphaBeta obs_[3];
  double t_frame_ = -1.0;
  int base_body_ = 1;  // MuJoCo body of the base (truth)
  // Model and actuators.
  std::unique_ptr<dyn::Model> model_;
  std::unique_ptr<dyn::Workspace> ws_;
  Eigen::VectorXd q_, qd_;
  ThrusterAllocation alloc_;
  Eigen::VectorXd u_, u_ff_, hi_;  // thrusts: total, feedforward stage, bounds left
  double alloc_force_ = 0.0;
  bool wheel_ = false;
  double J_w_ = 0.0, wheel_limit_ = 0.0, wheel_speed_limit_ = 0.0;
  // Feedforward state: the arm's commanded momentum [P_x, P_y, L_z] at the last tick.
  Eigen::Vector3d h_arm_ = Eigen::Vector3d::Zero(), w_ff_ = Eigen::Vector3d::Zero();
  double t_arm_ = -1.0;
  double T_ff_ = 0.0;  // [s] max(T, T_g): the feedforward's hold
  // Last tick, for the columns.
  Eigen::Vector3d err_ = Eigen::Vector3d::Zero(), w_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d err_int_ = Eigen::Vector3d::Zero();  // int e dt [m s, m s, rad s]
  bool saturated_ = false, gated_ = false;
  long ticks_ = 0, saturated_ticks_ = 0, gated_ticks_ = 0;
  double force_authority_ = 0.0, torque_authority_ = 0.0;  // [N], [N m]
  // The ground station's count of the gas: the budget less the commanded impulse / (isp g0).
  double gas_budget_ = 0.0, gas_left_ = 0.0, gas_exhaust_ = 1.0;  // [kg], [kg], [m/s]
  double t_gas_out_ = -1.0;                    // [s] when the count reached zero; -1: never
  // True-state figures.
  ErrorStat pos_, yaw_;
  std::string why_;
};

}  // namespace fssim::control
