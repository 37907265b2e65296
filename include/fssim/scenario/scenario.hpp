#pragma once
/// @file scenario.hpp
/// @brief A scenario: which testbed, how it is simulated, what the ground station commands,
/// when captures are taken and what is written. A pure description (no MuJoCo): read from a
/// scenario YAML file (scenarios/*.yaml; the format is documented in docs/SCENARIOS.md) and
/// validated on load; every problem is an fssim::InputError naming the file, the line and the
/// key, before anything runs or is written. What needs the compiled model (the MJCF
/// generator's checks, the devices' timestep bound, camera names) is checked once, where the
/// model is compiled (fssim/simulation/simulation.hpp), and blamed on the keys recorded in
/// Scenario::where.
///
/// Sections that other parts define (e.g. `reactionless:`) plug into the loader through
/// scenario_section.hpp; their results are kept in Scenario::sections.
///
/// A Scenario is immutable once loaded; a Simulation (fssim/simulation/simulation.hpp) runs it.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fssim/devices/device_config.hpp"
#include "fssim/model/model_options.hpp"
#include "fssim/model/testbed.hpp"
#include "fssim/scenario/command_plan.hpp"
#include "fssim/scenario/render_request.hpp"

namespace fssim {

/// One entry of the scenario's `commands:` list, as written (for messages and the summary).
struct ScenarioCommand {
  std::string type;        ///< step | ramp | sequence | move | target
  std::vector<int> links;  ///< links it commands
  double t0 = 0.0;         ///< start [s]
  double t1 = 0.0;         ///< end [s] (for an open-ended target: the end of its hold)
  int line = 0;            ///< YAML line
  bool capture = false;    ///< move: capture at rest after it
  double q_from = 0.0;     ///< move: planned start position [rad]
  double q_to = 0.0;       ///< move: planned end position [rad]
};

/// When the system counts as "at rest" for a capture.
struct RestCriteria {
  double qvel_tol = 1e-3;  ///< every generalized velocity below this [rad/s or m/s]
  double hold = 0.2;       ///< ... continuously for this long [s]
  double timeout = 5.0;    ///< capture anyway (flagged not at rest) this long after the request
};

/// A capture request: at a fixed time, or at the first rest after a time.
struct CaptureRequest {
  enum class Trigger { Time, Rest };
  Trigger trigger = Trigger::Time;
  double t = 0.0;     ///< [s]
  std::string label;  ///< "t=0", "after move 3 (B)", ...
};

/// What is written, and where.
struct OutputOptions {
  std::filesystem::path dir;  ///< default out/<scenario name>
  bool telemetry = true;      ///< telemetry.csv
  bool state = true;          ///< state.csv
  bool captures = true;       ///< captures.csv
  int state_every = 1;        ///< one state row every N physics steps
  /// Run even when the expected outputs exceed kLargeOutputBytes (simulation/output_estimate.hpp;
  /// YAML `allow_large_output`, or `fssim run --allow-large-output`).
  bool allow_large = false;
};

/// Where a key was written (for errors found after loading).
struct KeyLocation {
  std::string key;  ///< dotted key path ("timestep", "bearing")
  int line = 0;     ///< 1-based line; the line of the scenario map when the key is absent
};

/// The keys that checks against the compiled model blame.
struct ScenarioOrigin {
  KeyLocation model;     ///< `bearing` when given, else `testbed` (the MJCF generator's checks)
  KeyLocation timestep;  ///< `timestep` when given, else the scenario map
  KeyLocation state_every;  ///< `outputs.state_every` when given, else `outputs` or the map
};

/// Base of what a registered section keeps in Scenario::sections.
struct ScenarioSectionData {
  virtual ~ScenarioSectionData() = default;
};

struct Scenario {
  std::string name;
  std::string file;          ///< the scenario file
  std::string testbed_file;  ///< the testbed it names (resolved path)
  Testbed testbed;           ///< with the scenario's overrides applied
  BearingModel bearing = BearingModel::Ideal;
  Integrator integrator = Integrator::RK4;
  double timestep = 0.001;  ///< [s] (the scenario's, else the testbed's default)
  double duration = 0.0;    ///< [s]
  long steps = 0;           ///< duration / timestep, a whole number
  uint64_t seed = 0;
  devices::DeviceConfig devices;
  YamlCtx devices_ctx;           ///< where `devices:` was written (for name checks)
  double ground_rate_hz = 10.0;  ///< ground-station loop rate (default: the firmware's)
  long steps_per_tick = 100;     ///< physics steps per ground-station tick

  Eigen::VectorXd q_initial;  ///< initial joint positions [rad], link order
  Eigen::Vector3d base_initial = Eigen::Vector3d::Zero();  ///< x, y [m], yaw [rad]

  std::vector<ScenarioCommand> commands;
  CommandPlan plan;
  std::vector<CaptureRequest> captures;  ///< sorted by time
  RestCriteria rest;
  OutputOptions outputs;
  std::vector<RenderRequest> render;
  ScenarioOrigin where;
  /// Input that is accepted but that a lab would only type by mistake (a command beyond the
  /// driver's velocity limit, a move shorter than a tenth of a ground-station period), each as an
  /// InputError's text "FILE:LINE: key 'KEY': MESSAGE". They flag the run (summary.json
  /// `input_warnings`, `flagged`) and `fssim run` prints them on stderr before it runs.
  std::vector<std::string> warnings;
  /// Results of the registered sections present in the file, by their key.
  std::map<std::string, std::shared_ptr<const ScenarioSectionData>> sections;

  /// The data of section `key` as T, or nullptr when the file has no such section.
  template <class T>
  const T* section(const std::string& key) const {
    const auto it = sections.find(key);
    return it == sections.end() ? nullptr : dynamic_cast<const T*>(it->second.get());
  }
};

class ScenarioSections;

/// Reads and validates a scenario file accepting the sections of `sections`
/// (scenario_section.hpp) beside the core keys; any other top-level key is an InputError. A
/// relative testbed path is looked up as fssim/util/data_paths.hpp says (beside the scenario
/// file and above it, then the data folders). With every part's sections:
/// fssim/sections/builtin_sections.hpp.
Scenario loadScenario(const std::filesystem::path& path, const ScenarioSections& sections);

/// Same, from a parsed document; `file` names it in messages and anchors relative paths.
Scenario parseScenario(const YAML::Node& root, const std::filesystem::path& file,
                       const ScenarioSections& sections);

/// How the scenario's testbed becomes its model: its bearing model, integrator and timestep
/// (the one Scenario -> ModelOptions; the offscreen framebuffer at its default size).
ModelOptions modelOptions(const Scenario& s);

/// Enlarges the offscreen framebuffer of `o` to hold every request of `renders`.
void fitRenders(ModelOptions& o, const std::vector<RenderRequest>& renders);

/// The default scenario (`fssim run` with no argument): scenarios/default.yaml of the data
/// folders (data_paths.hpp).
std::filesystem::path defaultScenarioPath();

}  // namespace fssim
