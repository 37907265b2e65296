#include "fssim/devices/torque_sensor.hpp"

#include <algorithm>
#include <cmath>

namespace fssim::devices {

TorqueSensor::TorqueSensor(const TorqueSensorParams& p, uint64_t seed, uint64_t stream)
    : p_(p), rng_(seed, stream) {
  // Counts per N m: bridge [V/N m] x HX711 [counts/V] (+-0.5 V_ref/gain spans 2^bits counts).
  const double volts_per_nm = p_.sensitivity * 1e-3 * p_.excitation_v / p_.rated_torque;
  const double counts_per_volt = std::ldexp(1.0, p_.bits) * p_.gain / p_.adc_ref_v;
  counts_per_nm_ = volts_per_nm * counts_per_volt;
}

int32_t TorqueSensor::readRaw(double tau) {
  // Bridge: linear up to the overload torque, flat beyond.
  const double tau_max = p_.rated_torque * p_.overload;
  const double tau_b = std::clamp(tau, -tau_max, tau_max);
  const double mid = std::ldexp(1.0, p_.bits - 1);
  double counts = mid + p_.offset_counts + tau_b * counts_per_nm_;
  if (p_.noise_counts > 0.0) counts += p_.noise_counts * rng_.normal();
  // 24-bit converter: integer, clipped at the ends of its range.
  const double top = std::ldexp(1.0, p_.bits) - 1.0;
  return static_cast<int32_t>(std::clamp(std::round(counts), 0.0, top));
}

void TorqueSensor::tareAtStartup() {
  if (!p_.tare) return;
  // scale.tare(): mean of the zero-load readings, kept as the offset from mid-scale.
  double sum = 0.0;
  const int n = std::max(1, p_.tare_samples);
  for (int i = 0; i < n; ++i) sum += readRaw(0.0);
  tare_ = std::round(sum / n) - std::ldexp(1.0, p_.bits - 1);
}

double TorqueSensor::convert(int32_t raw) const {
  // Firmware: torque = (reading - 8388608) / 487848.1 * 0.33, here after the tare.
  const double mid = std::ldexp(1.0, p_.bits - 1);
  return (static_cast<double>(raw) - tare_ - mid) / p_.counts_per_mv * p_.nm_per_mv;
}

double TorqueSensor::read(double tau) { return convert(readRaw(tau)); }

double TorqueSensor::scaleFactor() const { return counts_per_nm_ * quantum(); }

double TorqueSensor::saturationTorque() const {
  // The bridge's flat top, or the ADC's end of range if that comes first.
  const double adc_half = std::ldexp(1.0, p_.bits - 1);
  return std::min(p_.rated_torque * p_.overload, adc_half / counts_per_nm_) * scaleFactor();
}

}  // namespace fssim::devices
