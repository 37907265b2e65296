#include "model/capture_mjcf.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>

#include "model/body_geometry.hpp"
#include "model/xml_text.hpp"

namespace fssim::detail {

namespace {

// Funnel of a drogue: capsules from near the apex to the mouth, and the apex's inner radius
// as a fraction of the mouth's.
constexpr int kDrogueStaves = 6;
constexpr double kDrogueApexFraction = 0.25;

std::string capsule(const std::string& name, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    double r, const std::string& attrs, const std::string& rgba_text) {
  return fmt::format("<geom name=\"{}\" type=\"capsule\" fromto=\"{} {}\" size=\"{}\" "
                     "rgba=\"{}\" {}/>",
                     name, vec(a), vec(b), num(r), rgba_text, attrs);
}

}  // namespace

std::string captureContactAttrs(const ContactParams& c, bool servicer) {
  // solref (timeconst / zeta, zeta): MuJoCo's stiffness 1 / (d solref0 zeta)^2 is then
  // 1 / (d timeconst)^2 whatever the restitution (testbed.hpp, ContactParams).
  const double zeta = c.dampratio();
  return fmt::format(
      "contype=\"{}\" conaffinity=\"{}\" condim=\"3\" solref=\"{} {}\" solimp=\"{} {} {}\" "
      "friction=\"{} {} {}\"",
      servicer ? 2 : 4, servicer ? 4 : 2, num(c.timeconst / zeta), num(zeta), num(c.solimp[0]),
      num(c.solimp[1]), num(c.solimp[2]), num(c.friction[0]), num(c.friction[1]),
      num(c.friction[2]));
}

Eigen::Vector3d toolPoint(const Link& L) {
  const double reach = L.tool.kind == Tool::Kind::Gripper ? L.tool.length / 2 : L.tool.length;
  return {L.length + reach, 0.0, 0.0};
}

std::vector<std::string> toolLines(const Link& L, const ContactParams& c) {
  std::vector<std::string> out;
  const Tool& t = L.tool;
  if (!t.fitted()) return out;
  const std::string name = xmlEscape(L.name);
  const std::string attrs = captureContactAttrs(c, true);
  const Eigen::Vector3d a(L.length, 0, 0);
  if (t.kind == Tool::Kind::Probe) {
    // A capsule whose round end is the tip.
    const double r = std::min(t.radius, t.length / 2);
    out.push_back(capsule(name + "_tool", a, a + Eigen::Vector3d(t.length - r, 0, 0), r, attrs,
                          "0.85 0.65 0.2 1"));
  } else {
    // Two rigid fingers either side of L's x axis, the jaws open by finger_gap.
    const std::vector<Shape> fingers = toolShapes(L);
    for (std::size_t k = 0; k < fingers.size(); ++k)
      out.push_back(fmt::format("<geom name=\"{}_tool{}\" type=\"box\" size=\"{}\" pos=\"{}\" "
                                "rgba=\"0.85 0.65 0.2 1\" {}/>",
                                name, k == 0 ? "_right" : "_left", vec(fingers[k].half),
                                vec(fingers[k].pos), attrs));
  }
  out.push_back(fmt::format("<site name=\"{}_tool\" pos=\"{}\" size=\"0.006\" "
                            "rgba=\"1 0.5 0 1\"/>",
                            name, vec(toolPoint(L))));
  return out;
}

std::vector<std::string> fixtureLines(const Vehicle& v, const ContactParams& c) {
  std::vector<std::string> out;
  const Fixture& f = v.fixture;
  if (!f.fitted()) return out;
  const std::string name = xmlEscape(v.name);
  const std::string attrs = captureContactAttrs(c, false);
  const std::string col = "0.9 0.9 0.3 1";
  const Eigen::Matrix3d& R = f.T_V_C.R;
  const Eigen::Vector3d& p = f.T_V_C.p;
  const Eigen::Vector3d x = R.col(0), y = R.col(1), z = R.col(2);
  if (f.kind == Fixture::Kind::Handle) {
    // A stand-off from the mount to just behind the bar, and the vertical bar at C.
    if (f.standoff > 2 * f.radius)
      out.push_back(capsule(name + "_fixture_standoff", f.mount, p - 2 * f.radius * x,
                            f.radius / 2, attrs, col));
    out.push_back(capsule(name + "_fixture", p - f.height / 2 * z, p + f.height / 2 * z, f.radius,
                          attrs, col));
  } else {
    // Staves of a funnel from the apex (C) out to the mouth at C + height x_C.
    const double stave = f.radius * 0.1;
    for (int k = 0; k < kDrogueStaves; ++k) {
      const double phi = 2 * M_PI * k / kDrogueStaves;
      const Eigen::Vector3d ring = std::cos(phi) * y + std::sin(phi) * z;
      out.push_back(capsule(fmt::format("{}_fixture{}", name, k),
                            p + kDrogueApexFraction * f.radius * ring,
                            p + f.height * x + f.radius * ring, stave, attrs, col));
    }
    if (f.standoff > 0)
      out.push_back(capsule(name + "_fixture_standoff", f.mount, p - stave * x, stave, attrs, col));
  }
  const Eigen::Quaterniond q(R);
  out.push_back(fmt::format("<site name=\"{}_capture\" pos=\"{}\" quat=\"{} {} {} {}\" "
                            "size=\"0.006\" rgba=\"0.2 0.9 0.9 1\"/>",
                            name, vec(p), num(q.w()), num(q.x()), num(q.y()), num(q.z())));
  return out;
}

std::string weldName(const Link& tool_link, const Vehicle& v) {
  return "capture_" + tool_link.name + "_" + v.name;
}

std::vector<std::string> weldLines(const Testbed& tb) {
  std::vector<std::string> out;
  for (int i : tb.toolLinks())
    for (const Vehicle& v : tb.vehicles)
      if (v.fixture.fitted())
        out.push_back(fmt::format(
            "<weld name=\"{}\" body1=\"{}\" body2=\"{}\" anchor=\"{}\" "
            "relpose=\"0 0 0 1 0 0 0\" active=\"false\" solref=\"{} 1\" "
            "solimp=\"{} {} 0.001\"/>",
            xmlEscape(weldName(tb.links[static_cast<std::size_t>(i)], v)),
            xmlEscape(tb.links[static_cast<std::size_t>(i)].name), xmlEscape(v.name),
            vec(v.fixture.T_V_C.p), num(kWeldTimeconst), num(kWeldImpedance),
            num(kWeldImpedance)));
  if (out.empty()) return out;
  out.insert(out.begin(), "<equality>");
  out.push_back("</equality>");
  return out;
}

}  // namespace fssim::detail
