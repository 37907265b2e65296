#include "fssim/model/servo_params.hpp"

#include <fmt/format.h>

#include <utility>
#include <vector>

#include "fssim/model/yaml_util.hpp"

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
      {"motor_inertia", &ServoParams::motor_inertia},
      {"gear_ratio", &ServoParams::gear_ratio},
      {"encoder_counts_per_rad", &ServoParams::encoder_counts_per_rad},
      {"loop_rate_hz", &ServoParams::loop_rate_hz},
      {"firmware_rate_hz", &ServoParams::firmware_rate_hz},
      {"firmware_accel", &ServoParams::firmware_accel},
      {"joint_limit", &ServoParams::joint_limit},
  };
  return keys;
}
}  // namespace

void applyServoOverrides(const YAML::Node& node, const YamlCtx& ctx, ServoParams& p) {
  std::vector<std::string> allowed;
  for (const auto& k : servoKeys()) allowed.push_back(k.first);
  checkMap(node, ctx, allowed);
  for (const auto& [key, member] : servoKeys()) {
    if (node[key]) p.*member = readDouble(node[key], ctx / key);
  }
}

}  // namespace fssim
