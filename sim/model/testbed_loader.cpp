#include "fssim/model/testbed_loader.hpp"

#include <fmt/format.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "fssim/model/names.hpp"
#include "fssim/model/yaml_util.hpp"
#include "testbed_fields.hpp"

namespace fssim {

namespace {

using detail::kDeg;
using detail::Layered;

const std::vector<std::string> kFaceNames = {"+x", "-x", "+y", "-y"};
const std::vector<double> kFaceYaw = {0.0, M_PI, M_PI / 2, -M_PI / 2};

Eigen::Matrix3d rotZ(double theta) {
  return Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

}  // namespace

BearingModel parseBearingModel(const std::string& s) {
  if (s == "ideal") return BearingModel::Ideal;
  if (s == "contact") return BearingModel::Contact;
  if (s == "free") return BearingModel::Free;
  throw std::invalid_argument("unknown bearing model '" + s + "' (ideal, contact, free)");
}

namespace {

// Base, faces, pads and the optional base actuators (base_actuators.hpp).
void readBase(const YAML::Node& bn, const YamlCtx& bc, Base& B) {
  std::vector<std::string> base_keys = detail::baseKeys();
  for (const auto& k : baseActuatorKeys()) base_keys.push_back(k);
  checkMap(bn, bc, base_keys, {"mass", "inertia", "footprint", "com_height"});
  detail::readBodyFields(bn, bc, B);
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
      checkMap(fn, c, detail::faceKeys());
      if (fn["mount"]) B.faces[i].mount = readVector3(fn["mount"], c / "mount");
      if (fn["theta_deg"])
        B.faces[i].mount_theta = readDouble(fn["theta_deg"], c / "theta_deg") * kDeg;
    }
  }
  B.actuators = readBaseActuators(bn, bc, B.footprint, B.mass, B.inertia);
}

// The link catalogue: type name -> its map and context.
using TypeTable = std::map<std::string, std::pair<YAML::Node, YamlCtx>>;

TypeTable readLinkTypes(const YAML::Node& n, const YamlCtx& tc) {
  TypeTable types;
  if (!n) return types;
  if (!n.IsMap()) tc.fail(n, "expected a map of link types");
  for (const auto& kv : n) {
    const std::string tname = readKey(kv.first, tc);
    const std::string problem = nameProblem(tname);
    if (!problem.empty()) throw InputError(tc.file, YamlCtx::line(kv.first), tc.path, problem);
    const YamlCtx c = tc / tname;
    checkMap(kv.second, c, detail::linkFieldKeys());
    types.emplace(tname, std::make_pair(kv.second, c));
  }
  return types;
}

// Joint-1 frame of an arm: the face's mount, or the arm's base_to_joint1 {x, y, z, theta_deg}
// (keys not given: the face's default mount, theta 0). Giving both is refused.
void readJoint1Frame(const YAML::Node& an, const YamlCtx& c, const YAML::Node& faces_node,
                     const Base& B, Arm& arm) {
  const Face& F = B.faces[arm.face];
  Eigen::Vector3d p_F = F.mount;
  double theta_F = F.mount_theta;
  if (an["base_to_joint1"]) {
    const YAML::Node bj = an["base_to_joint1"];
    const YamlCtx bjc = c / "base_to_joint1";
    checkMap(bj, bjc, detail::baseToJoint1Keys());
    const YAML::Node fn = faces_node ? faces_node[F.name] : YAML::Node();
    if (fn && (fn["mount"] || fn["theta_deg"])) {
      bjc.fail(bj, fmt::format("joint 1 of arm '{}' is placed twice: by base.faces.{} (line {}) "
                               "and by base_to_joint1; give one of them",
                               arm.name, F.name, YamlCtx::line(fn)));
    }
    p_F = Eigen::Vector3d(B.footprint[arm.face < 2 ? 0 : 1] / 2, 0, 0);
    p_F.x() = readDoubleOr(bj, "x", bjc, p_F.x());
    p_F.y() = readDoubleOr(bj, "y", bjc, p_F.y());
    p_F.z() = readDoubleOr(bj, "z", bjc, p_F.z());
    theta_F = bj["theta_deg"] ? readDouble(bj["theta_deg"], bjc / "theta_deg") * kDeg : 0.0;
  }
  const Eigen::Matrix3d R_BF = rotZ(F.yaw);
  arm.T_base_joint1.R = R_BF * rotZ(theta_F);
  arm.T_base_joint1.p = R_BF * p_F;
}

// What readArmLinks needs from the rest of the file.
struct ArmLinkContext {
  const TypeTable& types;
  std::vector<std::string> type_names;
  std::set<std::string>& names;  // every name so far (unique over the testbed)
};

// One link entry: name, type, fields, parent (file index, -1 = base), joint frame.
Link readArmLink(const YAML::Node& e, const YamlCtx& ec, std::size_t li, const Arm& arm,
                 const std::vector<Link>& file_links, const std::vector<int>& file_parent,
                 const std::map<std::string, int>& local, ArmLinkContext& ctx, int& parent) {
  checkMap(e, ec, detail::linkEntryKeys(), {"name"});
  const std::string lname = readName(e["name"], ec / "name");
  if (!ctx.names.insert(lname).second)
    (ec / "name").fail(e["name"], fmt::format("duplicate name '{}'", lname));
  Layered f{e, YAML::Node(), ec, ec};
  std::string tname;
  if (e["type"]) {
    tname = readString(e["type"], ec / "type");
    auto it = ctx.types.find(tname);
    if (it == ctx.types.end()) {
      const std::string hint = closestMatch(tname, ctx.type_names);
      (ec / "type")
          .fail(e["type"], fmt::format("unknown link type '{}'{}", tname,
                                       hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
    f.type = it->second.first;
    f.type_ctx = it->second.second;
  }
  Link L = detail::readLink(f);
  L.name = lname;
  L.type = tname;
  parent = static_cast<int>(li) - 1;  // serial chain by default
  if (e["parent"]) {
    const std::string pname = readString(e["parent"], ec / "parent");
    if (pname == "base") {
      parent = -1;
    } else if (local.count(pname)) {
      parent = local.at(pname);
    } else {
      std::vector<std::string> earlier;
      for (const auto& kv : local) earlier.push_back(kv.first);
      const std::string hint = closestMatch(pname, earlier);
      (ec / "parent")
          .fail(e["parent"],
                fmt::format("parent '{}' is not an earlier link of arm '{}'{}", pname, arm.name,
                            hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
    }
  }
  if (parent == -1 && std::count(file_parent.begin(), file_parent.end(), -1) > 0)
    (ec / "parent")
        .fail(e, fmt::format("arm '{}' already has its root link on the base; "
                             "a second arm needs its own face",
                             arm.name));
  // Joint frame in the parent: base -> joint-1 mount; link -> parent's distal joint.
  Transform T;
  if (parent == -1) {
    T = arm.T_base_joint1;
    if (detail::readAttach(f, T))
      (ec / "attach").fail(e, "the root link is placed by base_to_joint1");
  } else {
    T.p = Eigen::Vector3d(file_links[static_cast<std::size_t>(parent)].length, 0, 0);
    detail::readAttach(f, T);
  }
  L.T_parent_joint = T;
  return L;
}

// The arm's links in file order, then stored depth-first (children in file order) in tb.
void readArmLinks(const YAML::Node& ln, const YamlCtx& lc, Arm& arm, ArmLinkContext& ctx,
                  Testbed& tb) {
  if (!ln.IsSequence() || ln.size() == 0) lc.fail(ln, "expected a non-empty list of links");
  std::vector<Link> file_links;
  std::vector<int> file_parent;  // index into file_links, -1 = base
  std::vector<int> depth;        // links from the base, the root link 1
  std::map<std::string, int> local;
  for (std::size_t li = 0; li < ln.size(); ++li) {
    int parent = -1;
    Link L = readArmLink(ln[li], lc[li], li, arm, file_links, file_parent, local, ctx, parent);
    L.arm = static_cast<int>(tb.arms.size());
    depth.push_back(parent < 0 ? 1 : depth[static_cast<std::size_t>(parent)] + 1);
    if (depth.back() > detail::kMaxTreeDepth)
      lc[li].fail(ln[li], fmt::format("link '{}' is {} links from the base; at most {} are "
                                      "supported (MuJoCo's XML parser refuses deeper nesting)",
                                      L.name, depth.back(), detail::kMaxTreeDepth));
    local[L.name] = static_cast<int>(li);
    file_links.push_back(L);
    file_parent.push_back(parent);
  }
  std::vector<std::vector<int>> kids(file_links.size());
  int root_idx = -1;
  for (std::size_t i = 0; i < file_links.size(); ++i) {
    if (file_parent[i] < 0)
      root_idx = static_cast<int>(i);
    else
      kids[static_cast<std::size_t>(file_parent[i])].push_back(static_cast<int>(i));
  }
  std::function<void(int, int)> visit = [&](int i, int parent_global) {
    const int g = static_cast<int>(tb.links.size());
    Link L = file_links[static_cast<std::size_t>(i)];
    L.parent = parent_global;
    tb.links.push_back(L);
    if (parent_global >= 0) tb.links[static_cast<std::size_t>(parent_global)].children.push_back(g);
    arm.links.push_back(g);
    for (int k : kids[static_cast<std::size_t>(i)]) visit(k, g);
  };
  visit(root_idx, -1);
}

// Returns every name taken (reserved, arms, links).
std::set<std::string> readArms(const YAML::Node& root, const YamlCtx& top, const TypeTable& types,
                               Testbed& tb) {
  const YamlCtx ac = top / "arms";
  const YAML::Node arms = root["arms"];
  if (!arms.IsSequence() || arms.size() == 0) ac.fail(arms, "expected a non-empty list of arms");
  std::set<std::string> names(reservedNames().begin(), reservedNames().end());
  ArmLinkContext ctx{types, {}, names};
  for (const auto& t : types) ctx.type_names.push_back(t.first);
  std::map<int, std::string> face_owner;
  for (std::size_t ai = 0; ai < arms.size(); ++ai) {
    const YAML::Node an = arms[ai];
    const YamlCtx c = ac[ai];
    checkMap(an, c, detail::armKeys(), {"name", "face", "links"});
    Arm arm;
    arm.name = readName(an["name"], c / "name");
    if (!names.insert(arm.name).second)
      (c / "name").fail(an["name"], fmt::format("duplicate name '{}'", arm.name));
    const std::string face = readChoice(an["face"], c / "face", kFaceNames);
    arm.face = static_cast<int>(std::find(kFaceNames.begin(), kFaceNames.end(), face) -
                                kFaceNames.begin());
    if (face_owner.count(arm.face))
      (c / "face")
          .fail(an["face"],
                fmt::format("face {} already carries arm '{}'", face, face_owner[arm.face]));
    face_owner[arm.face] = arm.name;
    readJoint1Frame(an, c, root["base"]["faces"], tb.base, arm);
    readArmLinks(an["links"], c / "links", arm, ctx, tb);
    tb.arms.push_back(arm);
  }
  return names;
}

}  // namespace

Testbed parseTestbed(const YAML::Node& root, const std::string& file) {
  const YamlCtx top{file, ""};
  checkMap(root, top, detail::topKeys(), {"base", "arms"});
  Testbed tb;
  tb.source = file;
  tb.name = root["name"] ? readName(root["name"], top / "name") : std::string("testbed");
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
  readBase(root["base"], top / "base", tb.base);
  const TypeTable types = readLinkTypes(root["link_types"], top / "link_types");
  std::set<std::string> names = readArms(root, top, types, tb);
  if (root["vehicles"]) detail::readVehicles(root["vehicles"], top / "vehicles", names, tb);
  tb.contact = detail::readCaptureContact(root["capture_contact"], top / "capture_contact");
  detail::checkToolsOnLeaves(tb);
  validateTestbed(tb);
  return tb;
}

Testbed loadTestbed(const std::string& path) { return parseTestbed(loadYamlFile(path), path); }

void validateTestbed(const Testbed& tb) {
  auto checkInertia = [](const std::string& who, double mass, const Eigen::Matrix3d& I) {
    if (!(mass > 0) || !std::isfinite(mass))
      throw std::invalid_argument(who + ": mass must be positive and finite");
    if ((I - I.transpose()).cwiseAbs().maxCoeff() > detail::kInertiaTol || !I.allFinite())
      throw std::invalid_argument(who + ": inertia must be symmetric and finite");
    const Eigen::Vector3d m = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
    if (!(m.minCoeff() > 0)) throw std::invalid_argument(who + ": inertia not positive definite");
    if (m[0] + m[1] < m[2] - detail::kInertiaTol)
      throw std::invalid_argument(who + ": inertia violates the triangle inequality");
  };
  checkInertia("base", tb.base.mass, tb.base.inertia);
  for (const Vehicle& v : tb.vehicles)
    checkInertia("vehicle " + v.name, v.body.mass, v.body.inertia);
  auto checkName = [](const std::string& what, const std::string& n) {
    const std::string problem = nameProblem(n);
    if (!problem.empty()) throw std::invalid_argument(what + ": " + problem);
  };
  checkName("testbed name", tb.name);
  for (const Arm& a : tb.arms) checkName("arm name", a.name);
  for (const Link& L : tb.links) checkName("link name", L.name);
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
