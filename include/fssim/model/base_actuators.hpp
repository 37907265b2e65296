#pragma once
/// @file base_actuators.hpp
/// @brief Optional actuators of the floating base: cold-gas thrusters and a reaction wheel about
/// the base z axis. Part of the testbed description (`base: {thrusters: ..., reaction_wheel:
/// ...}` in the testbed YAML); the defaults and where each figure comes from are in
/// docs/DEVICES.md ("Base actuators"). Frames and units: docs/NOTATION.md.
///
/// Thrusters. Each is a nozzle at `position` in B that pushes the base with the force
/// `force * direction` (direction a unit vector in B) while its valve is open; the gas leaves
/// along -direction. A valve opens `open_delay` after it is commanded open and closes
/// `close_delay` after it is commanded closed; a commanded pulse is at least `min_on_time`.
/// The valve logic turns a continuous thrust demand into valve commands: pulse-width (the
/// demand's duty cycle over each `pwm_period`) or a Schmitt trigger (open above `schmitt_on`
/// of the full force, closed below `schmitt_off`). Gas flows at force / (isp g0) per open
/// valve from a budget of `propellant` kg, a point mass at the base CoM: the base body's mass
/// falls as it is spent, between steps (devices::BaseActuatorSet::spendGas; docs/DEVICES.md).
///
/// Reaction wheel. A rotor spinning about the base z axis through the base CoM, driven by a
/// motor between base and rotor: the commanded torque reaches the rotor through a first-order
/// lag `time_constant`, within +-`torque_limit`, and the drive stops accelerating the rotor at
/// +-`speed_limit` (relative to the base). The rotor's `mass`, `transverse_inertia` and
/// spin-axis `inertia` are part of the base's mass and inertia given in the file (the base
/// body of the generated MJCF carries the rest); in the analytic model the rotor is locked to
/// the base plus an internal angular momentum R_IB (0, 0, inertia * wheel speed).

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"

namespace fssim {

/// Standard gravity for specific impulse [m/s^2].
inline constexpr double kStandardGravity = 9.80665;

enum class ValveLogic {
  PulseWidth,  ///< on-time = demand / force x pwm_period at the start of each period
  Schmitt,     ///< open above schmitt_on x force, closed below schmitt_off x force
};
const char* toString(ValveLogic v);

/// One thruster on the base.
struct Thruster {
  std::string name;                                      ///< unique among the thrusters
  Eigen::Vector3d position = Eigen::Vector3d::Zero();    ///< nozzle exit in B [m]
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit force direction on the base, in B
};

/// The base's cold-gas thruster system (empty `units`: none fitted).
struct ThrusterSet {
  std::vector<Thruster> units;
  double force = 0.15;         ///< thrust of one open valve [N]
  double isp = 46.0;           ///< specific impulse [s]
  double open_delay = 0.006;   ///< command open -> thrust on [s]
  double close_delay = 0.004;  ///< command closed -> thrust off [s]
  double min_on_time = 0.010;  ///< shortest valve pulse commanded [s]
  ValveLogic logic = ValveLogic::PulseWidth;
  double pwm_period = 0.1;   ///< pulse-width period [s]
  double schmitt_on = 0.5;   ///< Schmitt trigger: open above this fraction of `force`
  double schmitt_off = 0.2;  ///< ... closed below this fraction
  double propellant = 0.1;   ///< gas budget [kg]

  bool fitted() const { return !units.empty(); }
  int count() const { return static_cast<int>(units.size()); }
  /// Gas flow of one open valve, force / (isp g0) [kg/s].
  double massFlow() const { return force / (isp * kStandardGravity); }
};

/// The base's reaction wheel (`fitted` false: none).
struct ReactionWheel {
  bool fitted = false;
  double inertia = 1.0e-3;             ///< rotor about its spin axis (base z) [kg m^2]
  double mass = 0.5;                   ///< rotor [kg]
  double transverse_inertia = 5.1e-4;  ///< rotor about a diameter through its CoM [kg m^2]
  double torque_limit = 0.1;           ///< motor torque bound [N m]
  double speed_limit = 6000.0 * 2.0 * 3.14159265358979323846 / 60.0;  ///< [rad/s] (YAML rpm)
  double time_constant = 0.02;  ///< commanded -> applied torque lag [s]

  /// Largest angular momentum the rotor stores relative to the base, inertia x speed_limit.
  double momentumCapacity() const { return inertia * speed_limit; }
};

struct BaseActuators {
  ThrusterSet thrusters;
  ReactionWheel wheel;
  bool any() const { return thrusters.fitted() || wheel.fitted; }
};

/// Mass and inertia (about the base CoM, in B) of the base body without the wheel's rotor: the
/// MJCF base body when a wheel is fitted (the base's own values otherwise).
struct BaseBodyInertia {
  double mass = 0.0;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
};

/// Reads the optional `thrusters:` and `reaction_wheel:` keys of the testbed's `base:` map
/// `bn` (context `bc`) for a base of footprint `footprint` (box x, y, z [m], centred on the
/// CoM), with mass `mass` and inertia `inertia` (for the rotor check). Every problem is an
/// InputError naming the key: a thruster inside the footprint or exhausting into it, a zero
/// direction, a wheel without finite positive limits, a rotor heavier than the base.
BaseActuators readBaseActuators(const YAML::Node& bn, const YamlCtx& bc,
                                const Eigen::Vector3d& footprint, double mass,
                                const Eigen::Matrix3d& inertia);

/// The base body without the rotor of `wheel` (unchanged when no wheel is fitted).
BaseBodyInertia baseBodyInertia(double mass, const Eigen::Matrix3d& inertia,
                                const ReactionWheel& wheel);

/// The standard layout of `count` (8) thrusters for a footprint: two at each corner of the box
/// at the CoM height, exhausting along the two faces that meet there (tangential), so that
/// pairs give pure forces along +-x, +-y and pure torques about z.
std::vector<Thruster> standardThrusterLayout(const Eigen::Vector3d& footprint, int count);

/// Keys of the testbed's `base:` map read here.
const std::vector<std::string>& baseActuatorKeys();

}  // namespace fssim
