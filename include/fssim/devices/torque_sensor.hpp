#pragma once
/// @file torque_sensor.hpp
/// @brief The joint torque measurement chain: FUTEK TFF400 reaction torque sensor (strain
/// bridge) read by a SparkFun HX711 24-bit ADC (channel A, gain 128), tared at start-up, and
/// converted to N m with the firmware's formula. Pure model, no MuJoCo.
///
/// torque -> bridge: s = clamp(tau, +-rated * overload) / rated * sensitivity [mV/V];
/// bridge -> ADC: counts = mid + offset + round(s * 1e-3 * V_exc * gain / V_ref * 2^24 + noise),
/// clamped to [0, 2^24 - 1] (the HX711 reads +-0.5 V_ref / gain full scale);
/// tare: the mean of `tare_samples` zero-load readings minus the mid-scale is subtracted;
/// firmware: tau_read = (reading - tare - mid) / counts_per_mv * nm_per_mv.

#include <cstdint>

#include "fssim/devices/rng.hpp"

namespace fssim::devices {

struct TorqueSensorParams {
  double rated_torque = 2.8246;    ///< TFF400 rated range, 400 in-oz [N m]
  double sensitivity = 1.9873;     ///< bridge output at the rated torque [mV/V]
  double overload = 1.0;           ///< bridge output is linear up to overload x rated, flat beyond
  double excitation_v = 4.3;       ///< bridge excitation = HX711 AVDD [V]
  double adc_ref_v = 4.3;          ///< HX711 reference = the same AVDD (ratiometric) [V]
  double gain = 128.0;             ///< HX711 channel A gain
  int bits = 24;
  double offset_counts = -14608.0; ///< zero-load reading minus mid-scale (8374000 - 8388608)
  double noise_counts = 0.0;       ///< Gaussian noise per reading, 1 sigma [counts]
  int tare_samples = 10;           ///< readings averaged by tare() at start-up
  bool tare = true;                ///< subtract the start-up tare (see docs/DEVICES.md)
  double counts_per_mv = 487848.1; ///< firmware conversion constant [counts/mV]
  double nm_per_mv = 0.33;         ///< firmware conversion constant [N m/mV]
};

class TorqueSensor {
 public:
  TorqueSensor() = default;
  TorqueSensor(const TorqueSensorParams& p, uint64_t seed, uint64_t stream);

  /// Start-up tare with no load on the sensor (the firmware's scale.tare()).
  void tareAtStartup();
  /// One raw 24-bit ADC reading (offset binary, mid-scale 2^23) for the carried torque [N m].
  int32_t readRaw(double tau);
  /// One reading through the whole chain, as the firmware reports it [N m].
  double read(double tau);
  /// Converts a raw reading with the tare and the firmware's formula [N m].
  double convert(int32_t raw) const;

  /// Firmware torque per count [N m] (the reported torque's quantum).
  double quantum() const { return p_.nm_per_mv / p_.counts_per_mv; }
  /// Ratio reported/true torque of the noise-free chain (1 when the firmware's constants match
  /// the hardware; the default, like the lab, over-reads by about 2%).
  double scaleFactor() const;
  /// Largest torque magnitude the chain reports before saturating [N m].
  double saturationTorque() const;
  double tareOffset() const { return tare_; }
  const TorqueSensorParams& params() const { return p_; }

 private:
  TorqueSensorParams p_;
  Rng rng_;
  double counts_per_nm_ = 0.0;
  double tare_ = 0.0;  ///< counts subtracted after tare (0 before)
};

}  // namespace fssim::devices
