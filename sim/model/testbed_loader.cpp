#include "fssim/model/testbed_loader.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "fssim/model/yaml_util.hpp"

namespace fssim {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Symmetry and triangle-inequality slack for inertias read from files [kg m^2].
constexpr double kInertiaTol = 1e-12;

const std::vector<std::string> kFaceNames = {"+x", "-x", "+y", "-y"};
const std::vector<double> kFaceYaw = {0.0, M_PI, M_PI / 2, -M_PI / 2};

const std::vector<std::string> kTopKeys = {"name",     "bearing", "gravity",    "table_size",
                                           "timestep", "base",    "link_types", "arms"};
const std::vector<std::string> kBaseKeys = {"mass",  "inertia", "footprint", "com_height",
                                            "faces", "pads",    "marker",    "rgba"};
// Keys a link type defines and a link entry may override.
const std::vector<std::string> kLinkFieldKeys = {"mass",         "inertia", "length", "com",
                                                 "joint",        "offset_deg", "armature",
                                                 "torque_limit", "pad",     "rgba",   "servo",
                                                 "attach"};
const std::vector<std::string> kJointKeys = {"type",      "axis",      "lower_deg",
                                             "upper_deg", "lower",     "upper"};

Eigen::Matrix3d rotZ(double theta) {
  return Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

// Inertia as [Ixx, Iyy, Izz] (principal), [Ixx, Iyy, Izz, Ixy, Ixz, Iyz], or a 3x3 list of rows.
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
    ctx.fail(n,
             "inertia must be [Ixx, Iyy, Izz], [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 matrix");
  }
  // Physical inertia: positive definite, principal moments obey A + B >= C.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(I);
  const Eigen::Vector3d m = es.eigenvalues();
  if (!(m.minCoeff() > 0.0))
    ctx.fail(n, fmt::format("inertia tensor is not positive definite (principal moments {}, {}, "
                            "{})",
                            m[0], m[1], m[2]));
  if (m[0] + m[1] < m[2] - kInertiaTol)
    ctx.fail(n, fmt::format("inertia violates the triangle inequality: {} + {} < {}", m[0], m[1],
                            m[2]));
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
  checkMap(n, ctx, {"position", "radius"});
  AirPad p = fallback;
  if (n["position"]) p.position = readVector3(n["position"], ctx / "position");
  if (n["radius"]) p.radius = readPositive(n["radius"], ctx / "radius");
  return p;
}

// A link's fields come from its own entry first, then from its catalogue type.
struct Layered {
  YAML::Node own, type;
  YamlCtx own_ctx, type_ctx;

  bool has(const std::string& k) const { return own[k] || (type && type[k]); }
  std::pair<YAML::Node, YamlCtx> get(const std::string& k) const {
    if (own[k]) return {own[k], own_ctx / k};
    return {type[k], type_ctx / k};
  }
  // Map-valued field: sub-key looked up in the link entry's map, then the type's map.
  bool hasSub(const std::string& k, const std::string& s) const {
    return (own[k] && own[k][s]) || (type && type[k] && type[k][s]);
  }
  std::pair<YAML::Node, YamlCtx> getSub(const std::string& k, const std::string& s) const {
    if (own[k] && own[k][s]) return {own[k][s], own_ctx / k / s};
    return {type[k][s], type_ctx / k / s};
  }
};

Link readLink(const Layered& f, const std::string& file) {
  Link L;
  // Required physical fields.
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
  // Joint: type, axis, travel.
  if (f.own["joint"]) checkMap(f.own["joint"], f.own_ctx / "joint", kJointKeys);
  if (f.type && f.type["joint"]) checkMap(f.type["joint"], f.type_ctx / "joint", kJointKeys);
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
  const char* wrong_lo = rev ? "lower" : "lower_deg";
  const char* wrong_hi = rev ? "upper" : "upper_deg";
  for (const char* w : {wrong_lo, wrong_hi}) {
    if (f.hasSub("joint", w)) {
      auto [n, c] = f.getSub("joint", w);
      c.fail(n, rev ? "revolute joint travel is given in degrees: use lower_deg/upper_deg"
                    : "prismatic joint travel is given in metres: use lower/upper");
    }
  }
  const double scale = rev ? kDeg : 1.0;
  L.lower = rev ? -M_PI / 2 : -0.1;
  L.upper = rev ? M_PI / 2 : 0.1;
  if (f.hasSub("joint", lo_key)) {
    auto [n, c] = f.getSub("joint", lo_key);
    L.lower = readDouble(n, c) * scale;
  }
  if (f.hasSub("joint", hi_key)) {
    auto [n, c] = f.getSub("joint", hi_key);
    L.upper = readDouble(n, c) * scale;
    if (!(L.upper > L.lower)) c.fail(n, "joint upper limit must exceed the lower limit");
  }
  if (f.has("offset_deg")) {
    auto [n, c] = f.get("offset_deg");
    L.offset = readDouble(n, c) * (rev ? kDeg : 1.0);
    if (!rev) c.fail(n, "offset_deg applies to revolute joints only");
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
  if (f.type && f.type["pad"]) L.pad = readPad(f.type["pad"], f.type_ctx / "pad", L.pad);
  if (f.own["pad"]) L.pad = readPad(f.own["pad"], f.own_ctx / "pad", L.pad);
  if (f.has("rgba")) {
    auto [n, c] = f.get("rgba");
    L.rgba = readRgba(n, c);
  }
  // Servo: type settings first, then the link's own overrides.
  if (f.type && f.type["servo"]) applyServoOverrides(f.type["servo"], f.type_ctx / "servo", L.servo);
  if (f.own["servo"]) applyServoOverrides(f.own["servo"], f.own_ctx / "servo", L.servo);
  // Rotor inertia reflected through the gear, N^2 J_rotor, unless the file gives it directly.
  if (!f.has("armature")) {
    L.armature = L.servo.gear_ratio * L.servo.gear_ratio * L.servo.motor_inertia *
                 L.servo.motor_inertia_unit;
  }
  (void)file;
  return L;
}

// `attach: {xyz: [..], rpy_deg: [..]}`: the joint frame in the parent's frame.
bool readAttach(const Layered& f, Transform& T) {
  if (!f.has("attach")) return false;
  auto [n, c] = f.get("attach");
  checkMap(n, c, {"xyz", "rpy_deg"});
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

}  // namespace

BearingModel parseBearingModel(const std::string& s) {
  if (s == "ideal") return BearingModel::Ideal;
  if (s == "contact") return BearingModel::Contact;
  if (s == "free") return BearingModel::Free;
  throw std::invalid_argument("unknown bearing model '" + s + "' (ideal, contact, free)");
}

Testbed parseTestbed(const YAML::Node& root, const std::string& file) {
  const YamlCtx top{file, ""};
  checkMap(root, top, kTopKeys, {"base", "arms"});
  Testbed tb;
  tb.source = file;
  tb.name = root["name"] ? readString(root["name"], top / "name") : std::string("testbed");
  if (root["bearing"])
    tb.bearing = parseBearingModel(
        readChoice(root["bearing"], top / "bearing", {"ideal", "contact", "free"}));
  if (root["gravity"]) tb.gravity = readNonNegative(root["gravity"], top / "gravity");
  if (root["table_size"]) {
    const Eigen::VectorXd t = readVector(root["table_size"], top / "table_size", 2);
    if (!(t.minCoeff() > 0)) top.fail(root["table_size"], "table size must be positive");
    tb.table_size = t;
  }
  if (root["timestep"]) tb.timestep = readPositive(root["timestep"], top / "timestep");

  // --- Base ---------------------------------------------------------------------------------
  const YAML::Node bn = root["base"];
  const YamlCtx bc = top / "base";
  checkMap(bn, bc, kBaseKeys, {"mass", "inertia", "footprint", "com_height"});
  Base& B = tb.base;
  B.mass = readPositive(bn["mass"], bc / "mass");
  B.inertia = readInertia(bn["inertia"], bc / "inertia");
  B.footprint = readVector3(bn["footprint"], bc / "footprint");
  if (!(B.footprint.minCoeff() > 0)) bc.fail(bn["footprint"], "footprint sizes must be positive");
  B.com_height = readPositive(bn["com_height"], bc / "com_height");
  for (int i = 0; i < 4; ++i) {
    Face& F = B.faces[i];
    F.name = kFaceNames[i];
    F.yaw = kFaceYaw[i];
    const double half = (i < 2 ? B.footprint.x() : B.footprint.y()) / 2;
    F.mount = Eigen::Vector3d(half, 0, 0);
  }
  if (bn["faces"]) {
    const YamlCtx fc = bc / "faces";
    checkMap(bn["faces"], fc, kFaceNames);
    for (int i = 0; i < 4; ++i) {
      const YAML::Node fn = bn["faces"][kFaceNames[i]];
      if (!fn) continue;
      const YamlCtx c = fc / kFaceNames[i];
      checkMap(fn, c, {"mount", "theta_deg"});
      if (fn["mount"]) B.faces[i].mount = readVector3(fn["mount"], c / "mount");
      if (fn["theta_deg"]) B.faces[i].mount_theta = readDouble(fn["theta_deg"], c / "theta_deg") * kDeg;
    }
  }
  if (bn["pads"]) {
    const YamlCtx pc = bc / "pads";
    if (!bn["pads"].IsSequence()) pc.fail(bn["pads"], "expected a list of pads");
    for (std::size_t i = 0; i < bn["pads"].size(); ++i) {
      AirPad fallback;
      fallback.position = Eigen::Vector3d(0, 0, -B.com_height);
      B.pads.push_back(readPad(bn["pads"][i], pc[i], fallback));
    }
  } else {
    AirPad p;
    p.position = Eigen::Vector3d(0, 0, -B.com_height);
    p.radius = std::min(B.footprint.x(), B.footprint.y()) / 4;
    B.pads.push_back(p);
  }
  if (bn["marker"]) B.marker = readVector3(bn["marker"], bc / "marker");
  if (bn["rgba"]) B.rgba = readRgba(bn["rgba"], bc / "rgba");

  // --- Link catalogue -----------------------------------------------------------------------
  std::map<std::string, std::pair<YAML::Node, YamlCtx>> types;
  if (root["link_types"]) {
    const YamlCtx tc = top / "link_types";
    if (!root["link_types"].IsMap()) tc.fail(root["link_types"], "expected a map of link types");
    for (const auto& kv : root["link_types"]) {
      const std::string tname = kv.first.as<std::string>();
      const YamlCtx c = tc / tname;
      checkMap(kv.second, c, kLinkFieldKeys);
      types.emplace(tname, std::make_pair(kv.second, c));
    }
  }

  // --- Arms ----------------------------------------------------------------------------------
  const YamlCtx ac = top / "arms";
  const YAML::Node arms = root["arms"];
  if (!arms.IsSequence() || arms.size() == 0) ac.fail(arms, "expected a non-empty list of arms");
  std::set<std::string> names = {"base", "world", "table"};
  std::map<int, std::string> face_owner;
  std::vector<std::string> link_entry_keys = kLinkFieldKeys;
  for (const char* k : {"name", "type", "parent"}) link_entry_keys.push_back(k);
  std::vector<std::string> type_names;
  for (const auto& t : types) type_names.push_back(t.first);

  for (std::size_t ai = 0; ai < arms.size(); ++ai) {
    const YAML::Node an = arms[ai];
    const YamlCtx c = ac[ai];
    checkMap(an, c, {"name", "face", "base_to_joint1", "links"}, {"name", "face", "links"});
    Arm arm;
    arm.name = readString(an["name"], c / "name");
    if (!names.insert(arm.name).second)
      (c / "name").fail(an["name"], fmt::format("duplicate name '{}'", arm.name));
    const std::string face = readChoice(an["face"], c / "face", kFaceNames);
    arm.face = static_cast<int>(
        std::find(kFaceNames.begin(), kFaceNames.end(), face) - kFaceNames.begin());
    if (face_owner.count(arm.face))
      (c / "face").fail(an["face"], fmt::format("face {} already carries arm '{}'", face,
                                                face_owner[arm.face]));
    face_owner[arm.face] = arm.name;

    // Joint-1 frame: face mount, optionally replaced by base_to_joint1 {x, y, theta_deg}.
    const Face& F = B.faces[arm.face];
    Eigen::Vector3d p_F = F.mount;
    double theta_F = F.mount_theta;
    if (an["base_to_joint1"]) {
      const YAML::Node bj = an["base_to_joint1"];
      const YamlCtx bjc = c / "base_to_joint1";
      checkMap(bj, bjc, {"x", "y", "z", "theta_deg"});
      p_F.x() = readDoubleOr(bj, "x", bjc, p_F.x());
      p_F.y() = readDoubleOr(bj, "y", bjc, p_F.y());
      p_F.z() = readDoubleOr(bj, "z", bjc, p_F.z());
      if (bj["theta_deg"]) theta_F = readDouble(bj["theta_deg"], bjc / "theta_deg") * kDeg;
    }
    const Eigen::Matrix3d R_BF = rotZ(F.yaw);
    arm.T_base_joint1.R = R_BF * rotZ(theta_F);
    arm.T_base_joint1.p = R_BF * p_F;

    // Links in file order, with their parents; reordered depth-first below.
    const YAML::Node ln = an["links"];
    const YamlCtx lc = c / "links";
    if (!ln.IsSequence() || ln.size() == 0) lc.fail(ln, "expected a non-empty list of links");
    std::vector<Link> file_links;
    std::vector<int> file_parent;  // index into file_links, -1 = base
    std::map<std::string, int> local;
    for (std::size_t li = 0; li < ln.size(); ++li) {
      const YAML::Node e = ln[li];
      const YamlCtx ec = lc[li];
      checkMap(e, ec, link_entry_keys, {"name"});
      const std::string lname = readString(e["name"], ec / "name");
      if (!names.insert(lname).second)
        (ec / "name").fail(e["name"], fmt::format("duplicate name '{}'", lname));
      Layered f{e, YAML::Node(), ec, ec};
      std::string tname;
      if (e["type"]) {
        tname = readString(e["type"], ec / "type");
        auto it = types.find(tname);
        if (it == types.end()) {
          const std::string hint = closestMatch(tname, type_names);
          (ec / "type").fail(e["type"], fmt::format("unknown link type '{}'{}", tname,
                                                    hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
        }
        f.type = it->second.first;
        f.type_ctx = it->second.second;
      }
      Link L = readLink(f, file);
      L.name = lname;
      L.type = tname;
      L.arm = static_cast<int>(ai);
      int parent = static_cast<int>(li) - 1;  // serial chain by default
      if (e["parent"]) {
        const std::string pname = readString(e["parent"], ec / "parent");
        if (pname == "base") {
          parent = -1;
        } else if (local.count(pname)) {
          parent = local[pname];
        } else {
          std::vector<std::string> earlier;
          for (const auto& kv : local) earlier.push_back(kv.first);
          const std::string hint = closestMatch(pname, earlier);
          (ec / "parent").fail(e["parent"],
                               fmt::format("parent '{}' is not an earlier link of arm '{}'{}",
                                           pname, arm.name,
                                           hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
        }
      }
      if (parent == -1 && li != 0 && !e["parent"]) parent = -1;
      if (parent == -1 && std::count(file_parent.begin(), file_parent.end(), -1) > 0)
        (ec / "parent").fail(e, fmt::format("arm '{}' already has its root link on the base; "
                                            "a second arm needs its own face",
                                            arm.name));
      // Joint frame in the parent: base -> joint-1 mount; link -> parent's distal joint.
      Transform T;
      if (parent == -1) {
        T = arm.T_base_joint1;
        if (readAttach(f, T)) (ec / "attach").fail(e, "the root link is placed by base_to_joint1");
      } else {
        T.p = Eigen::Vector3d(file_links[parent].length, 0, 0);
        readAttach(f, T);
      }
      L.T_parent_joint = T;
      local[lname] = static_cast<int>(li);
      file_links.push_back(L);
      file_parent.push_back(parent);
    }
    // Depth-first order, children in file order.
    std::vector<std::vector<int>> kids(file_links.size());
    int root_idx = -1;
    for (std::size_t i = 0; i < file_links.size(); ++i) {
      if (file_parent[i] < 0)
        root_idx = static_cast<int>(i);
      else
        kids[file_parent[i]].push_back(static_cast<int>(i));
    }
    std::vector<int> global(file_links.size(), -1);
    std::function<void(int, int)> visit = [&](int i, int parent_global) {
      const int g = static_cast<int>(tb.links.size());
      global[i] = g;
      Link L = file_links[i];
      L.parent = parent_global;
      tb.links.push_back(L);
      if (parent_global >= 0) tb.links[parent_global].children.push_back(g);
      arm.links.push_back(g);
      for (int k : kids[i]) visit(k, g);
    };
    visit(root_idx, -1);
    tb.arms.push_back(arm);
  }
  validateTestbed(tb);
  return tb;
}

Testbed loadTestbed(const std::string& path) { return parseTestbed(loadYamlFile(path), path); }

void validateTestbed(const Testbed& tb) {
  auto checkInertia = [](const std::string& who, double mass, const Eigen::Matrix3d& I) {
    if (!(mass > 0) || !std::isfinite(mass))
      throw std::invalid_argument(who + ": mass must be positive and finite");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > kInertiaTol || !I.allFinite())
      throw std::invalid_argument(who + ": inertia must be symmetric and finite");
    const Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (!(m.minCoeff() > 0)) throw std::invalid_argument(who + ": inertia not positive definite");
    if (m[0] + m[1] < m[2] - kInertiaTol)
      throw std::invalid_argument(who + ": inertia violates the triangle inequality");
  };
  checkInertia("base", tb.base.mass, tb.base.inertia);
  for (std::size_t i = 0; i < tb.links.size(); ++i) {
    const Link& L = tb.links[i];
    checkInertia("link " + L.name, L.mass, L.inertia);
    if (L.parent >= static_cast<int>(i))
      throw std::invalid_argument("link " + L.name + ": parent must precede the link");
    if (std::abs(L.axis.norm() - 1.0) > 1e-12)
      throw std::invalid_argument("link " + L.name + ": joint axis must be a unit vector");
    if (!(L.upper > L.lower)) throw std::invalid_argument("link " + L.name + ": empty travel");
  }
}

int Testbed::linkIndex(const std::string& n) const {
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].name == n) return static_cast<int>(i);
  return -1;
}

double Testbed::totalMass() const {
  double m = base.mass;
  for (const auto& L : links) m += L.mass;
  return m;
}

const char* toString(BearingModel m) {
  switch (m) {
    case BearingModel::Ideal:
      return "ideal";
    case BearingModel::Contact:
      return "contact";
    case BearingModel::Free:
      return "free";
  }
  return "?";
}

const char* toString(Integrator i) {
  switch (i) {
    case Integrator::Euler:
      return "Euler";
    case Integrator::RK4:
      return "RK4";
    case Integrator::Implicit:
      return "implicit";
  }
  return "?";
}

Integrator parseIntegrator(const std::string& name) {
  for (Integrator i : {Integrator::Euler, Integrator::RK4, Integrator::Implicit})
    if (name == toString(i)) return i;
  throw std::invalid_argument("unknown integrator '" + name + "' (Euler, RK4, implicit)");
}

}  // namespace fssim
