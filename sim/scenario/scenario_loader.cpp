// The scenario loader: the core keys, the registered sections, the duration, the command plan,
// captures, outputs and renders, in that order (scenario.hpp, scenario_section.hpp).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/scenario/scenario_section.hpp"
#include "fssim/util/data_paths.hpp"
#include "fssim/util/text.hpp"
#include "scenario/command_checks.hpp"
#include "scenario/command_reader.hpp"
#include "scenario/scenario_readers.hpp"
#include "scenario/testbed_ref.hpp"

namespace fssim {

namespace {

using namespace scenario_detail;

const std::vector<std::string> kTopKeys = {"name",       "description",    "testbed",  "bearing",
                                           "integrator", "timestep",       "duration", "seed",
                                           "devices",    "ground_station", "initial",  "commands",
                                           "captures",   "outputs",        "render"};

KeyLocation locate(const YAML::Node& root, const std::string& key, const std::string& fallback) {
  if (root[key]) return {key, YamlCtx::line(root[key])};
  if (!fallback.empty() && root[fallback]) return {fallback, YamlCtx::line(root[fallback])};
  return {key, YamlCtx::line(root)};
}

void readSeed(const YAML::Node& sn, const YamlCtx& ctx, Scenario& s) {
  try {
    s.seed = sn.as<uint64_t>();
  } catch (const YAML::Exception&) {
    ctx.fail(sn, fmt::format("expected a non-negative integer, got '{}'",
                             sn.IsScalar() ? sn.Scalar() : std::string("a list or map")));
  }
}

// Ground-station loop: the firmware's rate unless set; a whole number of physics steps.
void readGroundStation(const YAML::Node& root, const YamlCtx& top, Scenario& s) {
  s.ground_rate_hz =
      s.testbed.links.empty() ? 10.0 : s.testbed.links.front().servo.firmware_rate_hz;
  // The devices' timestep bound comes first: its model-free part (at most the firmware period,
  // DeviceSet::maxTimestep) is known here; the velocity loops' part needs the compiled model.
  for (const Link& L : s.testbed.links)
    if (s.timestep > (1.0 + 1e-12) / L.servo.firmware_rate_hz)
      (top / "timestep")
          .fail(root["timestep"] ? root["timestep"] : root,
                fmt::format("timestep {} s is too large for the devices: at most the firmware "
                            "period {} s of link {} (and the velocity loops' bound, about 1.4 ms "
                            "on the shipped testbeds: docs/DEVICES.md)",
                            s.timestep, 1.0 / L.servo.firmware_rate_hz, L.name));
  YAML::Node rate_at;
  rate_at.reset(root["timestep"] ? root["timestep"] : root);
  YamlCtx rate_ctx = top / "timestep";
  if (const YAML::Node g = root["ground_station"]) {
    const YamlCtx gc = top / "ground_station";
    checkMap(g, gc, {"rate_hz"});
    if (g["rate_hz"]) {
      s.ground_rate_hz = readPositive(g["rate_hz"], gc / "rate_hz");
      rate_at.reset(g["rate_hz"]);
      rate_ctx = gc / "rate_hz";
    }
  }
  s.steps_per_tick = wholeSteps(1.0 / s.ground_rate_hz, s.timestep, rate_at, rate_ctx,
                                "the ground-station period");
}

// Everything a section may read: name, testbed, options, devices, ground station, initial.
// The table's disturbances act on the servicer's bodies only (devices::DisturbanceModel): a
// vehicle would float level and without drag beside a servicer that feels them (a new user saw a
// target keep its speed on a tilted table). Refused until vehicles feel them too.
void refuseVehicleDisturbances(const YAML::Node& dev, const YamlCtx& ctx, const Scenario& s) {
  if (s.testbed.vehicles.empty() || !dev || !dev.IsMap()) return;
  const auto refuse = [&](const YAML::Node& n, const YamlCtx& c, const char* what) {
    c.fail(n, fmt::format("{} acts on the servicer's base and links only: vehicle '{}' of testbed "
                          "'{}' would not feel it (not modelled for vehicles)",
                          what, s.testbed.vehicles.front().name, s.testbed.name));
  };
  if (s.devices.tilt.angle != 0.0 && dev["table_tilt"])
    refuse(dev["table_tilt"], ctx / "table_tilt", "the table tilt");
  if (s.devices.table.any() && dev["table_map"])
    refuse(dev["table_map"], ctx / "table_map", "the table map");
  const YAML::Node b = dev["bearings"];
  if (s.devices.drag_time_constant > 0.0 && b && b.IsMap() && b["drag_time_constant"])
    refuse(b["drag_time_constant"], ctx / "bearings" / "drag_time_constant",
           "the pads' drag time constant");
}

void readCore(const YAML::Node& root, const YamlCtx& top, const std::filesystem::path& file,
              Scenario& s) {
  s.file = file.string();
  s.name = root["name"] ? readString(root["name"], top / "name") : file.stem().string();
  if (s.name.empty() || s.name.find('/') != std::string::npos || s.name == "." || s.name == "..")
    (top / "name")
        .fail(root["name"] ? root["name"] : root,
              "a scenario name must be non-empty, not '.' or '..', and contain no '/'");
  // The name goes into folder names, CSV-adjacent text and summary.json (JSON is UTF-8 only).
  if (!isValidUtf8(s.name) || hasControlBytes(s.name))
    (top / "name")
        .fail(root["name"] ? root["name"] : root,
              "a scenario name must be valid UTF-8 text without control characters");
  ResolvedTestbed rt = readTestbed(root["testbed"], top / "testbed", file);
  s.testbed = std::move(rt.tb);
  s.testbed_file = rt.file;
  s.bearing = root["bearing"] ? parseBearingModel(readChoice(root["bearing"], top / "bearing",
                                                             {"ideal", "contact", "free"}))
                              : s.testbed.bearing;
  if (root["integrator"])
    s.integrator = parseIntegrator(
        readChoice(root["integrator"], top / "integrator", {"Euler", "RK4", "implicit"}));
  s.timestep = effectiveTimestep(
      s.testbed, root["timestep"] ? readPositive(root["timestep"], top / "timestep") : 0.0);
  if (root["duration"])  // a duration of whole steps, checked before what depends on the step
    wholeSteps(readPositive(root["duration"], top / "duration"), s.timestep, root["duration"],
               top / "duration", "the duration");
  s.where.model = locate(root, "bearing", "testbed");
  // Without a `timestep:` the testbed's is used: a bound on it is blamed on the testbed key.
  s.where.timestep = locate(root, "timestep", "testbed");
  if (root["seed"]) readSeed(root["seed"], top / "seed", s);
  s.devices_ctx = top / "devices";
  if (root["devices"]) s.devices = devices::parseDeviceConfig(root["devices"], s.devices_ctx);
  refuseVehicleDisturbances(root["devices"], s.devices_ctx, s);
  readGroundStation(root, top, s);
  s.q_initial = Eigen::VectorXd::Zero(s.testbed.numJoints());
  if (root["initial"]) readInitial(root["initial"], top / "initial", s.testbed, s);
}

// What the sections present in the file add, merged.
struct SectionsRead {
  double min_duration = 0.0;
  std::string min_why;
  double default_duration = 0.0;
  YAML::Node default_at;  // the section that set the default duration
  YamlCtx default_ctx;
  std::filesystem::path output_subdir;
};

SectionsRead readSections(const YAML::Node& root, const YamlCtx& top, Scenario& s,
                          CommandReader& cr, const ScenarioSections& sections) {
  SectionsRead out;
  const std::optional<double> duration =
      root["duration"] ? std::optional<double>(readPositive(root["duration"], top / "duration"))
                       : std::nullopt;
  for (const SectionSpec& spec : sections) {
    const YAML::Node n = root[spec.key];
    if (!n) continue;
    const YamlCtx ctx = top / spec.key;
    s.commands = cr.commands;
    SectionOutput so = spec.parse(n, ctx, SectionInput{s, duration});
    cr.addSection(std::move(so.segments), std::move(so.commands), n, ctx);
    if (so.min_duration > out.min_duration) {
      out.min_duration = so.min_duration;
      out.min_why = so.min_duration_why;
    }
    if (so.default_duration > out.default_duration) {
      out.default_duration = so.default_duration;
      out.default_at.reset(n);
      out.default_ctx = ctx;
    }
    if (!so.output_subdir.empty()) out.output_subdir /= so.output_subdir;
    if (so.data) s.sections[spec.key] = std::move(so.data);
  }
  return out;
}

// The duration: the file's, else the longest a section needs; a whole number of steps.
void settleDuration(const YAML::Node& root, const YamlCtx& top, const SectionsRead& sr,
                    Scenario& s) {
  if (root["duration"]) {
    s.duration = readPositive(root["duration"], top / "duration");
    if (s.duration < sr.min_duration - kTimeTol)
      (top / "duration").fail(root["duration"], fmt::format("{} s {}", s.duration, sr.min_why));
    s.steps =
        wholeSteps(s.duration, s.timestep, root["duration"], top / "duration", "the duration");
    return;
  }
  if (!(sr.default_duration > 0)) top.fail(root, "missing required key 'duration'");
  s.duration = sr.default_duration;
  s.steps = wholeSteps(s.duration, s.timestep, sr.default_at, sr.default_ctx,
                       "the duration this section needs");
}

// Render requests: times within the run.
void readRender(const YAML::Node& n, const YamlCtx& ctx, Scenario& s) {
  s.render = parseRenderRequests(n, ctx);
  for (std::size_t i = 0; i < s.render.size(); ++i) {
    const RenderRequest& r = s.render[i];
    const YamlCtx rc = ctx[i];
    validateRenderRequest(r);
    for (double t : r.times)
      if (t > s.duration + kTimeTol)
        throw InputError(
            s.file, r.line, (rc / "times").path,
            fmt::format("time {} s is after the scenario's duration {} s", t, s.duration));
    if (r.t_end > s.duration + kTimeTol)
      throw InputError(s.file, r.line, (rc / "span").path,
                       fmt::format("the span ends at {} s, after the scenario's duration {} s",
                                   r.t_end, s.duration));
  }
}

}  // namespace

ModelOptions modelOptions(const Scenario& s) {
  ModelOptions mo;
  mo.bearing = s.bearing;
  mo.integrator = s.integrator;
  mo.timestep = s.timestep;
  return mo;
}

void fitRenders(ModelOptions& o, const std::vector<RenderRequest>& renders) {
  for (const RenderRequest& r : renders) {
    o.offwidth = std::max(o.offwidth, r.width);
    o.offheight = std::max(o.offheight, r.height);
  }
}

std::filesystem::path defaultScenarioPath() {
  return shippedFile(std::filesystem::path("scenarios") / "default.yaml");
}

Scenario loadScenario(const std::filesystem::path& path, const ScenarioSections& sections) {
  return parseScenario(loadYamlFile(path.string()), path, sections);
}

Scenario parseScenario(const YAML::Node& root, const std::filesystem::path& file,
                       const ScenarioSections& sections) {
  const YamlCtx top{file.string(), ""};
  if (!root.IsMap()) top.fail(root, "a scenario file must be a map of keys");
  std::vector<std::string> keys = kTopKeys;
  for (const SectionSpec& spec : sections) keys.push_back(spec.key);
  checkMap(root, top, keys, {"testbed"});

  // Keys a present section does not go with, before either is read.
  for (const SectionSpec& spec : sections)
    for (const std::string& ex : spec.excludes)
      if (root[spec.key] && root[ex])
        (top / ex).fail(root[ex], fmt::format("give either '{}' or '{}', not both: {}", ex,
                                              spec.key, spec.excludes_why));
  Scenario s;
  readCore(root, top, file, s);
  CommandReader cr(s.testbed, s.q_initial);
  if (root["commands"]) cr.read(root["commands"], top / "commands");
  const SectionsRead sr = readSections(root, top, s, cr, sections);
  settleDuration(root, top, sr, s);
  cr.finish(s.duration);
  s.commands = cr.commands;
  s.plan = cr.plan();
  s.warnings = commandWarnings(root, s);

  if (root["captures"]) readCaptures(root["captures"], top / "captures", s);
  for (const auto& c : cr.rest_captures) s.captures.push_back(c);
  std::stable_sort(s.captures.begin(), s.captures.end(),
                   [](const CaptureRequest& a, const CaptureRequest& b) { return a.t < b.t; });

  s.outputs.dir = std::filesystem::path("out") / s.name;
  if (root["outputs"]) readOutputs(root["outputs"], top / "outputs", s);
  const YAML::Node outs = root["outputs"];
  s.where.state_every = {
      "outputs.state_every",
      YamlCtx::line(outs && outs.IsMap() && outs["state_every"] ? outs["state_every"]
                                                                : (outs ? outs : root))};
  if (s.steps / s.outputs.state_every + 1 > kMaxStateRows)
    (top / "outputs" / "state_every")
        .fail(root["outputs"] ? root["outputs"] : root,
              fmt::format("{} steps recorded every {} step(s) are more than the {} state rows a "
                          "run may keep: raise outputs.state_every to at least {}",
                          s.steps, s.outputs.state_every, kMaxStateRows,
                          s.steps / (kMaxStateRows - 1) + 1));
  if (!sr.output_subdir.empty()) s.outputs.dir /= sr.output_subdir;
  if (root["render"])
    readRender(root["render"], top / "render", s);
  else
    s.render = defaultRenderRequests(s.file);
  return s;
}

}  // namespace fssim
