#pragma once
// Internal to sim/control: the stability bound of a proportional loop that runs every h [s] on
// a measurement one tick old (the ground station's telemetry or motion capture):
// e_{k+1} = e_k - g h e_{k-1} has both roots of z^2 - z + g h inside the unit circle iff g h < 1.

#include <fmt/format.h>

#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim::control {

/// Refuses gain g [1/s] with g h >= 1 as bad input at `key` of the scenario's control section;
/// `measured` names what is one tick old ("telemetry", "measurement").
inline void requireStableDelayedGain(const Scenario& s, int line, const std::string& key,
                                     double gain, double h, const char* measured) {
  if (gain * h < 1.0) return;
  throw InputError(s.file, line, key,
                   fmt::format("gain {} /s at the ground station's {} Hz makes the loop "
                               "unstable: with the {} one tick old it needs gain x "
                               "period < 1 (is {:.4g})",
                               gain, s.ground_rate_hz, measured, gain * h));
}

}  // namespace fssim::control
