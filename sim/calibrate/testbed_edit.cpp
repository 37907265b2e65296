#include "fssim/calibrate/testbed_edit.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::calib {

namespace {

constexpr double kDeg = M_PI / 180.0;

// Shortest round-trip text of a number, so that the file reloads to the same double.
std::string num(double v) { return fmt::format("{}", v); }

YAML::Node flowSeq(const std::vector<double>& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (double x : v) n.push_back(num(x));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

YAML::Node findNamed(const YAML::Node& seq, const std::string& name) {
  for (std::size_t i = 0; i < seq.size(); ++i)
    if (seq[i].IsMap() && seq[i]["name"] && seq[i]["name"].as<std::string>() == name) return seq[i];
  return YAML::Node(YAML::NodeType::Undefined);
}

}  // namespace

std::string editTestbedYaml(const std::string& file, const Testbed& tb, const TestbedEdits& edits) {
  YAML::Node root = loadYamlFile(file);
  YAML::Node arms = root["arms"];
  for (const ArmEdit& e : edits.arms) {
    YAML::Node a = findNamed(arms, e.name);
    if (!a.IsDefined()) throw InputError(file, 0, "arms", fmt::format("no arm named '{}'", e.name));
    YAML::Node bj = a["base_to_joint1"];
    if (!bj.IsMap()) {
      bj = YAML::Node(YAML::NodeType::Map);
      bj.SetStyle(YAML::EmitterStyle::Flow);
    }
    if (e.x) bj["x"] = num(*e.x);
    if (e.y) bj["y"] = num(*e.y);
    if (e.theta) bj["theta_deg"] = num(*e.theta / kDeg);
    a["base_to_joint1"] = bj;
  }
  for (const LinkEdit& e : edits.links) {
    const int li = tb.linkIndex(e.name);
    if (li < 0) throw InputError(file, 0, "arms", fmt::format("no link named '{}'", e.name));
    const Link& L = tb.links[static_cast<std::size_t>(li)];
    YAML::Node entry = findNamed(arms[static_cast<std::size_t>(L.arm)]["links"], e.name);
    if (!entry.IsDefined())
      throw InputError(file, 0, "arms", fmt::format("no link entry named '{}'", e.name));
    if (e.length) entry["length"] = num(*e.length);
    if (e.offset) entry["offset_deg"] = num(*e.offset / kDeg);
    if (e.mass) entry["mass"] = num(*e.mass);
    if (e.izz) {
      // Full inertia of the link with Izz replaced; principal form when it is diagonal.
      Eigen::Matrix3d I = L.inertia;
      I(2, 2) = *e.izz;
      const bool diagonal = I(0, 1) == 0 && I(0, 2) == 0 && I(1, 2) == 0;
      entry["inertia"] = diagonal ? flowSeq({I(0, 0), I(1, 1), I(2, 2)})
                                  : flowSeq({I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)});
    }
    if (e.com_x) entry["com"] = flowSeq({*e.com_x, L.com.y(), L.com.z()});
  }
  YAML::Emitter out;
  for (const std::string& c : edits.comment) out << YAML::Comment(c) << YAML::Newline;
  out << root;
  std::string text = std::string(out.c_str()) + "\n";
  // Ready to run: the written file must load.
  parseTestbed(YAML::Load(text), file + " (calibrated)");
  return text;
}

}  // namespace fssim::calib
