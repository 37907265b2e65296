#pragma once
// The C++ objects behind fssim.Scenario, fssim.Simulation and fssim.RunResult.

#include <atomic>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "fssim/render/renderer.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "py_common.hpp"

namespace fssim::py {

/// A loaded scenario (immutable, shared with the simulations opened from it).
struct ScenarioRef {
  std::shared_ptr<const Scenario> s;
};

/// A Simulation and the renderer its render() calls reuse (made on first use, kept while the
/// size, camera and overlays stay the same). `in_use` names the call using it now (nullptr when
/// none): one call at a time (SimUse).
struct SimRef {
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<Renderer> renderer;
  mutable std::atomic<const char*> in_use{nullptr};
};

/// Raised (as fssim.SimulationBusyError, a RuntimeError) by a call on a Simulation another
/// thread is using: a Simulation serves one call at a time.
class SimulationBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Held for the whole of every call on a SimRef (its state, its devices, its renderer): takes
/// `in_use` or throws SimulationBusy naming both calls when another thread holds it. Calls that
/// keep the GIL cannot overlap each other, so only a call that releases it (step(n), advance,
/// run, render, ...) can be met by a second one; the refusal is what keeps the other thread off
/// the state the first one is changing.
class SimUse {
 public:
  SimUse(const SimRef& s, const char* call);
  ~SimUse() { s_.in_use.store(nullptr, std::memory_order_release); }
  SimUse(const SimUse&) = delete;
  SimUse& operator=(const SimUse&) = delete;
  Simulation& operator*() const { return *s_.sim; }
  Simulation* operator->() const { return s_.sim.get(); }

 private:
  const SimRef& s_;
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

/// A scenario argument: an fssim.Scenario, or a path (str, os.PathLike) looked up as inputPath;
/// a TypeError naming `arg` otherwise.
std::shared_ptr<const Scenario> scenarioArg(const pyb::handle& o, const char* arg);
/// A testbed argument: an fssim.Testbed, or a path to its YAML file (as scenarioArg).
Testbed testbedArg(const pyb::handle& o, const char* arg);
/// A link of `tb` given by name (KeyError when none) or index (IndexError out of range);
/// TypeError naming `arg` for anything else.
int linkArg(const Testbed& tb, const pyb::handle& link, const char* arg);

/// Runs `sim` to its scenario's end (GIL released) into a RunRef.
std::shared_ptr<RunRef> runToEnd(Simulation& sim, double max_duration, int state_every,
                                 bool progress);

}  // namespace fssim::py
