// The capture interfaces of the testbed file: a link's `tool`, a vehicle's `fixture` and the
// top-level `capture_contact` (docs/TESTBED_FORMAT.md, "tool", "fixture", "capture_contact").
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "testbed_fields.hpp"

namespace fssim {

double ContactParams::dampratio() const {
  if (restitution <= 0.0) return 1.0;
  const double l = std::log(restitution);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

bool Testbed::hasCaptureGeometry() const {
  for (const Link& L : links)
    if (L.tool.fitted()) return true;
  for (const Vehicle& v : vehicles)
    if (v.fixture.fitted()) return true;
  return false;
}

std::vector<int> Testbed::toolLinks() const {
  std::vector<int> out;
  for (std::size_t i = 0; i < links.size(); ++i)
    if (links[i].tool.fitted()) out.push_back(static_cast<int>(i));
  return out;
}

namespace detail {

// Slack of the fixture's mount against the hull box [m].
constexpr double kMountTol = 1e-3;

const std::vector<std::string>& toolKeys() {
  static const std::vector<std::string> k = {"kind", "length", "radius", "finger_gap",
                                             "closing_time"};
  return k;
}
const std::vector<std::string>& fixtureKeys() {
  static const std::vector<std::string> k = {"kind",     "mount",  "yaw_deg",
                                             "standoff", "radius", "height"};
  return k;
}
const std::vector<std::string>& captureContactKeys() {
  static const std::vector<std::string> k = {"timeconst", "restitution", "solimp", "friction"};
  return k;
}

Tool readTool(const Layered& f) {
  Tool t;
  if (!f.has("tool")) return t;
  if (f.own["tool"]) checkMap(f.own["tool"], f.own_ctx / "tool", toolKeys(), {});
  if (f.type && f.type["tool"]) checkMap(f.type["tool"], f.type_ctx / "tool", toolKeys());
  auto [tn, tc] = f.get("tool");
  t.source = sourceOf(tn, tc);
  if (!f.hasSub("tool", "kind")) tc.fail(tn, "missing required key 'kind' (probe, gripper)");
  {
    auto [n, c] = f.getSub("tool", "kind");
    t.kind = readChoice(n, c, {"probe", "gripper"}) == "probe" ? Tool::Kind::Probe
                                                                : Tool::Kind::Gripper;
  }
  const bool gripper = t.kind == Tool::Kind::Gripper;
  if (gripper) {
    t.finger_gap = 0.04;
    t.closing_time = 0.2;
  }
  const auto num = [&](const char* key, double& out, bool zero_ok) {
    if (!f.hasSub("tool", key)) return;
    auto [n, c] = f.getSub("tool", key);
    out = zero_ok ? readNonNegative(n, c) : readPositive(n, c);
  };
  num("length", t.length, false);
  num("radius", t.radius, false);
  for (const char* k : {"finger_gap", "closing_time"}) {
    if (!gripper && f.hasSub("tool", k)) {
      auto [n, c] = f.getSub("tool", k);
      c.fail(n, fmt::format("{} applies to a gripper only", k));
    }
  }
  num("finger_gap", t.finger_gap, false);
  num("closing_time", t.closing_time, true);
  return t;
}

Fixture readFixture(const YAML::Node& n, const YamlCtx& c, const Base& hull) {
  checkMap(n, c, fixtureKeys(), {"kind", "mount"});
  Fixture x;
  x.source = sourceOf(n, c);
  x.kind = readChoice(n["kind"], c / "kind", {"handle", "drogue"}) == "handle"
               ? Fixture::Kind::Handle
               : Fixture::Kind::Drogue;
  x.mount = readVector3(n["mount"], c / "mount");
  if (n["yaw_deg"]) x.yaw = readDouble(n["yaw_deg"], c / "yaw_deg") * kDeg;
  if (n["standoff"]) x.standoff = readNonNegative(n["standoff"], c / "standoff");
  if (n["radius"]) x.radius = readPositive(n["radius"], c / "radius");
  if (n["height"]) x.height = readPositive(n["height"], c / "height");
  // The mount is on or inside the hull (the footprint box, centred on the CoM).
  const Eigen::Vector3d half = hull.footprint / 2;
  for (int k = 0; k < 3; ++k)
    if (std::abs(x.mount[k]) > half[k] + kMountTol)
      (c / "mount")
          .fail(n["mount"],
                fmt::format("the fixture's mount ({:.4g}, {:.4g}, {:.4g}) m is outside its "
                            "vehicle's hull (footprint box half sizes {:.4g}, {:.4g}, {:.4g} m "
                            "about the CoM)",
                            x.mount.x(), x.mount.y(), x.mount.z(), half.x(), half.y(), half.z()));
  x.T_V_C.R = Eigen::AngleAxisd(x.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  x.T_V_C.p = x.mount + x.standoff * x.T_V_C.R.col(0);
  return x;
}

ContactParams readCaptureContact(const YAML::Node& n, const YamlCtx& c) {
  ContactParams p;
  if (!n) return p;
  checkMap(n, c, captureContactKeys());
  if (n["timeconst"]) p.timeconst = readPositive(n["timeconst"], c / "timeconst");
  if (n["restitution"]) {
    p.restitution = readNonNegative(n["restitution"], c / "restitution");
    if (!(p.restitution < 1.0)) (c / "restitution").fail(n["restitution"], "must be below 1");
  }
  for (const char* k : {"solimp", "friction"}) {
    if (!n[k]) continue;
    const Eigen::VectorXd v = readVector(n[k], c / k, 3);
    if (!(v.minCoeff() >= 0)) (c / k).fail(n[k], "entries must not be negative");
    auto& out = std::string(k) == "solimp" ? p.solimp : p.friction;
    for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = v[i];
  }
  if (!(p.solimp[0] < 1.0 && p.solimp[1] < 1.0 && p.solimp[0] <= p.solimp[1]))
    (c / "solimp").fail(n["solimp"], "needs dmin <= dmax < 1 (MuJoCo's solimp)");
  return p;
}

void checkToolsOnLeaves(const Testbed& tb) {
  for (const Link& L : tb.links)
    if (L.tool.fitted() && !L.isLeaf())
      throw InputError(tb.source, L.tool.source.line, L.tool.source.key,
                       fmt::format("link '{}' carries a tool but is not a leaf (it has {} child "
                                   "link(s)); a tool goes on an arm's tip",
                                   L.name, L.children.size()));
}

}  // namespace detail
}  // namespace fssim
