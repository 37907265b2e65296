#pragma once
/// @file servo_params.hpp
/// @brief Settings of one link's servo chain (Copley DEP-090-09 driver in programmed-velocity
/// mode + Harmonic Drive FHA-8C-30) and firmware, as read from the testbed YAML (`servo:` map of
/// a link type or a link). Defaults are the driver file's settings (thesis Appendix D) and the
/// firmware's constants (Appendix C). Raw driver settings keep their Copley units; the `*_unit`
/// fields say how each raw setting is read in SI, so every reading is a parameter. The readings
/// and why they were chosen are in docs/DEVICES.md.

#include <yaml-cpp/yaml.h>

#include <string>

#include "fssim/model/yaml_util.hpp"

namespace fssim {

struct ServoParams {
  // --- Velocity loop (Copley programmed-velocity mode), raw driver units -----------------------
  double vel_vp = 9984.0;          ///< velocity loop proportional gain Vp (r0x27)
  double vel_vi = 10000.0;         ///< velocity loop integral gain Vi (r0x28)
  double vel_gains_scalar = 8.0;   ///< velocity gains shift (r0x31): gains are divided by 2^this
  double vel_accel_limit = 500.0;  ///< velocity-loop acceleration limit (r0x36) in the driver file
  double vel_decel_limit = 500.0;  ///< velocity-loop deceleration limit (r0x37) in the driver file
  double vel_limit = 131072000.0;  ///< velocity-loop velocity limit (r0x3a) [0.1 counts/s]
  // --- Current loop and limits -----------------------------------------------------------------
  double current_cp = 55.0;          ///< current loop Cp (the current loop is taken as ideal)
  double current_ci = 19.0;          ///< current loop Ci (the current loop is taken as ideal)
  double peak_current = 4.25;        ///< user peak current limit [A] (r0x21 = 425 x 0.01 A)
  double continuous_current = 2.25;  ///< user continuous current limit [A] (r0x22 = 225 x 0.01 A)
  double peak_current_time = 1.0;    ///< I^2 t time at peak current before foldback [s] (r0x23)
  // --- Motor and gear, raw driver units --------------------------------------------------------
  double motor_torque_constant = 3060.0;    ///< r0x48, read with torque_constant_unit
  double motor_peak_torque = 13000.0;       ///< r0x4b, read with torque_unit
  double motor_continuous_torque = 6900.0;  ///< r0x4c, read with torque_unit
  double motor_inertia = 29000.0;           ///< r0x44, read with motor_inertia_unit
  double gear_ratio = 30.0;                 ///< harmonic gear N (output turns x N = motor turns)
  double encoder_counts_per_rad = 624339.0;  ///< counts per output radian, firmware POS_Conversion
  double loop_rate_hz = 3000.0;              ///< velocity-loop update rate [Hz]
  // --- Unit readings (SI per raw unit); see docs/DEVICES.md ------------------------------------
  /// Output torque per ampere per raw r0x48 unit: 1e-3 reads 3060 as 3.06 N m/A at the output.
  double torque_constant_unit = 1e-3;
  /// Output torque per raw r0x4b/r0x4c unit: 1e-3 reads 13000 as 13.0 N m at the output.
  double torque_unit = 1e-3;
  /// Motor-side inertia per raw r0x44 unit: 1e-10 kg m^2 (= 1e-6 kg cm^2), so 29000 is
  /// 2.9e-6 kg m^2 at the rotor and N^2 x that = 2.61e-3 kg m^2 at the output.
  double motor_inertia_unit = 1e-10;
  /// Acceleration per raw r0x36/r0x37 unit [counts/s^2]: Copley's 1000 counts/s^2.
  double accel_unit = 1000.0;
  /// Programmed velocity / velocity limit per raw unit [counts/s]: Copley's 0.1 counts/s.
  double velocity_unit = 0.1;
  /// Current command [A] per (raw gain / 2^shift) per (rad/s of output velocity error): the
  /// proportional gain in SI is Vp / 2^shift * vel_gain_unit [A/(rad/s)].
  double vel_gain_unit = 0.1;
  /// Integral gain rate [1/s]: the integral gain in SI is Vi / 2^shift * vel_gain_unit * this
  /// [A/rad].
  double vel_integral_rate = 2.0;
  // --- Firmware --------------------------------------------------------------------------------
  double firmware_rate_hz = 10.0;   ///< main loop rate [Hz]
  double firmware_accel = 50000.0;  ///< r0x36/r0x37 written at start-up (raw, accel_unit)
  double joint_limit = 1.4835;      ///< firmware joint-limit rule |q| [rad] (85 deg)
};

/// Largest |velocity command| [rad/s] the firmware can hand the driver: it writes
/// v encoder_counts_per_rad / velocity_unit into the driver's 32-bit signed velocity register,
/// so |v| <= (2^31 - 1) velocity_unit / encoder_counts_per_rad (343.96 rad/s with the defaults).
/// The twin's command decoder and Simulation::sendVelocityCommand refuse anything beyond.
inline double maxVelocityCommand(const ServoParams& p) {
  return 2147483647.0 * p.velocity_unit / p.encoder_counts_per_rad;
}

/// Applies the keys of a `servo:` YAML map onto `p`. Unknown keys, non-numbers and non-finite
/// values throw fssim::InputError naming the file, the line and the key.
void applyServoOverrides(const YAML::Node& node, const YamlCtx& ctx, ServoParams& p);

/// Checks that the settings can run (positive rates, limits, ratios, units); throws
/// fssim::InputError at `ctx` naming the offending key otherwise.
void validateServoParams(const ServoParams& p, const YAML::Node& at, const YamlCtx& ctx);

}  // namespace fssim
