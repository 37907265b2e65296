#pragma once
// The shipped scenarios (scenarios/*.yaml), sorted: tests that hold for every shipped scenario
// iterate over these, so a scenario added later is covered without touching them.

#include <algorithm>
#include <filesystem>
#include <vector>

#include "support/paths.hpp"

namespace fssim::test {

inline std::vector<std::filesystem::path> shippedScenarios() {
  std::vector<std::filesystem::path> out;
  for (const auto& e : std::filesystem::directory_iterator(sourceDir() / "scenarios"))
    if (e.path().extension() == ".yaml") out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace fssim::test
