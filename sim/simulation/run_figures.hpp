#pragma once
// The figures of a finished run (internal to sim/simulation): base start and end, per-link
// peaks and packet counts, the momentum and CoM residuals, the true end-effector poses.

#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"

namespace fssim {

/// Fills r's figures from its recorded rows and `sim`'s devices (r.state, r.telemetry,
/// r.complete already set).
void fillRunFigures(const Simulation& sim, const StateSampler& cols, RunResult& r);

}  // namespace fssim
