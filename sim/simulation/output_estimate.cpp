#include "fssim/simulation/output_estimate.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "fssim/model/yaml_util.hpp"
#include "fssim/simulation/run_recorder.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/simulation/vehicles.hpp"

namespace fssim {

namespace {
constexpr double kMB = 1e6;
}  // namespace

OutputEstimate estimateOutputs(const Simulation& sim, const RunOptions& opt) {
  const Scenario& s = sim.scenario();
  const long steps = runSteps(s, opt);
  const int every = opt.state_every > 0 ? opt.state_every : s.outputs.state_every;
  OutputEstimate e;
  e.state_rows = steps / every + 2;
  // The recorder's columns (run_recorder.hpp): sampler, end effectors, vehicles, actuators and
  // loops.
  e.state_cols = StateSampler(sim.model()).cols() +
                 static_cast<int>(eeColumns(sim.model()).size()) +
                 static_cast<int>(vehicleColumns(sim.model()).size()) +
                 static_cast<int>(sim.extraColumns().size());
  const double cells = static_cast<double>(e.state_rows) * e.state_cols;
  double datagrams = 0.0;
  for (const Link& L : s.testbed.links)
    datagrams += static_cast<double>(steps) * s.timestep * L.servo.firmware_rate_hz + 1.0;
  e.telemetry_rows = static_cast<long>(datagrams);
  if (s.outputs.state) e.state_bytes = cells * kStateCellBytes;
  if (s.outputs.telemetry) e.telemetry_bytes = datagrams * kTelemetryRowBytes;
  e.memory_bytes = cells * sizeof(double) + datagrams * sizeof(TelemetryRecord) +
                   std::max(e.state_bytes, e.telemetry_bytes);
  return e;
}

std::string describe(const OutputEstimate& e) {
  return fmt::format(
      "state.csv {} rows x {} columns (~{:.4g} MB), telemetry.csv {} rows "
      "(~{:.4g} MB); memory ~{:.4g} MB",
      e.state_rows, e.state_cols, e.state_bytes / kMB, e.telemetry_rows, e.telemetry_bytes / kMB,
      e.memory_bytes / kMB);
}

void checkOutputSize(const Scenario& s, const OutputEstimate& e, bool allowed) {
  if (allowed || s.outputs.allow_large || e.fileBytes() <= kLargeOutputBytes) return;
  // The state_every that brings the files within the limit.
  const double other = e.telemetry_bytes;
  const double per_row = e.state_cols * kStateCellBytes;
  const double rows_fit = (kLargeOutputBytes - other) / per_row;
  const long every = rows_fit > 1.0
                         ? static_cast<long>(static_cast<double>(s.outputs.state_every) *
                                             static_cast<double>(e.state_rows) / rows_fit) +
                               1
                         : 0;
  throw InputError(
      s.file, s.where.state_every.line, s.where.state_every.key,
      fmt::format("this run would write about {:.4g} MB ({}), more than the {:.0f} MB a run "
                  "writes unless asked{}: pass --allow-large-output or set "
                  "outputs.allow_large_output: true",
                  e.fileBytes() / kMB, describe(e), kLargeOutputBytes / kMB,
                  every > 0 ? fmt::format("; outputs.state_every {} would fit", every) : ""));
}

}  // namespace fssim
