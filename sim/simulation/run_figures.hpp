#pragma once
// The figures of a finished run (internal to sim/simulation): base start and end, per-link
// peaks and packet counts, the momentum and CoM residuals, the true end-effector poses.

#include "fssim/simulation/pad_edge_watch.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"

namespace fssim {

/// Fills r's figures from its recorded rows and `sim`'s devices (r.state, r.telemetry,
/// r.complete already set), and the physics flags (pads off the table, joints past their travel).
void fillRunFigures(const Simulation& sim, const StateSampler& cols, const PadEdgeWatch& pads,
                    RunResult& r);

/// A joint this far past its travel [rad or m] (beyond MuJoCo's soft-limit give) is flagged.
inline constexpr double kLimitFlagTol = 1e-3;

}  // namespace fssim
