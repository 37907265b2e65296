// Torque sensor chain (FUTEK TFF400 + HX711 + firmware formula): tare, resolution,
// quantization, saturation, reproducibility.

#include "fssim/devices/torque_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fssim::devices {
namespace {

// The FUTEK's stated resolution [N m].
constexpr double kResolution = 0.003;

// Firmware constants that match the hardware chain (counts per mV at the HX711 input, N m per
// mV of bridge output), so that the reported torque has no scale error.
TorqueSensorParams matched() {
  TorqueSensorParams p;
  p.counts_per_mv = std::ldexp(1.0, p.bits) * p.gain / p.adc_ref_v * 1e-3;
  p.nm_per_mv = p.rated_torque / (p.sensitivity * p.excitation_v);
  return p;
}

TEST(TorqueSensor, ZeroLoadReadsAboutZeroAfterTare) {
  TorqueSensorParams p;
  p.noise_counts = 2000.0;
  TorqueSensor s(p, 11, 0);
  s.tareAtStartup();
  const int n = 2000;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) sum += s.read(0.0);
  // Mean within 4 standard errors of the noise plus the tare's own error (mean of 10 readings).
  const double sigma = p.noise_counts * s.quantum();
  EXPECT_NEAR(sum / n, 0.0, 4.0 * sigma / std::sqrt(n) + 4.0 * sigma / std::sqrt(10.0));
  // Without the tare the zero-load offset of the HX711 shows (8374000 - 8388608 counts).
  p.tare = false;
  p.noise_counts = 0.0;
  TorqueSensor raw(p, 11, 0);
  raw.tareAtStartup();
  EXPECT_NEAR(raw.read(0.0), p.offset_counts * raw.quantum(), 1e-12);
  EXPECT_LT(raw.read(0.0), -0.009);
}

TEST(TorqueSensor, KnownTorqueReadsBackWithinTheResolution) {
  TorqueSensor s(matched(), 1, 0);
  s.tareAtStartup();
  EXPECT_NEAR(s.scaleFactor(), 1.0, 1e-12);
  for (double tau = -2.8; tau <= 2.8; tau += 0.1) {
    EXPECT_NEAR(s.read(tau), tau, kResolution) << tau;
    EXPECT_NEAR(s.read(tau), tau, s.quantum()) << tau;  // noise-free: one count
  }
}

TEST(TorqueSensor, LabFirmwareConstantsOverReadBySeveralPercent) {
  // The firmware's 487848.1 counts/mV and 0.33 N m/mV against the ratiometric chain.
  TorqueSensor s(TorqueSensorParams{}, 1, 0);
  s.tareAtStartup();
  const TorqueSensorParams& p = s.params();
  const double expected_scale = p.sensitivity / p.rated_torque * std::ldexp(1.0, 31) * 1e-3 *
                                p.nm_per_mv / p.counts_per_mv;
  EXPECT_NEAR(s.scaleFactor(), expected_scale, 1e-12);
  EXPECT_GT(s.scaleFactor(), 1.015);
  EXPECT_LT(s.scaleFactor(), 1.03);
  for (double tau = -2.5; tau <= 2.5; tau += 0.25)
    EXPECT_NEAR(s.read(tau), s.scaleFactor() * tau, s.quantum());
  // Small torques still read within the resolution.
  EXPECT_NEAR(s.read(0.1), 0.1, kResolution);
}

TEST(TorqueSensor, ReadingsAreQuantized) {
  TorqueSensorParams p;
  p.noise_counts = 50.0;
  TorqueSensor s(p, 5, 0);
  s.tareAtStartup();
  const double q = s.quantum();
  for (int k = 0; k < 200; ++k) {
    const double r = s.read(0.01 * k);
    EXPECT_NEAR(r / q, std::round(r / q), 1e-6) << r;
  }
  // Torques closer than a count give the same reading.
  TorqueSensor quiet(TorqueSensorParams{}, 5, 0);
  quiet.tareAtStartup();
  const double c = 1.0 / (quiet.scaleFactor() / quiet.quantum());  // N m per count
  EXPECT_EQ(quiet.read(0.5), quiet.read(0.5 + 0.2 * c));
}

TEST(TorqueSensor, SaturatesBeyondTheRatedRange) {
  TorqueSensor s(TorqueSensorParams{}, 1, 0);
  s.tareAtStartup();
  const double sat = s.saturationTorque();
  EXPECT_NEAR(sat, s.params().rated_torque * s.scaleFactor(), s.quantum());
  EXPECT_NEAR(s.read(3.5), sat, s.quantum());
  EXPECT_NEAR(s.read(10.0), sat, s.quantum());
  EXPECT_NEAR(s.read(-10.0), -sat, s.quantum());
  EXPECT_LT(s.read(2.7), sat);
  // With a generous overload rating the 24-bit converter's end of range clips instead.
  TorqueSensorParams p;
  p.overload = 10.0;
  TorqueSensor wide(p, 1, 0);
  wide.tareAtStartup();
  const int32_t top = (1 << 24) - 1;
  EXPECT_EQ(wide.readRaw(20.0), top);
  EXPECT_EQ(wide.readRaw(-20.0), 0);
}

TEST(TorqueSensor, SameSeedSameReadings) {
  TorqueSensorParams p;
  p.noise_counts = 1000.0;
  TorqueSensor a(p, 9, 2), b(p, 9, 2), c(p, 10, 2);
  a.tareAtStartup();
  b.tareAtStartup();
  c.tareAtStartup();
  bool differs = false;
  for (int k = 0; k < 100; ++k) {
    const double ra = a.read(0.3), rb = b.read(0.3), rc = c.read(0.3);
    EXPECT_EQ(ra, rb);
    differs |= ra != rc;
  }
  EXPECT_TRUE(differs);
}

}  // namespace
}  // namespace fssim::devices
