#pragma once
// What `fssim run` and `fssim render SCENARIO` do after a run: the output files, then the
// render requests from the recorded rows on the run's own compiled model.

#include <filesystem>
#include <vector>

#include "fssim/scenario/render_request.hpp"
#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim::cli {

/// Writes r's output files into `dir` (r.out_dir, r.files) and renders `reqs` there (files and
/// notices appended to r).
void writeRunAndRenders(const Simulation& sim, RunResult& r, const std::filesystem::path& dir,
                        const std::vector<RenderRequest>& reqs, bool progress);

}  // namespace fssim::cli
