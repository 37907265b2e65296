#pragma once
/// @file report.hpp
/// @brief What `fssim compare` writes (docs/COMPARE.md, "Outputs"): the JSON report, the CSV
/// of the simulated and predicted trajectories, gnuplot plots of them, and the stdout table.
/// Numbers are printed shortest round-trip; nothing depends on the wall clock, so the same
/// scenario gives the same bytes.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/compare/comparison.hpp"

namespace fssim::compare {

/// The JSON report (`compare.json`).
nlohmann::ordered_json reportJson(const Comparison& c);

/// `compare.csv`: `t,sim_x,sim_y,sim_yaw`, then per prediction `<name>_x,<name>_y,<name>_yaw`,
/// then per prediction `<name>_err_pos,<name>_err_yaw` (|position error| [m], |yaw error|
/// [rad]); one row every `every` samples, and the last one.
std::string trajectoryCsv(const Comparison& c, int every);

/// Row stride of compare.csv: about 10 ms between rows (every sample for coarser steps).
int csvStride(const Comparison& c);

/// The gnuplot script that draws `compare_drift.png` (x, y, yaw over time),
/// `compare_path.png` (base path in the table plane) and `compare_error.png` (errors, log
/// scale) from compare.csv in the same folder.
std::string gnuplotScript(const Comparison& c);

/// The short table printed on stdout.
std::string formatTable(const Comparison& c);

/// Result of writing the outputs.
struct WrittenOutputs {
  std::vector<std::filesystem::path> files;
  std::vector<std::string> notices;  ///< e.g. "gnuplot not found: plots skipped"
};

/// Writes compare.json, compare.csv, compare.gp into `dir` (atomically) and, with `plots`,
/// runs gnuplot on the script to make the PNGs (pngcairo).
WrittenOutputs writeComparison(const Comparison& c, const std::filesystem::path& dir,
                               bool plots = true);

}  // namespace fssim::compare
