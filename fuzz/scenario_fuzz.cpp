// Fuzzes the scenario loader on YAML text: parseScenario (after YAML::Load), every part's
// section (builtinSections()) included (reactionless: plans at load), may only throw
// fssim::InputError. Shipped
// testbeds are found through FSSIM_DATA_DIR (set to the source tree at start-up unless given),
// so seeds name `testbed: models/...` as the shipped scenarios do. Anything else escaping, and
// any sanitizer report, is a finding.
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fuzz_yaml.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("FSSIM_DATA_DIR", FSSIM_SOURCE_DIR, 0);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::optional<YAML::Node> root = fssim::fuzz::loadYaml(data, size);
  if (!root) return 0;
  try {
    (void)fssim::parseScenario(*root, "fuzz.yaml");
  } catch (const fssim::InputError&) {
  }
  return 0;
}
