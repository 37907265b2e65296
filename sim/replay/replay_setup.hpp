#pragma once
// The simulation a replay runs, opened at the log's initial state (internal to sim/replay;
// replay.hpp, point 2).

#include <memory>
#include <nlohmann/json.hpp>

#include "fssim/replay/replay.hpp"
#include "fssim/simulation/simulation.hpp"
#include "replay/alignment.hpp"

namespace fssim::replay {

/// The testbed file a replay runs: its path and lab::fileHash.
struct ReplayedTestbed {
  std::string file, hash;
};

/// The scenario (or the manifest's testbed) of `opt` as a Simulation, without its plan, and its
/// testbed file in `tb`; the log must be of its testbed (checkLayout). The manifest's testbed,
/// when relative, is looked up in the log folder, then the current folder, then the data
/// folders, and its bytes must hash to the manifest's `testbed_hash` (a scenario's testbed is
/// the user's choice: not checked). InputError for a scenario with closed loops (they would
/// command the links beside the log), a testbed file not found or of another hash.
std::unique_ptr<Simulation> openModel(const ReplayOptions& opt, const lab::LabLog& log,
                                      ReplayedTestbed& tb);

/// A simulation of `model`'s scenario from the log's initial state, `steps` steps long, with
/// summary.json's `initial` in `initial`.
std::unique_ptr<Simulation> openAtInitialState(const Simulation& model, const LogStreams& s,
                                               const Alignment& a, long steps,
                                               nlohmann::ordered_json& initial);

}  // namespace fssim::replay
