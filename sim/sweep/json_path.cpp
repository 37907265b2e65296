#include "fssim/sweep/json_path.hpp"

#include <fmt/format.h>

#include <limits>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/param_space.hpp"

namespace fssim::sweep {

JsonLookup lookupNumber(const nlohmann::ordered_json& j, const std::vector<PathStep>& steps) {
  JsonLookup r;
  const nlohmann::ordered_json* n = &j;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const std::string here =
        i == 0 ? std::string("the document") : fmt::format("'{}'", keyPathText(steps, i));
    const PathStep& s = steps[i];
    if (s.index >= 0) {
      if (!n->is_array()) {
        r.why = fmt::format("{} is not a list", here);
        return r;
      }
      if (static_cast<std::size_t>(s.index) >= n->size()) {
        r.why = fmt::format("index {} past the end of {} ({} entries)", s.index, here, n->size());
        r.past_end = true;
        return r;
      }
      n = &(*n)[static_cast<std::size_t>(s.index)];
      continue;
    }
    if (!n->is_object()) {
      r.why = fmt::format("{} has no keys", here);
      return r;
    }
    const auto it = n->find(s.key);
    if (it == n->end()) {
      std::vector<std::string> keys;
      for (const auto& kv : n->items()) keys.push_back(kv.key());
      const std::string hint = closestMatch(s.key, keys);
      r.why = fmt::format("no key '{}' in {}{}", s.key, here,
                          hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint));
      return r;
    }
    n = &*it;
  }
  if (n->is_number()) {
    r.value = n->get<double>();
  } else if (n->is_boolean()) {
    r.value = n->get<bool>() ? 1.0 : 0.0;
  } else if (n->is_null()) {
    r.value = std::numeric_limits<double>::quiet_NaN();
  } else {
    r.why = fmt::format("'{}' is {}, not a number", keyPathText(steps, steps.size()),
                        n->is_object()  ? "an object"
                        : n->is_array() ? "a list"
                                        : "text");
    return r;
  }
  r.found = true;
  return r;
}

}  // namespace fssim::sweep
