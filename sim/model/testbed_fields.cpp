#include "testbed_fields.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>

namespace fssim::detail {

const std::vector<std::string>& topKeys() {
  static const std::vector<std::string> k = {"name",       "bearing",  "gravity",
                                             "table_size", "timestep", "base",
                                             "link_types", "arms",     "vehicles", "capture_contact"};
  return k;
}
const std::vector<std::string>& baseKeys() {
  static const std::vector<std::string> k = {"mass",  "inertia", "footprint", "com_height",
                                             "faces", "pads",    "marker",    "rgba"};
  return k;
}
const std::vector<std::string>& faceKeys() {
  static const std::vector<std::string> k = {"mount", "theta_deg"};
  return k;
}
const std::vector<std::string>& padKeys() {
  static const std::vector<std::string> k = {"position", "radius"};
  return k;
}
const std::vector<std::string>& armKeys() {
  static const std::vector<std::string> k = {"name", "face", "base_to_joint1", "links"};
  return k;
}
const std::vector<std::string>& baseToJoint1Keys() {
  static const std::vector<std::string> k = {"x", "y", "z", "theta_deg"};
  return k;
}
const std::vector<std::string>& linkFieldKeys() {
  static const std::vector<std::string> k = {"mass",  "inertia",    "length",   "com",
                                             "joint", "offset_deg", "armature", "torque_limit",
                                             "pad",   "rgba",       "servo",    "attach", "tool"};
  return k;
}
const std::vector<std::string>& linkEntryKeys() {
  static const std::vector<std::string> k = [] {
    std::vector<std::string> v = linkFieldKeys();
    for (const char* e : {"name", "type", "parent"}) v.emplace_back(e);
    return v;
  }();
  return k;
}
const std::vector<std::string>& jointKeys() {
  static const std::vector<std::string> k = {"type",      "axis",  "lower_deg",
                                             "upper_deg", "lower", "upper"};
  return k;
}
const std::vector<std::string>& attachKeys() {
  static const std::vector<std::string> k = {"xyz", "rpy_deg"};
  return k;
}

const std::vector<std::string>& vehicleKeys() {
  static const std::vector<std::string> k = {"name",      "vicon",      "mass", "inertia",
                                             "footprint", "com_height", "pads", "marker",
                                             "rgba",      "pose",       "twist", "fixture"};
  return k;
}
const std::vector<std::string>& vehiclePoseKeys() {
  static const std::vector<std::string> k = {"x", "y", "yaw_deg"};
  return k;
}
const std::vector<std::string>& vehicleTwistKeys() {
  static const std::vector<std::string> k = {"vx", "vy", "yaw_rate_deg_s"};
  return k;
}

void readBodyFields(const YAML::Node& bn, const YamlCtx& bc, Base& B) {
  B.mass = readPositive(bn["mass"], bc / "mass");
  B.inertia = readInertia(bn["inertia"], bc / "inertia");
  B.footprint = readVector3(bn["footprint"], bc / "footprint");
  if (!(B.footprint.minCoeff() > 0))
    (bc / "footprint").fail(bn["footprint"], "footprint sizes must be positive");
  B.com_height = readPositive(bn["com_height"], bc / "com_height");
  AirPad fallback;
  fallback.position = Eigen::Vector3d(0, 0, -B.com_height);
  if (bn["pads"]) {
    const YamlCtx pc = bc / "pads";
    if (!bn["pads"].IsSequence()) pc.fail(bn["pads"], "expected a list of pads");
    for (std::size_t i = 0; i < bn["pads"].size(); ++i)
      B.pads.push_back(readPad(bn["pads"][i], pc[i], fallback));
  } else {
    fallback.radius = std::min(B.footprint.x(), B.footprint.y()) / 4;
    fallback.source = sourceOf(bn, bc);
    B.pads.push_back(fallback);
  }
  if (bn["marker"]) B.marker = readVector3(bn["marker"], bc / "marker");
  if (bn["rgba"]) B.rgba = readRgba(bn["rgba"], bc / "rgba");
}

SourceRef sourceOf(const YAML::Node& n, const YamlCtx& ctx) { return {YamlCtx::line(n), ctx.path}; }

Eigen::Matrix3d readInertia(const YAML::Node& n, const YamlCtx& ctx) {
  Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
  if (n.IsSequence() && n.size() == 3 && n[0].IsSequence()) {
    for (int r = 0; r < 3; ++r) I.row(r) = readVector3(n[r], ctx[r]).transpose();
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > kInertiaTol)
      ctx.fail(n, "inertia tensor is not symmetric");
  } else if (n.IsSequence() && n.size() == 3) {
    I.diagonal() = readVector3(n, ctx);
  } else if (n.IsSequence() && n.size() == 6) {
    const Eigen::VectorXd v = readVector(n, ctx, 6);
    I << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  } else {
    ctx.fail(n, "inertia must be [Ixx, Iyy, Izz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 matrix");
  }
  // Physical inertia: positive definite, principal moments obey A + B >= C.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Eigen::Vector3d m = es.eigenvalues();
  if (!(m.minCoeff() > 0.0))
    ctx.fail(n, fmt::format("inertia tensor is not positive definite (principal moments {}, {}, "
                            "{})",
                            m[0], m[1], m[2]));
  if (m[0] + m[1] < m[2] - kInertiaTol)
    ctx.fail(
        n, fmt::format("inertia violates the triangle inequality: {} + {} < {}", m[0], m[1], m[2]));
  return I;
}

std::array<double, 4> readRgba(const YAML::Node& n, const YamlCtx& ctx) {
  const Eigen::VectorXd v = readVector(n, ctx, 4);
  std::array<double, 4> c{};
  for (int i = 0; i < 4; ++i) {
    if (v[i] < 0.0 || v[i] > 1.0) ctx.fail(n, "colour components must lie in [0, 1]");
    c[i] = v[i];
  }
  return c;
}

AirPad readPad(const YAML::Node& n, const YamlCtx& ctx, const AirPad& fallback) {
  checkMap(n, ctx, padKeys());
  AirPad p = fallback;
  p.source = sourceOf(n, ctx);
  if (n["position"]) p.position = readVector3(n["position"], ctx / "position");
  if (n["radius"]) p.radius = readPositive(n["radius"], ctx / "radius");
  return p;
}

bool Layered::has(const std::string& k) const { return own[k] || (type && type[k]); }
std::pair<YAML::Node, YamlCtx> Layered::get(const std::string& k) const {
  if (own[k]) return {own[k], own_ctx / k};
  return {type[k], type_ctx / k};
}
bool Layered::hasSub(const std::string& k, const std::string& s) const {
  return (own[k] && own[k][s]) || (type && type[k] && type[k][s]);
}
std::pair<YAML::Node, YamlCtx> Layered::getSub(const std::string& k, const std::string& s) const {
  if (own[k] && own[k][s]) return {own[k][s], own_ctx / k / s};
  return {type[k][s], type_ctx / k / s};
}

namespace {

// Joint type, axis and travel (q without the offset) [rad or m].
void readJoint(const Layered& f, Link& L) {
  if (f.own["joint"]) checkMap(f.own["joint"], f.own_ctx / "joint", jointKeys());
  if (f.type && f.type["joint"]) checkMap(f.type["joint"], f.type_ctx / "joint", jointKeys());
  if (f.hasSub("joint", "type")) {
    auto [n, c] = f.getSub("joint", "type");
    L.joint = readChoice(n, c, {"revolute", "prismatic"}) == "revolute" ? JointType::Revolute
                                                                        : JointType::Prismatic;
  }
  if (f.hasSub("joint", "axis")) {
    auto [n, c] = f.getSub("joint", "axis");
    const Eigen::Vector3d a = readVector3(n, c);
    if (!(a.norm() > 1e-9)) c.fail(n, "joint axis must not be zero");
    L.axis = a.normalized();
  }
  const bool rev = L.joint == JointType::Revolute;
  const char* lo_key = rev ? "lower_deg" : "lower";
  const char* hi_key = rev ? "upper_deg" : "upper";
  for (const char* w : {rev ? "lower" : "lower_deg", rev ? "upper" : "upper_deg"}) {
    if (f.hasSub("joint", w)) {
      auto [n, c] = f.getSub("joint", w);
      c.fail(n, rev ? "revolute joint travel is given in degrees: use lower_deg/upper_deg"
                    : "prismatic joint travel is given in metres: use lower/upper");
    }
  }
  const double scale = rev ? kDeg : 1.0;
  // Defaults: +-90 deg (revolute), +-0.1 m (prismatic).
  const double default_lo = rev ? -90.0 : -0.1;
  const double default_hi = rev ? 90.0 : 0.1;
  double lo = default_lo, hi = default_hi;
  const bool has_lo = f.hasSub("joint", lo_key), has_hi = f.hasSub("joint", hi_key);
  std::pair<YAML::Node, YamlCtx> lo_at, hi_at;
  if (has_lo) {
    lo_at = f.getSub("joint", lo_key);
    lo = readDouble(lo_at.first, lo_at.second);
  }
  if (has_hi) {
    hi_at = f.getSub("joint", hi_key);
    hi = readDouble(hi_at.first, hi_at.second);
  }
  if (!(hi > lo)) {
    // Empty travel: blame the key that was given (the upper one if both were).
    const auto& [n, c] = has_hi ? hi_at : lo_at;
    if (has_hi && has_lo) {
      c.fail(n, fmt::format("empty travel: {} {} must exceed {} {}", hi_key, hi, lo_key, lo));
    } else if (has_hi) {
      c.fail(n, fmt::format("empty travel: {} {} must exceed the default {} {}; give {} too",
                            hi_key, hi, lo_key, default_lo, lo_key));
    } else {
      c.fail(n, fmt::format("empty travel: {} {} must be below the default {} {}; give {} too",
                            lo_key, lo, hi_key, default_hi, hi_key));
    }
  }
  L.lower = lo * scale;
  L.upper = hi * scale;
}

}  // namespace

Link readLink(const Layered& f) {
  Link L;
  for (const char* k : {"mass", "inertia", "length"}) {
    if (!f.has(k))
      f.own_ctx.fail(f.own, fmt::format("missing required key '{}' (in the link or its type)", k));
  }
  {
    auto [n, c] = f.get("mass");
    L.mass = readPositive(n, c);
  }
  {
    auto [n, c] = f.get("inertia");
    L.inertia = readInertia(n, c);
  }
  {
    auto [n, c] = f.get("length");
    L.length = readNonNegative(n, c);
  }
  L.com = Eigen::Vector3d(L.length / 2, 0, 0);
  if (f.has("com")) {
    auto [n, c] = f.get("com");
    L.com = readVector3(n, c);
  }
  readJoint(f, L);
  const bool rev = L.joint == JointType::Revolute;
  if (f.has("offset_deg")) {
    auto [n, c] = f.get("offset_deg");
    if (!rev) c.fail(n, "offset_deg applies to revolute joints only");
    L.offset = readDouble(n, c) * kDeg;
  }
  if (f.has("armature")) {
    auto [n, c] = f.get("armature");
    L.armature = readNonNegative(n, c);
  }
  L.torque_limit = 13.0;
  if (f.has("torque_limit")) {
    auto [n, c] = f.get("torque_limit");
    L.torque_limit = readPositive(n, c);
  }
  // Air pad under the CoM by default; the pad's given position is its contact point.
  L.pad.position = L.com;
  L.pad.source = sourceOf(f.own, f.own_ctx);
  if (f.type && f.type["pad"]) L.pad = readPad(f.type["pad"], f.type_ctx / "pad", L.pad);
  if (f.own["pad"]) L.pad = readPad(f.own["pad"], f.own_ctx / "pad", L.pad);
  if (f.has("rgba")) {
    auto [n, c] = f.get("rgba");
    L.rgba = readRgba(n, c);
  }
  // Servo: type settings first, then the link's own overrides.
  if (f.type && f.type["servo"])
    applyServoOverrides(f.type["servo"], f.type_ctx / "servo", L.servo);
  if (f.own["servo"]) applyServoOverrides(f.own["servo"], f.own_ctx / "servo", L.servo);
  // Default armature. Revolute: the rotor inertia reflected through the gear, N^2 J_rotor
  // [kg m^2]. Prismatic: 0 kg (no screw lead is modelled; give `armature` in kg).
  L.tool = readTool(f);
  if (!f.has("armature") && rev) {
    L.armature = L.servo.gear_ratio * L.servo.gear_ratio * L.servo.motor_inertia *
                 L.servo.motor_inertia_unit;
  }
  return L;
}

bool readAttach(const Layered& f, Transform& T) {
  if (!f.has("attach")) return false;
  auto [n, c] = f.get("attach");
  checkMap(n, c, attachKeys());
  if (n["xyz"]) T.p = readVector3(n["xyz"], c / "xyz");
  if (n["rpy_deg"]) {
    const Eigen::Vector3d rpy = readVector3(n["rpy_deg"], c / "rpy_deg") * kDeg;
    // Fixed-axis x-y-z (roll about x, then pitch about y, then yaw about z).
    T.R = (Eigen::AngleAxisd(rpy[2], Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(rpy[1], Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(rpy[0], Eigen::Vector3d::UnitX()))
              .toRotationMatrix();
  }
  return true;
}

}  // namespace fssim::detail
