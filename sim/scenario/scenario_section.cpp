#include "fssim/scenario/scenario_section.hpp"

#include <algorithm>
#include <stdexcept>

namespace fssim {

ScenarioSections::ScenarioSections(std::vector<SectionSpec> specs) : specs_(std::move(specs)) {
  std::sort(specs_.begin(), specs_.end(),
            [](const SectionSpec& a, const SectionSpec& b) { return a.key < b.key; });
  for (std::size_t i = 1; i < specs_.size(); ++i)
    if (specs_[i].key == specs_[i - 1].key)
      throw std::invalid_argument("two scenario sections named '" + specs_[i].key + "'");
}

const SectionSpec* ScenarioSections::find(const std::string& key) const {
  for (const SectionSpec& s : specs_)
    if (s.key == key) return &s;
  return nullptr;
}

}  // namespace fssim
