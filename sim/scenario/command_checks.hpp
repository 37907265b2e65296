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
/// - is shorter than a tenth of a ground-station period: the ground station sends the mean
///   over each period, so it runs at a tenth of the planned speed or less, and a move that
///   short is nearly always a unit slip (`to_deg: 0.785` with `speed: 15` [rad/s] is a 0.9 ms
///   move at 860 deg/s). The shipped calibration campaigns' short moves (40-95 ms) are not.
/// Each reads "FILE:LINE: key 'commands[i].KEY': MESSAGE" with the key that set the speed.
std::vector<std::string> commandWarnings(const YAML::Node& root, const Scenario& s);

}  // namespace fssim::scenario_detail
