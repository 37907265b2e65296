// Fuzzes the scenario loader on YAML text: parseScenario (after YAML::Load), every registered
// section included (reactionless: plans at load), may only throw fssim::InputError. Shipped
// testbeds are found through FSSIM_DATA_DIR (set to the source tree at start-up unless given),
// so seeds name `testbed: models/...` as the shipped scenarios do. Anything else escaping, and
// any sanitizer report, is a finding.
#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/simulation.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ::setenv("FSSIM_DATA_DIR", FSSIM_SOURCE_DIR, 0);
  fssim::registerBuiltinSections();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception&) {
    return 0;
  }
  try {
    (void)fssim::parseScenario(root, "fuzz.yaml");
  } catch (const fssim::InputError&) {
  }
  return 0;
}
