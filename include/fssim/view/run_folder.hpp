#pragma once
/// @file run_folder.hpp
/// @brief A run folder as the viewer reads it: what `fssim run` wrote (summary.json, state.csv,
/// telemetry.csv, captures.csv) and, when `fssim compare` wrote into it, compare/compare.csv.
///
/// The testbed drawn is the one the run used: the scenario file that summary.json names
/// (`scenario_file`, a file name) is looked up (RunFolderOptions::scenario first, then beside the
/// run folder and in the folder above it, in the working folder and its scenarios/, and in the
/// `scenarios/` of the data folders, fssim/util/data_paths.hpp), loaded with the scenario's
/// testbed overrides, and accepted only when its scenario and testbed names are the summary's.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::view {

struct RunFolderOptions {
  std::filesystem::path scenario;  ///< the run's scenario file; empty: found from summary.json
};

/// What was found in the folder. Only the folder's shape and summary.json are validated here;
/// the CSV files are read as text and validated when the page is built (a malformed file is
/// shown on the page, not a reason to write nothing).
struct RunFolder {
  std::filesystem::path dir;
  nlohmann::json summary;  ///< summary.json as written
  std::filesystem::path scenario_file;
  Testbed testbed;                           ///< with the scenario's overrides
  ModelOptions model;                        ///< the run's bearing model, integrator and timestep
  std::string state_csv;                     ///< state.csv text
  std::optional<std::string> telemetry_csv;  ///< telemetry.csv text, when present
  std::optional<std::string> compare_csv;    ///< compare output, when present
  std::filesystem::path compare_file;        ///< where compare_csv came from
  nlohmann::json compare_json;               ///< compare.json beside it (null when absent)
};

/// Reads the folder. Throws fssim::InputError (file = the folder or the file at fault) when it is
/// not a run folder (no summary.json or state.csv, or a summary.json that is not a run's) or
/// when the run's scenario cannot be found.
RunFolder loadRunFolder(const std::filesystem::path& dir, const RunFolderOptions& opt = {});

/// The run's compiled model (its testbed with the run's model options): the one model the page
/// is drawn from.
CompiledModelPtr compileRunModel(const RunFolder& run);

}  // namespace fssim::view
