#include "fssim/scenario/scenario_section.hpp"

#include <algorithm>
#include <map>
#include <mutex>

namespace fssim {

namespace {

struct Registry {
  std::mutex mutex;
  std::map<std::string, SectionSpec> sections;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void registerScenarioSection(SectionSpec spec) {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::string key = spec.key;
  r.sections[key] = std::move(spec);
}

std::vector<SectionSpec> scenarioSections() {
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<SectionSpec> out;
  for (const auto& [key, spec] : r.sections) out.push_back(spec);
  return out;
}

}  // namespace fssim
