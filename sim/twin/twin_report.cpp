// The live twin's figures: twin.json and the stdout summary (twin.hpp).
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "fssim/twin/twin.hpp"
#include "fssim/util/atomic_file.hpp"
#include "twin/timing_json.hpp"
#include "twin/twin_sockets.hpp"

namespace fssim::twin {

namespace {

void add(FaultCounters& sum, const FaultCounters& c) {
  sum.entered += c.entered;
  sum.lost += c.lost;
  sum.silenced += c.silenced;
  sum.overflowed += c.overflowed;
  sum.duplicated += c.duplicated;
  sum.reordered += c.reordered;
  sum.swapped += c.swapped;
  sum.delivered += c.delivered;
}

nlohmann::json faults(const FaultCounters& c) {
  return {{"entered", c.entered},       {"lost", c.lost},
          {"silenced", c.silenced},     {"overflowed", c.overflowed},
          {"duplicated", c.duplicated}, {"reordered", c.reordered},
          {"swapped", c.swapped},       {"delivered", c.delivered}};
}

}  // namespace

TwinFigures Twin::figures() const {
  TwinFigures f;
  f.lockstep = !realtime_;
  f.speed = opt_.config.speed;
  f.steps = sim_.stepIndex();
  f.t_end = sim_.time();
  f.wall_seconds = wall_seconds_;
  f.cpu_seconds = cpu_seconds_;
  std::vector<double> late = lateness_;
  f.telemetry_lateness = summarize(late);
  std::vector<double> jit = send_jitter_;
  f.telemetry_send_jitter = summarize(jit);
  std::vector<double> lat = latency_;
  f.command_latency = summarize(lat);
  f.lag = lag_.windows();
  f.lag_max = lag_.max();
  f.scheduling = scheduling_;
  f.counters = counters_;
  for (const FaultChannel& c : cmd_faults_) add(f.command_faults, c.counters());
  for (const FaultChannel& c : tlm_faults_) add(f.telemetry_faults, c.counters());
  return f;
}

const std::string& Twin::recordingError() const { return rec_.streamError(); }

std::vector<std::filesystem::path> Twin::write(const std::filesystem::path& dir) const {
  const TwinFigures f = figures();
  // A twin opened from a testbed has no planned duration: its summary gives the span it ran.
  Scenario s = sim_.scenario();
  if (!(s.duration > 0)) s.duration = f.t_end;
  std::vector<std::filesystem::path> files = rec_.write(s, dir);
  if (!rec_.streamError().empty()) return files;  // the streamed prefix and its marker stay
  using nlohmann::json;
  json lag = json::array();
  for (const LagWindow& w : f.lag)
    lag.push_back({{"wall_start_s", w.wall_start},
                   {"max_ms", 1e3 * w.max},
                   {"mean_ms", 1e3 * w.mean},
                   {"steps", w.steps}});
  const TwinCounters& c = f.counters;
  const TwinConfig& cfg = opt_.config;
  json j;
  j["note"] = "wall-clock figures: not reproducible (state.csv and telemetry.csv are)";
  j["mode"] = f.lockstep ? "lockstep" : "real time";
  j["speed"] = f.speed;
  j["steps"] = f.steps;
  j["t_end"] = f.t_end;
  j["wall_seconds"] = f.wall_seconds;
  j["cpu_seconds"] = f.cpu_seconds;
  j["scheduling"] = f.scheduling;
  j["cpu_percent_of_one_core"] = f.wall_seconds > 0 ? 100.0 * f.cpu_seconds / f.wall_seconds : 0.0;
  j["lag_max_ms"] = 1e3 * f.lag_max;
  j["lag_windows"] = lag;
  j["telemetry_lateness_ms"] = timingMs(f.telemetry_lateness);
  j["telemetry_send_jitter_ms"] = timingMs(f.telemetry_send_jitter);
  j["command_arrival_to_tick_ms"] = timingMs(f.command_latency);
  j["datagrams"] = {{"commands_in", c.commands_in},
                    {"commands_bad", c.commands_bad},
                    {"commands_dropped", c.commands_dropped},
                    {"telemetry_out", c.telemetry_out},
                    {"telemetry_dropped", c.telemetry_dropped},
                    {"vicon_out", c.vicon_out},
                    {"control_in", c.control_in},
                    {"control_bad", c.control_bad},
                    {"control_refused", c.control_refused}};
  j["faults"] = {{"commands", faults(f.command_faults)}, {"telemetry", faults(f.telemetry_faults)}};
  json links = json::array();
  for (int k = 0; k < sim_.numLinks(); ++k)
    links.push_back({{"link", sim_.model().testbed().links[static_cast<std::size_t>(k)].name},
                     {"listens", linkEndpoint(k).str()},
                     {"telemetry_to", net_->ground(k).str()}});
  j["addresses"] = {{"links", links},
                    {"control", controlEndpoint().str()},
                    {"vicon_to", cfg.vicon.enabled ? net_->viconDestination().str() : "off"}};
  const std::filesystem::path p = dir / "twin.json";
  writeFileAtomic(p, j.dump(2) + "\n");
  files.push_back(p);
  rec_.complete();
  return files;
}

std::string Twin::summary() const {
  const TwinFigures f = figures();
  const TwinCounters& c = f.counters;
  std::string s = fmt::format(
      "fssim twin: {:.3f} s simulated in {:.3f} s of wall time ({}), CPU {:.1f} % of one core; "
      "scheduling: {}\n",
      f.t_end, f.wall_seconds,
      f.lockstep ? std::string("lockstep") : fmt::format("real time x{}", f.speed),
      f.wall_seconds > 0 ? 100.0 * f.cpu_seconds / f.wall_seconds : 0.0, f.scheduling);
  if (!f.lockstep)
    s += fmt::format(
        "  lag behind the wall clock: max {:.3f} ms; telemetry sent late by p99 {:.3f} ms, max "
        "{:.3f} ms; its period jitter p99 {:.3f} ms, max {:.3f} ms\n",
        1e3 * f.lag_max, 1e3 * f.telemetry_lateness.p99, 1e3 * f.telemetry_lateness.max,
        1e3 * f.telemetry_send_jitter.p99, 1e3 * f.telemetry_send_jitter.max);
  if (f.command_latency.n > 0)
    s += fmt::format("  command arrival -> firmware tick: p99 {:.3f} ms, max {:.3f} ms ({})\n",
                     1e3 * f.command_latency.p99, 1e3 * f.command_latency.max, f.command_latency.n);
  s += fmt::format(
      "  datagrams: in {} (commands {}, bad {}), out {} (telemetry {}, motion capture {}), "
      "dropped {}\n",
      c.in(), c.commands_in, c.bad(), c.out(), c.telemetry_out, c.vicon_out, c.dropped());
  if (!error_.empty()) s += "  stopped: " + error_ + "\n";
  return s;
}

}  // namespace fssim::twin
