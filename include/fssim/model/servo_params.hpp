#pragma once
/// @file servo_params.hpp
/// @brief Settings of one link's servo chain (Copley DEP-090-09 driver in programmed-velocity
/// mode + Harmonic Drive FHA-8C-30) and firmware, as read from the testbed YAML. Defaults are
/// the driver file's settings (thesis Appendix D); the unit readings are in docs/DEVICES.md.

#include <yaml-cpp/yaml.h>

#include <string>

#include "fssim/model/yaml_util.hpp"

namespace fssim {

struct ServoParams {
  // Velocity loop (Copley programmed-velocity mode), raw driver units.
  double vel_vp = 9984.0;          ///< velocity loop proportional gain Vp
  double vel_vi = 10000.0;         ///< velocity loop integral gain Vi
  double vel_gains_scalar = 8.0;   ///< velocity gains scalar (shift)
  double vel_accel_limit = 500.0;  ///< velocity-loop acceleration limit (driver file)
  double vel_decel_limit = 500.0;  ///< velocity-loop deceleration limit (driver file)
  double vel_limit = 131072000.0;  ///< velocity-loop velocity limit
  // Current loop and limits.
  double current_cp = 55.0;
  double current_ci = 19.0;
  double peak_current = 4.25;        ///< user peak current limit [A]
  double continuous_current = 2.25;  ///< user continuous current limit [A]
  double peak_current_time = 1.0;    ///< time at peak current before foldback [s]
  // Motor and gear.
  double motor_torque_constant = 3060.0;  ///< driver units (see docs/DEVICES.md)
  double motor_inertia = 29000.0;         ///< driver units (see docs/DEVICES.md)
  double gear_ratio = 30.0;
  double encoder_counts_per_rad = 624339.0;  ///< at the output, firmware POS_Conversion
  double loop_rate_hz = 3000.0;              ///< velocity-loop update rate
  // Firmware.
  double firmware_rate_hz = 10.0;         ///< main loop rate
  double firmware_accel = 50000.0;        ///< r0x36/r0x37 written at start-up
  double joint_limit = 1.4835;            ///< firmware joint-limit rule [rad]
};

/// Applies the keys of a `servo:` YAML map onto `p`. Unknown keys, non-numbers and non-finite
/// values throw fssim::InputError naming the file, the line and the key.
void applyServoOverrides(const YAML::Node& node, const YamlCtx& ctx, ServoParams& p);

}  // namespace fssim
