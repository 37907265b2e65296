#pragma once
// The C++ objects behind fssim.Scenario, fssim.Simulation and fssim.RunResult.

#include <filesystem>
#include <memory>

#include "fssim/render/renderer.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::py {

/// A loaded scenario (immutable, shared with the simulations opened from it).
struct ScenarioRef {
  std::shared_ptr<const Scenario> s;
};

/// A Simulation and the renderer its render() calls reuse (made on first use, kept while the
/// size, camera and overlays stay the same).
struct SimRef {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Renderer> renderer;
};

/// A finished run: what it recorded, with the scenario and compiled model it ran on (for
/// writing its files and rendering its stills). Immutable: arrays of it are views.
struct RunRef {
  std::shared_ptr<const Scenario> scenario;
  CompiledModelPtr model;
  RunResult r;
};

/// `p` as given when it exists or is absolute; otherwise the shipped file of that relative
/// name when the data folders have one (fssim/util/data_paths.hpp), else `p`.
std::filesystem::path inputPath(const std::filesystem::path& p);

/// Runs `sim` to its scenario's end (GIL released) into a RunRef.
std::shared_ptr<RunRef> runToEnd(Simulation& sim, double max_duration, int state_every,
                                 bool progress);

}  // namespace fssim::py
