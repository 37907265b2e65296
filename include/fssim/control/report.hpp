#pragma once
/// @file report.hpp
/// @brief What the base actuators and the closed loops did over a run, for the summary files:
/// thruster firings, impulse, gas used and every saturation; wheel speed, torque and its
/// limits; each loop's errors. Present only when actuators are fitted or loops configured, so a
/// scenario without them writes the same files as before.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/control/controller.hpp"
#include "fssim/devices/base_actuator_set.hpp"

namespace fssim::control {

class ControlStage;

struct ThrusterLine {
  std::string name;
  devices::ThrusterStats stats;
};

struct RunControlReport {
  bool thrusters = false, wheel = false;  ///< fitted
  // Thrusters.
  ThrusterSet thruster_params;
  std::vector<ThrusterLine> thruster_lines;
  double propellant_used = 0.0;  ///< [kg]
  double exhausted_at = -1.0;    ///< [s], -1: never
  double total_impulse = 0.0;    ///< [N s]
  // Wheel.
  ReactionWheel wheel_params;
  devices::WheelStats wheel_stats;
  double wheel_speed_end = 0.0;  ///< [rad/s]
  // Loops.
  std::vector<ControllerReport> loops;

  bool present() const { return thrusters || wheel || !loops.empty(); }
};

/// The report of a run's actuators (may be null) and loops (may be null); `d` the final state.
RunControlReport makeReport(const devices::BaseActuatorSet* act, const ControlStage* stage,
                            const mjData* d);

/// Adds `base_actuators` and `control` objects to a summary (only what is present).
void addToSummary(const RunControlReport& r, nlohmann::json& summary);

/// Lines for the stdout summary ("" when nothing is present).
std::string summaryText(const RunControlReport& r);

}  // namespace fssim::control
