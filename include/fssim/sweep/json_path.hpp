#pragma once
/// @file json_path.hpp
/// @brief A number picked from a JSON document by a dotted path ("base.drift.x",
/// "maneuvers[2].analytic.final_pos"): the `summary:` and `compare:` metrics of a sweep.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

/// Result of a lookup.
struct JsonLookup {
  bool found = false;
  double value = 0.0;  ///< numbers as they are, true/false as 1/0, null as NaN
  /// Why not: "no key 'drfit' in 'base' (did you mean 'drift'?)", "index 4 past the end of
  /// 'maneuvers' (2 entries)", "'base' is an object, not a number".
  std::string why;
  /// The path left the document through an array index past its end (the keys seen so far
  /// were right; a longer run may have that element).
  bool past_end = false;
};

/// Looks `steps` up in `j`.
JsonLookup lookupNumber(const nlohmann::ordered_json& j, const std::vector<PathStep>& steps);

}  // namespace fssim::sweep
