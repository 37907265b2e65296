#pragma once
// The checks of a scenario that need its compiled model (internal to sim/simulation): done once,
// where the model is compiled, each failure an InputError at the scenario key it concerns.

#include "fssim/devices/device_set.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim {

/// Compiles `s`'s model (bearing, integrator, timestep; an offscreen framebuffer that fits the
/// scenario's renders and at least min_w x min_h). The MJCF generator's and MuJoCo's refusals
/// become InputErrors at Scenario::where.model.
CompiledModelPtr compileScenarioModel(const Scenario& s, int min_w, int min_h);

/// `cm` when it is a model of `s` (another run's, shared): the scenario's bearing model,
/// integrator and timestep, its testbed's name, links and vehicles; std::invalid_argument
/// naming the first difference otherwise.
CompiledModelPtr checkSharedModel(const Scenario& s, CompiledModelPtr cm);

/// The devices' timestep bound (at Scenario::where.timestep) and the render requests' cameras
/// (at each request's line).
void checkScenarioAgainstModel(const Scenario& s, const CompiledModel& cm,
                               const devices::DeviceSet& dev);

/// The camera a render request names exists in `cm` (free cameras always do); an InputError
/// at the request's file and line otherwise.
void checkRenderCamera(const RenderRequest& r, const CompiledModel& cm, const std::string& key);

}  // namespace fssim
