#pragma once
// A short scenario and sweep files around it, in a temporary folder, for the sweep tests.
#include <string>

#include "fssim/sweep/spec.hpp"
#include "support/paths.hpp"

namespace fssim::sweep::test {

/// The nominal testbed, ideal servos, joint A moved by 20 deg in 0.3 s: 0.5 s of simulation.
inline const char* kShortScenario = R"(name: short
testbed: models/fss_marsman_nominal.yaml
bearing: ideal
timestep: 0.001
duration: 0.5
seed: 3
devices: {servo: ideal}
commands:
  - {type: move, link: A, start: 0.1, to_deg: 20, duration: 0.3, profile: cosine}
)";

class SweepFiles {
 public:
  explicit SweepFiles(const std::string& tag, const std::string& scenario = kShortScenario)
      : dir_(tag) {
    fssim::test::writeText(dir_ / "scenario.yaml", scenario);
  }
  /// Writes sweep.yaml ("scenario: scenario.yaml" first, then `body`) and parses it.
  SweepSpec spec(const std::string& body) const {
    fssim::test::writeText(file(), "scenario: scenario.yaml\n" + body);
    return loadSweep(file());
  }
  std::filesystem::path file() const { return dir_ / "sweep.yaml"; }
  const fssim::test::TempDir& dir() const { return dir_; }

 private:
  fssim::test::TempDir dir_;
};

}  // namespace fssim::sweep::test
