#pragma once
/// @file device_config.hpp
/// @brief What the emulated devices do in one scenario: the scenario YAML's `devices:` map.
/// Every imperfection is off by default (no noise, no loss, no drag, no tilt); the servo chain is
/// emulated by default and can be replaced by an ideal velocity servo.
///
/// ```yaml
/// devices:
///   servo: emulated            # emulated | ideal
///   firmware_phase: zero       # zero | random: time of each link's first 10 Hz tick
///   torque_sensor: {noise_counts: 2000, offset_counts: -14608, tare: true, overload: 1.0}
///   telemetry: {loss: 0.02, reorder: 0.01}
///   bearings:
///     drag_time_constant: 60   # [s] every body: c_body = m_body / tau, shared by its pads
///     pads:                    # by body name (all its pads) or pad site name (base_pad0, A_pad)
///       base: {drag: 0.2, misalignment: [0.002, 0.0]}  # [N s/m], [N] in the body frame
///       C_pad: {misalignment: [0.0, -0.001]}
///     tubing_damping: 0.001    # [N m s/rad] between each link and its parent, or {A: .., B: ..}
///   table_tilt: {angle_urad: 50, direction_deg: 30}  # downhill direction about I z from I x
///   table_map: granite.yaml    # height field z(x, y) (table_map.hpp), relative to this file
///   tube: {stiffness: 0.05, damping: 0.1, anchor: [0.0, 1.5], attach: [-0.16, 0.0]}
///   mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.05}
/// ```

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/devices/table_map.hpp"
#include "fssim/devices/torque_sensor.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::devices {

enum class ServoMode {
  Emulated,  ///< Copley velocity loop, limits, encoder quantization (servo_drive.hpp)
  Ideal,     ///< joints follow the driver's velocity profile (the programmed velocity ramped by
             ///< its acceleration limits) exactly while the actuator torque range allows, by a
             ///< deadbeat loop on MuJoCo's joint-space mass matrix (docs/DEVICES.md)
};

/// An imperfection of one air pad, or of all pads of one body.
struct PadImperfection {
  std::string target;  ///< body name (`base`, a link) or pad site name (`base_pad<k>`, `<link>_pad`)
  double drag = 0.0;   ///< viscous air-film drag on the pad's horizontal velocity [N s/m]
  Eigen::Vector2d misalignment = Eigen::Vector2d::Zero();  ///< constant force in the body frame [N]
  int line = 0;        ///< YAML line, for messages
};

struct TiltConfig {
  double angle = 0.0;      ///< table tilt [rad] (YAML: angle_urad)
  double direction = 0.0;  ///< downhill direction in I, about z from x [rad] (YAML: direction_deg)
};

/// The air tube as a spring-damper from its anchor on the table to its attach point on the base:
/// f = -k (p_att - anchor)_xy - c (v_att)_xy at the attach point (zero rest length: the tube's
/// pull grows with the distance from where it hangs), beside `bearings.tubing_damping`.
struct TubeConfig {
  double stiffness = 0.0;                            ///< k [N/m]
  double damping = 0.0;                              ///< c [N s/m]
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();  ///< in I [m]
  Eigen::Vector2d attach = Eigen::Vector2d::Zero();  ///< in the base frame B, at CoM height [m]
  bool on() const { return stiffness > 0.0 || damping > 0.0; }
};

struct MocapConfig {
  double position_sigma = 0.0;  ///< VICON position noise, 1 sigma [m]
  double angle_sigma = 0.0;     ///< VICON theta_z noise, 1 sigma [rad] (YAML: angle_sigma_deg)
};

struct DeviceConfig {
  ServoMode servo = ServoMode::Emulated;
  bool random_firmware_phase = false;
  TorqueSensorParams torque_sensor;  ///< noise_counts = 0 by default
  double telemetry_loss = 0.0;       ///< probability a datagram is lost
  double telemetry_reorder = 0.0;    ///< probability a datagram arrives after the next one
  double drag_time_constant = 0.0;   ///< [s]; 0 = off
  std::vector<PadImperfection> pads;
  double tubing_damping = 0.0;                 ///< default for every link [N m s/rad]
  std::vector<std::pair<std::string, double>> tubing_per_link;  ///< overrides by link name
  TiltConfig tilt;
  TableField table;  ///< `table_map:` (empty: flat)
  TubeConfig tube;
  MocapConfig mocap;

  /// True when any bearing/table disturbance is on.
  bool hasDisturbances() const;
};

/// Reads a `devices:` map strictly: unknown keys (with a did-you-mean), wrong types, negative
/// probabilities/noise throw fssim::InputError. Names of bodies and pads are checked against a
/// testbed by DeviceSet / DisturbanceModel (checkNames()).
DeviceConfig parseDeviceConfig(const YAML::Node& node, const fssim::YamlCtx& ctx);

}  // namespace fssim::devices
