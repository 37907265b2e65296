#include "fssim/scenario/capture_spec.hpp"

#include <fmt/format.h>

#include <cmath>
#include <memory>

namespace fssim {

namespace {

const std::vector<std::string> kKeys = {"vehicle", "tool", "at", "envelope", "settle"};
const std::vector<std::string> kEnvelopeKeys = {"position", "angle_deg", "speed"};

int readVehicle(const YAML::Node& n, const YamlCtx& c, const Testbed& tb) {
  const std::string name = readString(n, c);
  std::vector<std::string> names;
  for (std::size_t k = 0; k < tb.vehicles.size(); ++k) {
    if (tb.vehicles[k].name == name) {
      if (!tb.vehicles[k].fixture.fitted())
        c.fail(n, fmt::format("vehicle '{}' has no fixture to capture (testbed: vehicles[{}]"
                              ".fixture)",
                              name, k));
      return static_cast<int>(k);
    }
    names.push_back(tb.vehicles[k].name);
  }
  const std::string hint = closestMatch(name, names);
  c.fail(n, fmt::format("no vehicle '{}' in the testbed{}{}", name,
                        names.empty() ? " (it has none)" : "",
                        hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
}

int readTool(const YAML::Node& m, const YamlCtx& c, const Testbed& tb) {
  const std::vector<int> tools = tb.toolLinks();
  std::vector<std::string> names;
  for (int i : tools) names.push_back(tb.links[static_cast<std::size_t>(i)].name);
  if (!m["tool"]) {
    if (tools.size() == 1) return tools.front();
    c.fail(m, tools.empty() ? std::string("the testbed has no tool (a leaf link's `tool`)")
                            : fmt::format("the testbed has {} tools: name one with `tool`",
                                          tools.size()));
  }
  const std::string name = readString(m["tool"], c / "tool");
  for (std::size_t k = 0; k < tools.size(); ++k)
    if (names[k] == name) return tools[k];
  const std::string hint = closestMatch(name, names);
  (c / "tool").fail(m["tool"], fmt::format("no link with a tool called '{}'{}", name,
                                           hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
}

SectionOutput parse(const YAML::Node& n, const YamlCtx& c, const SectionInput& in) {
  checkMap(n, c, kKeys, {"vehicle"});
  const Testbed& tb = in.draft.testbed;
  auto spec = std::make_shared<CaptureSpec>();
  spec->vehicle = readVehicle(n["vehicle"], c / "vehicle", tb);
  spec->tool = readTool(n, c, tb);
  SectionOutput out;
  if (n["at"]) {
    spec->at = readNonNegative(n["at"], c / "at");
    out.min_duration = *spec->at;
    // Read after the duration: "6 s ends before capture.at = 100 s, ...".
    out.min_duration_why =
        fmt::format("ends before capture.at = {:.9g} s, when the latch is commanded", *spec->at);
  }
  if (n["settle"]) spec->settle = readPositive(n["settle"], c / "settle");
  if (const YAML::Node e = n["envelope"]) {
    const YamlCtx ec = c / "envelope";
    checkMap(e, ec, kEnvelopeKeys);
    if (e["position"]) spec->envelope.position = readPositive(e["position"], ec / "position");
    if (e["angle_deg"])
      spec->envelope.angle = readPositive(e["angle_deg"], ec / "angle_deg") * M_PI / 180.0;
    if (e["speed"]) spec->envelope.speed = readPositive(e["speed"], ec / "speed");
  }
  out.data = spec;
  return out;
}

}  // namespace

SectionSpec captureSection() { return {"capture", {}, "", &parse}; }

const CaptureSpec* captureOf(const Scenario& s) { return s.section<CaptureSpec>("capture"); }

}  // namespace fssim
