#include "fssim/calibrate/testbed_edit.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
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
    if (seq[i].IsMap() && seq[i]["name"] && seq[i]["name"].IsScalar() &&
        seq[i]["name"].Scalar() == name)
      return seq[i];
  return YAML::Node(YAML::NodeType::Undefined);
}

// The arm's base_to_joint1 map, complete (x, y, z, theta_deg: joint 1 may be placed once, so a
// mount given by the arm's face in base.faces moves into it and leaves the face).
YAML::Node completeBaseToJoint1(YAML::Node& root, YAML::Node& a, const Testbed& tb,
                                const std::string& arm_name) {
  const Arm* arm = nullptr;
  for (const Arm& c : tb.arms)
    if (c.name == arm_name) arm = &c;
  YAML::Node bj = a["base_to_joint1"];
  if (bj.IsMap() || !arm) return bj;
  const Face& F = tb.base.faces[static_cast<std::size_t>(arm->face)];
  // Joint 1 in the face frame: p_F = R_BF^T p_B; theta relative to the face.
  const Eigen::Vector3d p_F =
      Eigen::AngleAxisd(-F.yaw, Eigen::Vector3d::UnitZ()) * arm->T_base_joint1.p;
  const double theta = std::atan2(arm->T_base_joint1.R(1, 0), arm->T_base_joint1.R(0, 0)) - F.yaw;
  bj = YAML::Node(YAML::NodeType::Map);
  bj.SetStyle(YAML::EmitterStyle::Flow);
  bj["x"] = num(p_F.x());
  bj["y"] = num(p_F.y());
  bj["z"] = num(p_F.z());
  bj["theta_deg"] = num(std::remainder(theta, 2 * M_PI) / kDeg);
  YAML::Node faces = root["base"]["faces"];
  if (faces.IsMap() && faces[F.name].IsMap()) {
    faces[F.name].remove("mount");
    faces[F.name].remove("theta_deg");
    if (faces[F.name].size() == 0) faces.remove(F.name);
    if (faces.size() == 0) root["base"].remove("faces");
  }
  return bj;
}

}  // namespace

std::string editTestbedYaml(const std::string& file, const Testbed& tb, const TestbedEdits& edits) {
  YAML::Node root = loadYamlFile(file);
  YAML::Node arms = root["arms"];
  for (const ArmEdit& e : edits.arms) {
    YAML::Node a = findNamed(arms, e.name);
    if (!a.IsDefined()) throw InputError(file, 0, "arms", fmt::format("no arm named '{}'", e.name));
    YAML::Node bj = completeBaseToJoint1(root, a, tb, e.name);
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
