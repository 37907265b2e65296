// Fuzzes the testbed loader on YAML text: parseTestbed (after YAML::Load) may only throw
// fssim::InputError (bad input) or YAML::Exception from YAML::Load itself (a syntax error; the
// file loader turns it into InputError). Anything else, and any sanitizer report, is a finding.
#include <cstdint>
#include <optional>
#include <string>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fuzz_yaml.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::optional<YAML::Node> root = fssim::fuzz::loadYaml(data, size);
  if (!root) return 0;
  try {
    const fssim::Testbed tb = fssim::parseTestbed(*root, "fuzz.yaml");
    // What the loader accepted, the MJCF writer must write (every bearing model may refuse pads
    // only with InputError).
    for (const auto b : {fssim::BearingModel::Ideal, fssim::BearingModel::Contact}) {
      fssim::ModelOptions opt;
      opt.bearing = b;
      (void)fssim::generateMjcf(tb, opt);
    }
  } catch (const fssim::InputError&) {
  }
  return 0;
}
