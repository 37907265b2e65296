#pragma once
/// @file base_actuator_set.hpp
/// @brief The base actuators fitted to a testbed (thrusters.hpp, wheel_drive.hpp) around one
/// compiled model: demands in, MuJoCo controls out, and what they did for the state rows and
/// the summary. Built once; demand*() and beforeStep() do not allocate.
///
/// Per physics step, beforeStep(m, d) at d->time: the thruster valves' events and the wheel
/// drive's lag and limits, then d->ctrl of the `base_thruster_<name>` motors (thrust [N]) and
/// of the `base_wheel` motor (torque [N m]) for [t, t + dt). The thrusters' valve periods start
/// at t = 0.
///
/// State columns (only the fitted ones): `thrust_<name>` [N] per thruster (thrust over the
/// step), `propellant_used` [kg]; `wheel_speed` [rad/s] (rotor relative to the base),
/// `wheel_torque` [N m] (applied over the step), `wheel_torque_cmd` [N m] (demanded).
///
/// Spent gas (spendGas()): the base body's mass in the run's own mjModel falls by the gas the
/// thrusters spent, a point mass at the base CoM (its CoM and its inertia about it stay).
/// Called between steps, before the forward pass of the new state: the base mass over step
/// [t_k, t_k+1) is the full-tank mass less the gas spent before t_k. Besides body_mass it
/// updates what MuJoCo 2.2.2 derives from it at compile time (mj_setConst) and reads while
/// stepping: body_subtreemass (mj_comPos, mj_subtreeVel, mj_jacSubtreeCom) and dof_M0 of the
/// base's translational dofs (mj_crb copies it for "simple" dofs). Kept at their full-tank
/// values, as regularization and scaling constants of the constraint solver and not the
/// unconstrained dynamics: body_invweight0, dof_invweight0, stat.meanmass, stat.meaninertia.

#include <mujoco/mujoco.h>

#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fssim/devices/thrusters.hpp"
#include "fssim/devices/wheel_drive.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::devices {

class BaseActuatorSet {
 public:
  /// The actuators of `cm`'s testbed (which must have some: BaseActuators::any()).
  explicit BaseActuatorSet(const CompiledModel& cm);

  bool hasThrusters() const { return thrusters_.count() > 0; }
  bool hasWheel() const { return wheel_ok_; }
  /// Demanded thrust per thruster [N] (testbed order).
  void demandThrust(std::span<const double> u) { thrusters_.demand(u); }
  /// Demanded wheel motor torque [N m].
  void demandWheelTorque(double tau) { wheel_.demand(tau); }

  /// Runs the actuators at d->time and writes their controls into d->ctrl.
  void beforeStep(const mjModel* m, mjData* d);

  /// Sets the base body's mass of `m` (the run's copy of the compiled model this set was
  /// built for) to the full-tank mass less the gas spent so far, with the fields derived from
  /// it (above). Idempotent; no allocation. Without thrusters nothing changes.
  void spendGas(mjModel* m) const;
  /// Full-tank mass of the base body in the compiled model [kg].
  double fullTankMass() const { return base_mass0_; }

  const ThrusterBank& thrusters() const { return thrusters_; }
  const WheelDrive& wheel() const { return wheel_; }
  /// Rotor speed relative to the base, as the drive's tachometer reads it [rad/s].
  double wheelSpeed(const mjData* d) const { return wheel_ok_ ? d->qvel[wheel_dof_] : 0.0; }

  /// State-row columns of the fitted actuators, and their values now.
  const std::vector<std::string>& columns() const { return columns_; }
  void sample(const mjData* d, double* out) const;

 private:
  ThrusterBank thrusters_;
  WheelDrive wheel_;
  bool wheel_ok_ = false;
  std::vector<int> thruster_act_;
  int wheel_act_ = -1, wheel_dof_ = -1;
  int base_body_ = -1;
  double base_mass0_ = 0.0;
  std::vector<int> base_trans_dof_;  // the base joints' translational dofs
  std::vector<std::string> columns_;
};

}  // namespace fssim::devices
