#include "model/base_actuators_mjcf.hpp"

#include <fmt/format.h>

#include <cmath>

#include "model/xml_text.hpp"

namespace fssim::detail {

namespace {
// Visual half thickness of the wheel's disc [m]; its radius follows from inertia = m r^2 / 2.
constexpr double kWheelHalfThickness = 0.01;
}  // namespace

std::vector<std::string> thrusterSiteLines(const Base& B) {
  std::vector<std::string> out;
  for (const Thruster& t : B.actuators.thrusters.units)
    out.push_back(
        fmt::format("<site name=\"{}{}\" pos=\"{}\" size=\"0.008\" "
                    "rgba=\"0.95 0.55 0.1 1\" group=\"2\"/>",
                    kThrusterPrefix, xmlEscape(t.name), vec(t.position)));
  return out;
}

WheelBodyLines wheelBodyLines(const Base& B) {
  WheelBodyLines w;
  const ReactionWheel& rw = B.actuators.wheel;
  if (!rw.fitted) return w;
  w.body = fmt::format("<body name=\"{}\" pos=\"0 0 0\">", kWheelName);
  w.inner.push_back(fmt::format("<joint name=\"{}\" type=\"hinge\" axis=\"0 0 1\"/>", kWheelName));
  w.inner.push_back(fmt::format("<inertial pos=\"0 0 0\" mass=\"{}\" diaginertia=\"{} {} {}\"/>",
                                num(rw.mass), num(rw.transverse_inertia),
                                num(rw.transverse_inertia), num(rw.inertia)));
  const double r = std::sqrt(2.0 * rw.inertia / rw.mass);
  w.inner.push_back(
      fmt::format("<geom name=\"{}_disc\" type=\"cylinder\" size=\"{} {}\" "
                  "material=\"housing\" contype=\"0\" conaffinity=\"0\" "
                  "group=\"1\"/>",
                  kWheelName, num(r), num(kWheelHalfThickness)));
  w.end = "</body>";
  return w;
}

std::vector<std::string> baseActuatorMotorLines(const Base& B) {
  std::vector<std::string> out;
  const ThrusterSet& ts = B.actuators.thrusters;
  for (const Thruster& t : ts.units)
    out.push_back(
        fmt::format("<motor name=\"{0}{1}\" site=\"{0}{1}\" gear=\"{2} 0 0 0\" "
                    "ctrlrange=\"0 {3}\"/>",
                    kThrusterPrefix, xmlEscape(t.name), vec(t.direction), num(ts.force)));
  const ReactionWheel& rw = B.actuators.wheel;
  if (rw.fitted)
    out.push_back(
        fmt::format("<motor name=\"{0}\" joint=\"{0}\" gear=\"1\" ctrlrange=\"{1} {2}\"/>",
                    kWheelName, num(-rw.torque_limit), num(rw.torque_limit)));
  return out;
}

}  // namespace fssim::detail
