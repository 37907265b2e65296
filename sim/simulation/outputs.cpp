#include "fssim/simulation/outputs.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/scenario/capture_spec.hpp"
#include "fssim/simulation/rule_events.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim {

namespace {

const char* servoName(devices::ServoMode m) {
  return m == devices::ServoMode::Ideal ? "ideal" : "emulated";
}

nlohmann::json pose(double x, double y, double yaw) { return {{"x", x}, {"y", y}, {"yaw", yaw}}; }

// The units of summary.json's numbers, by key path ("base.*.x": every pose under base;
// "links[].peak_torque": that key of every element). Keys not listed are counts, flags or
// names; the `base_actuators` and `control` objects name their units in each key's suffix
// (`suffixes`; the longest suffix that matches applies: "_rad_s" before "_s").
nlohmann::json unitsJson(bool vehicles, bool rule_events) {
  nlohmann::json u = {{"timestep", "s"},
                      {"duration", "s"},
                      {"t_end", "s"},
                      {"ground_rate_hz", "Hz"},
                      {"devices.torque_noise_counts", "HX711 counts"},
                      {"devices.table_tilt_rad", "rad"},
                      {"devices.mocap_position_sigma", "m"},
                      {"devices.mocap_angle_sigma_rad", "rad"},
                      {"base.*.x", "m"},
                      {"base.*.y", "m"},
                      {"base.*.yaw", "rad"},
                      {"end_effectors[].x", "m"},
                      {"end_effectors[].y", "m"},
                      {"end_effectors[].theta", "rad"},
                      {"links[].q_end", "rad (m for a prismatic joint)"},
                      {"links[].peak_torque", "N m (N for a prismatic joint)"},
                      {"links[].peak_speed", "rad/s (m/s for a prismatic joint)"},
                      {"momentum_max_abs.P_*", "kg m/s"},
                      {"momentum_max_abs.L_*", "kg m^2/s"},
                      {"com_drift", "m"},
                      {"commands[].start", "s"},
                      {"commands[].end", "s"}};
  if (vehicles)
    for (const char* k : {"x", "y"}) u[std::string("vehicles[].*.") + k] = "m";
  if (vehicles) u["vehicles[].*.yaw"] = "rad";
  if (rule_events) u["rule_events[].t"] = "s";
  u["suffixes"] = {{"_m", "m"},       {"_rad", "rad"},     {"_s", "s"},         {"_hz", "Hz"},
                   {"_per_s", "1/s"}, {"_rad_s", "rad/s"}, {"_N", "N"},         {"_Nm", "N m"},
                   {"_Ns", "N s"},    {"_kg", "kg"},       {"_kg_m2", "kg m^2"}};
  return u;
}

// The capture's units (summary.json "capture", only when the scenario has one).
void addCaptureUnits(nlohmann::json& u) {
  for (const char* k : {"at", "t_command", "t_latch", "t_first_contact", "settle"})
    u[std::string("capture.") + k] = "s";
  u["capture.distance"] = "m";
  u["capture.angle"] = "rad";
  u["capture.relative_speed"] = "m/s";
  u["capture.impulse"] = "N s";
  u["capture.impulse_norm"] = "N s";
  u["capture.base_disturbance.dvx"] = "m/s";
  u["capture.base_disturbance.dvy"] = "m/s";
  u["capture.base_disturbance.dwz"] = "rad/s";
  u["capture.peak_joint_torques.*"] = "N m (N for a prismatic joint)";
  u["capture.envelope.position"] = "m";
  u["capture.envelope.angle"] = "rad";
  u["capture.envelope.speed"] = "m/s";
}

nlohmann::json orNull(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

// What became of the capture (fssim/simulation/capture.hpp).
nlohmann::json captureJson(const Scenario& s, const CaptureResult& c) {
  const CaptureSpec& spec = *captureOf(s);
  nlohmann::json j = {{"vehicle", c.vehicle},
                      {"tool", c.tool},
                      {"mode", spec.at ? "commanded" : "automatic"},
                      {"at", spec.at ? nlohmann::json(*spec.at) : nlohmann::json()},
                      {"state", toString(c.state)},
                      {"success", c.latched()},
                      {"reason", c.reason},
                      {"t_command", orNull(c.t_command)},
                      {"t_latch", orNull(c.t_latch)},
                      {"t_first_contact", orNull(c.t_first_contact)},
                      {"distance", orNull(c.at_latch.distance)},
                      {"angle", orNull(c.at_latch.angle)},
                      {"relative_speed", orNull(c.at_latch.speed)},
                      {"envelope",
                       {{"position", spec.envelope.position},
                        {"angle", spec.envelope.angle},
                        {"speed", spec.envelope.speed}}},
                      {"settle", spec.settle},
                      {"window_complete", c.window_complete}};
  j["impulse"] = {c.impulse.x(), c.impulse.y()};
  j["impulse_norm"] = c.impulse.norm();
  j["base_disturbance"] = {
      {"dvx", c.base_dtwist.x()}, {"dvy", c.base_dtwist.y()}, {"dwz", c.base_dtwist.z()}};
  nlohmann::json peaks = nlohmann::json::object();
  for (std::size_t i = 0; i < c.peak_torque.size(); ++i)
    peaks[s.testbed.links[i].name] = c.peak_torque[i];
  j["peak_joint_torques"] = peaks;
  return j;
}

// Per vehicle: names and start, end and drift poses (only written when the testbed has any).
nlohmann::json vehiclesJson(const std::vector<VehicleSummary>& vehicles) {
  nlohmann::json veh = nlohmann::json::array();
  for (const VehicleSummary& v : vehicles) {
    const Eigen::Vector3d dv = v.end - v.start;
    veh.push_back({{"vehicle", v.name},
                   {"vicon", v.vicon},
                   {"start", pose(v.start.x(), v.start.y(), v.start.z())},
                   {"end", pose(v.end.x(), v.end.y(), v.end.z())},
                   {"drift", pose(dv.x(), dv.y(), dv.z())}});
  }
  return veh;
}

}  // namespace

void appendCsvHeader(std::string& out, const std::vector<std::string>& columns) {
  for (std::size_t c = 0; c < columns.size(); ++c) {
    if (c) out += ',';
    out += columns[c];
  }
  out += '\n';
}

void appendStateRow(std::string& out, std::span<const double> row) {
  for (std::size_t c = 0; c < row.size(); ++c) {
    if (c) out += ',';
    fmt::format_to(std::back_inserter(out), "{}", row[c]);
  }
  out += '\n';
}

std::string stateCsv(const StateSamples& s) {
  std::string out;
  out.reserve(static_cast<std::size_t>(s.rows() + 1) * s.cols() * 12);
  appendCsvHeader(out, s.columns);
  const auto cols = static_cast<std::size_t>(s.cols());
  for (int r = 0; r < s.rows(); ++r)
    appendStateRow(out, std::span<const double>(s.values).subspan(r * cols, cols));
  return out;
}

const char* const kTelemetryHeader =
    "t,link,position,velocity,torque,checksum,accepted,t_received\n";

void appendTelemetryRow(std::string& out, const Testbed& tb, const TelemetryRecord& p) {
  fmt::format_to(std::back_inserter(out), "{},{},{},{},{},{},{},", p.t,
                 tb.links[static_cast<std::size_t>(p.link)].name, p.position, p.velocity, p.torque,
                 p.checksum, p.accepted ? 1 : 0);
  if (p.t_received >= 0) fmt::format_to(std::back_inserter(out), "{}", p.t_received);
  out += '\n';
}

std::string telemetryCsv(const Scenario& s, const RunResult& r) {
  std::string out = kTelemetryHeader;
  for (const auto& p : r.telemetry) appendTelemetryRow(out, s.testbed, p);
  return out;
}

std::vector<std::string> captureValueColumns(const Testbed& tb) {
  std::vector<std::string> cols = {"base_x", "base_y", "base_theta"};
  for (const auto& L : tb.links)
    if (L.isLeaf())
      for (const char* k : {"_x", "_y", "_theta"}) cols.push_back(L.name + k);
  for (const auto& L : tb.links) cols.push_back("q_" + L.name);
  for (const auto& L : tb.links) cols.push_back("qtrue_" + L.name);
  return cols;
}

void captureValues(const CaptureRecord& c, std::vector<double>& out) {
  out = {c.mocap.base.x, c.mocap.base.y, c.mocap.base.theta};
  for (const auto& e : c.mocap.ee) out.insert(out.end(), {e.x, e.y, e.theta});
  out.insert(out.end(), c.q_reading.begin(), c.q_reading.end());
  out.insert(out.end(), c.q_true.begin(), c.q_true.end());
}

std::string capturesHeader(const Testbed& tb) {
  std::string out = "t,label,at_rest";
  for (const std::string& c : captureValueColumns(tb)) out += ',' + c;
  out += '\n';
  return out;
}

void appendCaptureRow(std::string& out, const CaptureRecord& c, std::vector<double>& scratch) {
  fmt::format_to(std::back_inserter(out), "{},{},{}", c.t, c.label, c.at_rest ? 1 : 0);
  captureValues(c, scratch);
  for (double x : scratch) fmt::format_to(std::back_inserter(out), ",{}", x);
  out += '\n';
}

std::string capturesCsv(const Scenario& s, const RunResult& r) {
  std::string out = capturesHeader(s.testbed);
  std::vector<double> v;
  for (const auto& c : r.captures) appendCaptureRow(out, c, v);
  return out;
}

namespace {
// Each Refused and LimitStop event of the run: t [s], link name, kind.
nlohmann::json ruleEventsJson(const Scenario& s, const RunResult& r) {
  nlohmann::json ev = nlohmann::json::array();
  for (const devices::CommandEvent& e : r.rule_events) ev.push_back(ruleEventJson(s.testbed, e));
  return ev;
}
}  // namespace

namespace {
// The scenario's commands: type, links, start and end [s].
nlohmann::json commandsJson(const Scenario& s) {
  using nlohmann::json;
  json cmds = json::array();
  for (const auto& c : s.commands) {
    json names = json::array();
    for (int l : c.links) names.push_back(s.testbed.links[l].name);
    cmds.push_back({{"type", c.type}, {"links", names}, {"start", c.t0}, {"end", c.t1}});
  }
  return cmds;
}
}  // namespace

std::string summaryJson(const Scenario& s, const RunResult& r) {
  using nlohmann::json;
  json j;
  j["scenario"] = s.name;
  j["scenario_file"] = std::filesystem::path(s.file).filename().string();
  j["testbed"] = s.testbed.name;
  j["testbed_file"] = std::filesystem::path(s.testbed_file).filename().string();
  j["complete"] = r.complete;
  j["error"] = r.complete ? json(nullptr) : json(r.error);
  j["bearing"] = toString(s.bearing);
  j["integrator"] = toString(s.integrator);
  j["timestep"] = s.timestep;
  j["duration"] = s.duration;
  j["t_end"] = r.t_end;
  j["steps"] = r.steps;
  j["seed"] = s.seed;
  j["ground_rate_hz"] = s.ground_rate_hz;
  j["state_every"] = s.outputs.state_every;
  j["devices"] = {{"servo", servoName(s.devices.servo)},
                  {"random_firmware_phase", s.devices.random_firmware_phase},
                  {"torque_noise_counts", s.devices.torque_sensor.noise_counts},
                  {"telemetry_loss", s.devices.telemetry_loss},
                  {"telemetry_reorder", s.devices.telemetry_reorder},
                  {"disturbances", s.devices.hasDisturbances()},
                  {"table_tilt_rad", s.devices.tilt.angle},
                  {"mocap_position_sigma", s.devices.mocap.position_sigma},
                  {"mocap_angle_sigma_rad", s.devices.mocap.angle_sigma}};
  const Eigen::Vector3d drift = r.base_end - r.base_start;
  j["base"] = {{"start", pose(r.base_start.x(), r.base_start.y(), r.base_start.z())},
               {"end", pose(r.base_end.x(), r.base_end.y(), r.base_end.z())},
               {"drift", pose(drift.x(), drift.y(), drift.z())}};
  json ee = json::array();
  for (std::size_t i = 0; i < r.ee_end.size(); ++i)
    ee.push_back({{"link", r.ee_names[i]},
                  {"x", r.ee_end[i].x},
                  {"y", r.ee_end[i].y},
                  {"theta", r.ee_end[i].theta}});
  j["end_effectors"] = ee;
  json links = json::array();
  for (const auto& L : r.links)
    links.push_back({{"link", L.name},
                     {"q_end", L.q_end},
                     {"peak_torque", L.peak_torque},
                     {"peak_speed", L.peak_speed},
                     {"telemetry_sent", L.packets_sent},
                     {"telemetry_accepted", L.packets_accepted},
                     {"telemetry_lost", L.packets_lost},
                     {"telemetry_rejected", L.packets_rejected},
                     {"commands_refused", L.commands_refused},
                     {"limit_stops", L.limit_stops}});
  j["links"] = links;
  // The firmware's joint-limit rule acting (the renders' and the viewer's markers), when it did.
  if (!r.rule_events.empty()) j["rule_events"] = ruleEventsJson(s, r);
  if (!r.vehicles.empty()) j["vehicles"] = vehiclesJson(r.vehicles);
  if (r.capture) j["capture"] = captureJson(s, *r.capture);
  const auto& p = r.momentum_max_abs;
  j["momentum_max_abs"] = {{"P_x", p[0]}, {"P_y", p[1]}, {"P_z", p[2]},
                           {"L_x", p[3]}, {"L_y", p[4]}, {"L_z", p[5]}};
  j["com_drift"] = r.com_drift;
  j["commands"] = commandsJson(s);
  j["captures"] = r.captures.size();
  j["state_rows"] = r.state.rows() + r.streamed_state_rows;
  j["telemetry_rows"] = static_cast<int64_t>(r.telemetry.size()) + r.streamed_telemetry_rows;
  control::addToSummary(r.control, j);  // base actuators and closed loops, when present
  j["mujoco_warnings"] = {
      {"count", r.mujoco_warnings},
      {"first", r.first_mujoco_warning.empty() ? json(nullptr) : json(r.first_mujoco_warning)}};
  j["physics_flags"] = r.physics_flags;
  j["input_warnings"] = s.warnings;
  j["flagged"] = !r.physics_flags.empty() || r.mujoco_warnings > 0 || !s.warnings.empty();
  j["units"] = unitsJson(!r.vehicles.empty(), !r.rule_events.empty());
  if (r.capture) addCaptureUnits(j["units"]);
  j["provenance"] = provenanceJson();
  // Text that is not UTF-8 (a file name) is replaced, not an exception after the run.
  return j.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
}

std::vector<std::filesystem::path> writeRunOutputs(const Scenario& s, const RunResult& r,
                                                   const std::filesystem::path& dir) {
  // Every text is made before the first file is touched; the set replaces an older run's as a
  // whole, summary.json last (atomic_file.hpp).
  std::vector<NamedText> files;
  if (s.outputs.state) files.push_back({"state.csv", stateCsv(r.state)});
  if (s.outputs.telemetry) files.push_back({"telemetry.csv", telemetryCsv(s, r)});
  if (s.outputs.captures) files.push_back({"captures.csv", capturesCsv(s, r)});
  files.push_back({"summary.json", summaryJson(s, r)});
  return writeFileSetAtomic(dir, files, {"state.csv", "telemetry.csv", "captures.csv"});
}

}  // namespace fssim
