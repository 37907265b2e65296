#pragma once
// MJCF text of the base actuators (fssim/model/base_actuators.hpp), for the model writer
// (sim/model/mjcf.cpp): thruster sites on the base body, the wheel's body, their motors. Names
// (stable, indexed by fssim/model/compiled_model.hpp): site and actuator
// `base_thruster_<name>` per thruster (a motor on the site, gear = the unit force direction in
// B, ctrl = thrust [N] in [0, force]); body, hinge joint and actuator `base_wheel` (a motor on
// the hinge about base z, ctrl = torque on the rotor [N m], the reaction on the base). Each
// function returns the lines without indentation; a testbed without actuators gets none.

#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"

namespace fssim::detail {

/// Prefix of the thruster sites and actuators, and the wheel's body, joint and actuator name.
inline constexpr const char* kThrusterPrefix = "base_thruster_";
inline constexpr const char* kWheelName = "base_wheel";

/// Sites of the thrusters, inside the base body.
std::vector<std::string> thrusterSiteLines(const Base& B);
/// The wheel's body (hinge about z through the base CoM, rotor inertial, a visual disc), inside
/// the base body after its links; `body` and `end` are the opening and closing lines, `inner`
/// the lines between them.
struct WheelBodyLines {
  std::string body, end;
  std::vector<std::string> inner;
};
WheelBodyLines wheelBodyLines(const Base& B);
/// Motors of the thrusters and the wheel, inside <actuator> after the link motors.
std::vector<std::string> baseActuatorMotorLines(const Base& B);

}  // namespace fssim::detail
