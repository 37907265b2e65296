#pragma once
/// @file outputs.hpp
/// @brief The files a scenario run writes (docs/SCENARIOS.md, "Outputs"). Numbers are printed
/// shortest round-trip (fmt "{}"), nothing depends on the wall clock or the machine, so the same
/// scenario and seed give the same bytes.
///
/// - `state.csv`: StateSampler's columns (state_sampler.hpp), one row per recorded sample;
/// - `telemetry.csv`: `t,link,position,velocity,torque,checksum,accepted,t_received`, one row
///   per datagram a firmware emitted (accepted 1/0; t_received empty when it never arrived);
/// - `captures.csv`: `t,label,at_rest,base_x,base_y,base_theta`, then `<leaf>_x,<leaf>_y,
///   <leaf>_theta` per leaf link (VICON), `q_<link>` (telemetry readings) and `qtrue_<link>`
///   (simulated) per link: the input of a kinematic calibration;
/// - `summary.json`: what ran and what came out (nlohmann-json, 2-space indent), with
///   `mujoco_warnings` {count, first}, `physics_flags` (RunResult::physics_flags), `flagged`
///   (a physics flag or a MuJoCo warning) and `provenance` (provenance.hpp).
///
/// writeRunOutputs replaces the set as a whole (writeFileSetAtomic): in a reused folder no file
/// of an older run survives beside the new ones, and summary.json appears last.

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/runner.hpp"

namespace fssim {

std::string stateCsv(const StateSamples& s);
/// The rows of the files above one at a time (the twin streams them: record_stream.hpp):
/// a header line of `columns`, one state row, telemetry.csv's header and one of its rows,
/// captures.csv's header and one of its rows (`scratch`: the values, reused). stateCsv,
/// telemetryCsv and capturesCsv are these, row after row.
void appendCsvHeader(std::string& out, const std::vector<std::string>& columns);
void appendStateRow(std::string& out, std::span<const double> row);
extern const char* const kTelemetryHeader;
void appendTelemetryRow(std::string& out, const Testbed& tb, const TelemetryRecord& p);
std::string capturesHeader(const Testbed& tb);
void appendCaptureRow(std::string& out, const CaptureRecord& c, std::vector<double>& scratch);
std::string telemetryCsv(const Scenario& s, const RunResult& r);
std::string capturesCsv(const Scenario& s, const RunResult& r);
/// captures.csv's numeric columns after t, label and at_rest (base_x ... qtrue_<link>), and
/// one capture's values in that order: the layout capturesCsv writes and Python's
/// RunResult.captures reads.
std::vector<std::string> captureValueColumns(const Testbed& tb);
void captureValues(const CaptureRecord& c, std::vector<double>& out);
std::string summaryJson(const Scenario& s, const RunResult& r);

/// Writes the enabled files into `dir` atomically; returns their paths.
std::vector<std::filesystem::path> writeRunOutputs(const Scenario& s, const RunResult& r,
                                                   const std::filesystem::path& dir);

}  // namespace fssim
