#include "fssim/model/servo_params.hpp"

#include <fmt/format.h>

#include <utility>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "testbed_fields.hpp"

namespace fssim {

namespace {
// Key table: YAML key -> member. One place, so the allowed keys and the fields cannot drift.
const std::vector<std::pair<std::string, double ServoParams::*>>& servoKeys() {
  static const std::vector<std::pair<std::string, double ServoParams::*>> keys = {
      {"vel_vp", &ServoParams::vel_vp},
      {"vel_vi", &ServoParams::vel_vi},
      {"vel_gains_scalar", &ServoParams::vel_gains_scalar},
      {"vel_accel_limit", &ServoParams::vel_accel_limit},
      {"vel_decel_limit", &ServoParams::vel_decel_limit},
      {"vel_limit", &ServoParams::vel_limit},
      {"current_cp", &ServoParams::current_cp},
      {"current_ci", &ServoParams::current_ci},
      {"peak_current", &ServoParams::peak_current},
      {"continuous_current", &ServoParams::continuous_current},
      {"peak_current_time", &ServoParams::peak_current_time},
      {"motor_torque_constant", &ServoParams::motor_torque_constant},
      {"motor_peak_torque", &ServoParams::motor_peak_torque},
      {"motor_continuous_torque", &ServoParams::motor_continuous_torque},
      {"motor_inertia", &ServoParams::motor_inertia},
      {"gear_ratio", &ServoParams::gear_ratio},
      {"encoder_counts_per_rad", &ServoParams::encoder_counts_per_rad},
      {"loop_rate_hz", &ServoParams::loop_rate_hz},
      {"torque_constant_unit", &ServoParams::torque_constant_unit},
      {"torque_unit", &ServoParams::torque_unit},
      {"motor_inertia_unit", &ServoParams::motor_inertia_unit},
      {"accel_unit", &ServoParams::accel_unit},
      {"velocity_unit", &ServoParams::velocity_unit},
      {"vel_gain_unit", &ServoParams::vel_gain_unit},
      {"vel_integral_rate", &ServoParams::vel_integral_rate},
      {"firmware_rate_hz", &ServoParams::firmware_rate_hz},
      {"firmware_accel", &ServoParams::firmware_accel},
      {"joint_limit", &ServoParams::joint_limit},
  };
  return keys;
}
}  // namespace

std::vector<std::string> servoParamKeys() {
  std::vector<std::string> keys;
  for (const auto& k : servoKeys()) keys.push_back(k.first);
  return keys;
}

void applyServoOverrides(const YAML::Node& node, const YamlCtx& ctx, ServoParams& p) {
  checkMap(node, ctx, servoParamKeys());
  for (const auto& [key, member] : servoKeys()) {
    if (node[key]) p.*member = readDouble(node[key], ctx / key);
  }
  validateServoParams(p, node, ctx);
}

void validateServoParams(const ServoParams& p, const YAML::Node& at, const YamlCtx& ctx) {
  // Settings that divide or bound the loop must be positive; gains and rates may not be negative.
  const std::vector<std::pair<const char*, double>> positive = {
      {"vel_limit", p.vel_limit},
      {"peak_current", p.peak_current},
      {"continuous_current", p.continuous_current},
      {"peak_current_time", p.peak_current_time},
      {"motor_torque_constant", p.motor_torque_constant},
      {"motor_peak_torque", p.motor_peak_torque},
      {"gear_ratio", p.gear_ratio},
      {"encoder_counts_per_rad", p.encoder_counts_per_rad},
      {"loop_rate_hz", p.loop_rate_hz},
      {"torque_constant_unit", p.torque_constant_unit},
      {"torque_unit", p.torque_unit},
      {"accel_unit", p.accel_unit},
      {"velocity_unit", p.velocity_unit},
      {"vel_gain_unit", p.vel_gain_unit},
      {"firmware_rate_hz", p.firmware_rate_hz},
      {"firmware_accel", p.firmware_accel},
      {"vel_accel_limit", p.vel_accel_limit},
      {"vel_decel_limit", p.vel_decel_limit},
      {"joint_limit", p.joint_limit},
  };
  for (const auto& [key, v] : positive) {
    if (!(v > 0.0)) (ctx / key).fail(at, fmt::format("must be positive (is {})", v));
  }
  const std::vector<std::pair<const char*, double>> non_negative = {
      {"vel_vp", p.vel_vp},
      {"vel_vi", p.vel_vi},
      {"vel_gains_scalar", p.vel_gains_scalar},
      {"motor_inertia", p.motor_inertia},
      {"motor_inertia_unit", p.motor_inertia_unit},
      {"vel_integral_rate", p.vel_integral_rate},
      {"motor_continuous_torque", p.motor_continuous_torque},
  };
  for (const auto& [key, v] : non_negative) {
    if (v < 0.0) (ctx / key).fail(at, fmt::format("must not be negative (is {})", v));
  }
  if (p.continuous_current > p.peak_current)
    (ctx / "continuous_current")
        .fail(at, fmt::format("continuous current {} A exceeds the peak current {} A",
                              p.continuous_current, p.peak_current));
  if (p.loop_rate_hz < p.firmware_rate_hz)
    (ctx / "loop_rate_hz").fail(at, "the servo loop must run at least as fast as the firmware");
}

}  // namespace fssim
