// Fuzzes the captures-CSV reader: parseCsv, then readCaptures / readManeuvers /
// maneuversFromCaptures against the nominal testbed, may only throw fssim::InputError.
#include <cstdint>
#include <string>

#include "fssim/calibrate/captures.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"

namespace {
const fssim::Testbed& testbed() {
  static const fssim::Testbed tb =
      fssim::loadTestbed(FSSIM_SOURCE_DIR "/models/fss_marsman_nominal.yaml");
  return tb;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const fssim::Testbed& tb = testbed();
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::vector<int> links = {0, 1, 2, 3};
  try {
    const fssim::calib::CsvTable t = fssim::calib::parseCsv(text, "fuzz.csv");
    if (fssim::calib::isManeuverTable(t)) {
      (void)fssim::calib::readManeuvers(t, tb, links);
    } else {
      try {
        (void)fssim::calib::readCaptures(t, tb, 3, links);
      } catch (const fssim::InputError&) {
      }
      (void)fssim::calib::maneuversFromCaptures(t, tb, links);
    }
  } catch (const fssim::InputError&) {
  }
  return 0;
}
