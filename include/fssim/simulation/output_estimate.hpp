#pragma once
/// @file output_estimate.hpp
/// @brief What a run will write and hold, known before it starts: `fssim run` prints it and
/// refuses a run whose files would exceed kLargeOutputBytes unless asked
/// (`--allow-large-output` or the scenario's `outputs.allow_large_output: true`).
///
/// state.csv:     rows = steps / every + 2 (the last step is always recorded), bytes = rows x
///                cols x kStateCellBytes;
/// telemetry.csv: rows = links x firmware rate x duration (+1 per link), bytes = rows x
///                kTelemetryRowBytes;
/// memory:        the recording (8 bytes per state cell, sizeof(TelemetryRecord) per datagram)
///                plus the largest file's text, which is built whole before it is written.
/// The byte widths are those of a moving run (shortest round-trip numbers: the 1999-s
/// run wrote 1.31 GB for 1,999,001 rows x 36 columns, 18.2 bytes a cell); a run that is mostly
/// at rest writes shorter numbers, so the estimate is mostly an upper one: the shipped scenarios'
/// files are 0.4 to 1.2 times it.

#include <string>

#include "fssim/simulation/runner.hpp"
#include "fssim/simulation/simulation.hpp"

namespace fssim {

/// Bytes of one state.csv cell with its separator (a moving run's mean).
inline constexpr double kStateCellBytes = 18.5;
/// Bytes of one telemetry.csv row (a moving run's mean).
inline constexpr double kTelemetryRowBytes = 55.0;
/// Above this many bytes of expected output files a run is refused unless asked (500 MB).
inline constexpr double kLargeOutputBytes = 500e6;

struct OutputEstimate {
  long state_rows = 0;
  int state_cols = 0;
  double state_bytes = 0.0;  ///< state.csv (0 when not written)
  long telemetry_rows = 0;
  double telemetry_bytes = 0.0;  ///< telemetry.csv (0 when not written)
  double memory_bytes = 0.0;     ///< peak of the recording and the file texts

  double fileBytes() const { return state_bytes + telemetry_bytes; }
};

/// The estimate for running `sim` (opened from a scenario) with `opt`.
OutputEstimate estimateOutputs(const Simulation& sim, const RunOptions& opt = {});

/// "state.csv 20,001 rows x 38 columns (~15 MB), telemetry.csv ~0.8 MB; memory ~22 MB".
std::string describe(const OutputEstimate& e);

/// Throws fssim::InputError at the scenario's outputs.state_every (its file and line) when `e`
/// exceeds kLargeOutputBytes and neither `allowed` nor the scenario's allow_large_output is set.
void checkOutputSize(const Scenario& s, const OutputEstimate& e, bool allowed);

}  // namespace fssim
