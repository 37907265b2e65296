// The testbed file's `vehicles:` list (docs/TESTBED_FORMAT.md, "vehicles[i]").
#include <fmt/format.h>

#include "fssim/model/vehicle_layout.hpp"
#include "testbed_fields.hpp"

namespace fssim::detail {

namespace {

// The joint names a vehicle's body gets in the generated model (mjcf.hpp).
std::vector<std::string> generatedNames(const std::string& v) {
  return {v, v + "_x", v + "_y", v + "_yaw", v + "_free"};
}

// A planar triple {x, y, angle}: keys[0], keys[1] as written, keys[2] in degrees (to radians);
// absent keys 0, an absent map all 0.
Eigen::Vector3d readPlanar(const YAML::Node& n, const YamlCtx& c,
                           const std::vector<std::string>& keys) {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  if (!n) return out;
  checkMap(n, c, keys);
  for (int k = 0; k < 3; ++k)
    out[k] = readDoubleOr(n, keys[static_cast<std::size_t>(k)], c, 0.0) * (k == 2 ? kDeg : 1.0);
  return out;
}

Vehicle readVehicle(const YAML::Node& e, const YamlCtx& c, std::set<std::string>& names,
                    std::set<std::string>& vicon_names) {
  checkMap(e, c, vehicleKeys(), {"name", "mass", "inertia", "footprint", "com_height"});
  Vehicle v;
  v.name = readName(e["name"], c / "name");
  if (v.name.rfind("base_", 0) == 0)
    (c / "name")
        .fail(e["name"], fmt::format("'{}': names starting with base_ are the base's "
                                     "generated names",
                                     v.name));
  for (const std::string& n : generatedNames(v.name))
    if (!names.insert(n).second)
      (c / "name")
          .fail(e["name"], n == v.name ? fmt::format("duplicate name '{}'", n)
                                       : fmt::format("vehicle '{}' gets a joint '{}', which is "
                                                     "already a name of the testbed",
                                                     v.name, n));
  v.vicon = e["vicon"] ? readName(e["vicon"], c / "vicon") : v.name;
  if (!vicon_names.insert(v.vicon).second)
    (c / "vicon")
        .fail(e["vicon"] ? e["vicon"] : e,
              fmt::format("Vicon object name '{}' is already another vehicle's", v.vicon));
  readBodyFields(e, c, v.body);
  v.pose0 = readPlanar(e["pose"], c / "pose", vehiclePoseKeys());
  v.twist0 = readPlanar(e["twist"], c / "twist", vehicleTwistKeys());
  if (e["fixture"]) v.fixture = readFixture(e["fixture"], c / "fixture", v.body);
  v.source = sourceOf(e, c);
  return v;
}

}  // namespace

void readVehicles(const YAML::Node& n, const YamlCtx& ctx, std::set<std::string>& names,
                  Testbed& tb) {
  if (!n.IsSequence()) ctx.fail(n, "expected a list of vehicles");
  std::set<std::string> vicon_names;
  for (std::size_t i = 0; i < n.size(); ++i)
    tb.vehicles.push_back(readVehicle(n[i], ctx[i], names, vicon_names));
  // At the testbed's own zero configuration: base at the origin, joints at zero.
  const VehicleLayoutProblem p =
      vehicleLayoutProblem(tb, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(tb.numJoints()));
  if (p) {
    const auto k = static_cast<std::size_t>(p.vehicle);
    const YAML::Node e = n[k];
    (e["pose"] ? ctx[k] / "pose" : ctx[k]).fail(e["pose"] ? e["pose"] : e, p.what);
  }
}

}  // namespace fssim::detail
