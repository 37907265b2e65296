// Fuzzes the recorded-states CSV reader: parseStateCsv may only throw fssim::InputError.
#include <cstdint>
#include <string>

#include "fssim/model/yaml_util.hpp"
#include "fssim/render/state_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const fssim::StateTable s = fssim::parseStateCsv(text, "fuzz.csv");
    // Interpolation over the accepted table (its documented precondition: rows > 0).
    (void)fssim::interpolateBasePose(s, 0.5 * (s.tBegin() + s.tEnd()));
  } catch (const fssim::InputError&) {
  }
  return 0;
}
