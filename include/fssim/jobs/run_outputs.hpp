#pragma once
/// @file run_outputs.hpp
/// @brief What follows a run in every program (`fssim run`, `fssim render SCENARIO`, the
/// reactionless job, sweeps, Python): the output files, then the render requests drawn from the
/// recorded rows on the run's own compiled model.

#include <filesystem>
#include <vector>

#include "fssim/scenario/render_request.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim {

/// Writes r's output files into `dir` (r.out_dir, r.files) and renders `reqs` there (files and
/// notices appended to r). An older run's stills of these requests' names that this run did not
/// draw (other times: NAME_tS.mmm.png) are removed.
void writeRunAndRenders(const Simulation& sim, RunResult& r, const std::filesystem::path& dir,
                        const std::vector<RenderRequest>& reqs, bool progress);
/// Same for a run of scenario `s` on compiled model `cm` (the Python module keeps these).
void writeRunAndRenders(const CompiledModel& cm, const Scenario& s, RunResult& r,
                        const std::filesystem::path& dir, const std::vector<RenderRequest>& reqs,
                        bool progress);

}  // namespace fssim
