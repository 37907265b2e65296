#pragma once
// Commands a lab would only type by mistake, found after the scenario is read (internal to
// sim/scenario): accepted, but warned about (Scenario::warnings; stderr and summary.json).

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "fssim/scenario/scenario.hpp"

namespace fssim::scenario_detail {

/// One warning per planned segment or target that
/// - asks a joint for more than its driver's velocity limit (servoSI().vel_limit, the driver's
///   r0x3a: 21.0 rad/s on the FHA-8C-30 drives): the driver clamps the setpoint there;
/// - is shorter than one ground-station period: a 10 Hz ground station cannot send it as
///   planned (it sends the mean over the period), and a move that short is nearly always a
///   unit slip (`to_deg: 0.785` with `speed: 15` [rad/s] is a 0.9 ms move at 860 deg/s).
/// Each reads "FILE:LINE: key 'commands[i].KEY': MESSAGE" with the key that set the speed.
std::vector<std::string> commandWarnings(const YAML::Node& root, const Scenario& s);

}  // namespace fssim::scenario_detail
