#pragma once
// The JSON of a timing summary in milliseconds, for twin.json and groundstation.json.
#include <nlohmann/json.hpp>

#include "fssim/twin/pacer.hpp"

namespace fssim::twin {

/// {n, mean, p50, p99, max} of `s` [s], in ms.
inline nlohmann::json timingMs(const TimingSummary& s) {
  return {{"n", s.n},
          {"mean", 1e3 * s.mean},
          {"p50", 1e3 * s.p50},
          {"p99", 1e3 * s.p99},
          {"max", 1e3 * s.max}};
}

}  // namespace fssim::twin
