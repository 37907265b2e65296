// Strict reading of the scenario's `devices:` map and of per-link servo overrides.

#include "fssim/devices/device_config.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/devices/disturbances.hpp"
#include "fssim/devices/servo_drive.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::devices {
namespace {

const YamlCtx kCtx{"scenario.yaml", "devices"};

DeviceConfig parse(const std::string& text) { return parseDeviceConfig(YAML::Load(text), kCtx); }

TEST(DeviceConfig, DefaultsAreIdealExceptTheEmulatedServo) {
  const DeviceConfig c = parse("{}");
  EXPECT_EQ(c.servo, ServoMode::Emulated);
  EXPECT_FALSE(c.hasDisturbances());
  EXPECT_EQ(c.torque_sensor.noise_counts, 0.0);
  EXPECT_EQ(c.telemetry_loss, 0.0);
  EXPECT_EQ(c.mocap.position_sigma, 0.0);
}

TEST(DeviceConfig, ReadsEverySection) {
  const DeviceConfig c = parse(R"(
servo: ideal
firmware_phase: random
torque_sensor: {noise_counts: 2000, tare: false}
telemetry: {loss: 0.05, reorder: 0.01}
bearings:
  drag_time_constant: 60
  pads:
    base: {drag: 0.2, misalignment: [0.002, 0.0]}
    C_pad: {misalignment: [0.0, -0.001]}
  tubing_damping: {A: 0.001, B: 0.002}
table_tilt: {angle_urad: 50, direction_deg: 90}
mocap: {position_sigma: 0.0005, angle_sigma_deg: 0.1}
)");
  EXPECT_EQ(c.servo, ServoMode::Ideal);
  EXPECT_TRUE(c.random_firmware_phase);
  EXPECT_EQ(c.torque_sensor.noise_counts, 2000.0);
  EXPECT_FALSE(c.torque_sensor.tare);
  EXPECT_EQ(c.telemetry_loss, 0.05);
  EXPECT_EQ(c.drag_time_constant, 60.0);
  ASSERT_EQ(c.pads.size(), 2u);
  EXPECT_EQ(c.pads[1].target, "C_pad");
  EXPECT_EQ(c.tubing_per_link.size(), 2u);
  EXPECT_NEAR(c.tilt.angle, 50e-6, 1e-18);
  EXPECT_NEAR(c.tilt.direction, M_PI / 2, 1e-15);
  EXPECT_NEAR(c.mocap.angle_sigma, 0.1 * M_PI / 180, 1e-15);
  EXPECT_TRUE(c.hasDisturbances());
}

TEST(DeviceConfig, UnknownKeyGetsADidYouMean) {
  try {
    parse("table_tilt: {angle_urad: 5, direction_dg: 3}");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("direction_deg"));
    EXPECT_EQ(e.file(), "scenario.yaml");
  }
  EXPECT_THROW(parse("telemtry: {loss: 0.1}"), InputError);
  EXPECT_THROW(parse("telemetry: {loss: 1.5}"), InputError);
  EXPECT_THROW(parse("servo: perfect"), InputError);
  EXPECT_THROW(parse("torque_sensor: {noise_counts: -1}"), InputError);
  EXPECT_THROW(parse("bearings: {pads: {base: {drag: [1, 2]}}}"), InputError);
}

TEST(DeviceConfig, UnknownPadOrLinkNameIsAnInputError) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  const DeviceConfig bad_pad = parse("bearings: {pads: {base_pad7: {drag: 1}}}");
  try {
    DisturbanceModel dm(tb, bad_pad, kCtx);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("base_pad7"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("did you mean"));
  }
  EXPECT_THROW(DisturbanceModel(tb, parse("bearings: {tubing_damping: {Q: 1}}"), kCtx),
               InputError);
}

TEST(ServoParams, OverridesAreStrictAndValidated) {
  ServoParams p;
  const YamlCtx ctx{"tb.yaml", "link_types.marsman.servo"};
  applyServoOverrides(YAML::Load("{vel_vp: 5000, torque_constant_unit: 1.0e-5}"), ctx, p);
  EXPECT_EQ(p.vel_vp, 5000.0);
  EXPECT_EQ(p.torque_constant_unit, 1e-5);
  EXPECT_THROW(applyServoOverrides(YAML::Load("{vel_pv: 1}"), ctx, p), InputError);
  EXPECT_THROW(applyServoOverrides(YAML::Load("{loop_rate_hz: 0}"), ctx, p), InputError);
  ServoParams q;
  EXPECT_THROW(applyServoOverrides(YAML::Load("{continuous_current: 5}"), ctx, q), InputError);
}

}  // namespace
}  // namespace fssim::devices

namespace fssim::devices {
namespace {

TEST(ServoParams, ReflectedRotorInertiaIsTheTestbedArmature) {
  // 29000 x 1e-6 kg cm^2 x 30^2 against `armature: 0.00261` of the shipped testbeds.
  constexpr double kArmatureRel = 0.001;
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml"));
  for (const Link& L : tb.links)
    EXPECT_NEAR(reflectedInertia(L.servo), L.armature, kArmatureRel * L.armature) << L.name;
}

}  // namespace
}  // namespace fssim::devices
