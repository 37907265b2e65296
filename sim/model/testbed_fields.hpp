#pragma once
// Readers of the testbed file's per-body fields (inertia, colour, pads, a link's physical and
// joint fields, `attach`), and the key tables of the testbed format. Private to fssim_model:
// the loader (testbed_loader.cpp) uses them, docs/TESTBED_FORMAT.md is checked against the
// tables (tests/model/testbed_format_doc_test.cpp).

#include <yaml-cpp/yaml.h>

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "fssim/model/testbed.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim {
/// The keys a `servo:` map accepts, in table order (defined in servo_params.cpp).
std::vector<std::string> servoParamKeys();
}  // namespace fssim

namespace fssim::detail {

inline constexpr double kDeg = M_PI / 180.0;
// Symmetry and triangle-inequality slack for inertias read from files [kg m^2].
inline constexpr double kInertiaTol = 1e-12;
// Links from the base to the deepest leaf. MuJoCo 2.2's XML parser (tinyxml2) refuses elements
// nested 100 deep; the generated MJCF nests mujoco > worldbody > base > link 1 > ... > link d >
// joint, i.e. d + 4 levels.
inline constexpr int kMaxTreeDepth = 95;

// Key tables of the testbed format (one place: the loader checks against them, the format
// reference is tested against them).
const std::vector<std::string>& topKeys();
const std::vector<std::string>& baseKeys();
const std::vector<std::string>& faceKeys();
const std::vector<std::string>& padKeys();
const std::vector<std::string>& armKeys();
const std::vector<std::string>& baseToJoint1Keys();
const std::vector<std::string>& linkFieldKeys();  ///< a link type's keys; a link may override
const std::vector<std::string>& linkEntryKeys();  ///< linkFieldKeys + name, type, parent
const std::vector<std::string>& jointKeys();
const std::vector<std::string>& attachKeys();
const std::vector<std::string>& vehicleKeys();
const std::vector<std::string>& vehiclePoseKeys();
const std::vector<std::string>& vehicleTwistKeys();

// Where a node is, for objects that keep their source for later messages.
SourceRef sourceOf(const YAML::Node& n, const YamlCtx& ctx);

// Inertia as [Ixx, Iyy, Izz] (principal), [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] or a 3x3 list of rows;
// symmetric positive definite, principal moments obey the triangle inequality.
Eigen::Matrix3d readInertia(const YAML::Node& n, const YamlCtx& ctx);
std::array<double, 4> readRgba(const YAML::Node& n, const YamlCtx& ctx);
AirPad readPad(const YAML::Node& n, const YamlCtx& ctx, const AirPad& fallback);

// The fields a floating body shares with the base: mass, inertia, footprint, com_height, pads
// (default: one under the CoM, radius min(footprint x, y) / 4), marker, rgba.
void readBodyFields(const YAML::Node& bn, const YamlCtx& bc, Base& B);

// `vehicles:` (vehicle_loader.cpp): each vehicle's fields, its name taken in `names` with the
// joint names its body gets; off-table and overlapping vehicles at the testbed's zero
// configuration refused (vehicle_layout.hpp).
void readVehicles(const YAML::Node& n, const YamlCtx& ctx, std::set<std::string>& names,
                  Testbed& tb);

// Capture interfaces (capture_loader.cpp): a link's `tool` (layered as the other link fields),
// a vehicle's `fixture` (its mount on or inside `hull`'s footprint box), `capture_contact`;
// every tool on a leaf link (else an InputError at the tool's entry).
const std::vector<std::string>& toolKeys();
const std::vector<std::string>& fixtureKeys();
const std::vector<std::string>& captureContactKeys();
struct Layered;
Tool readTool(const Layered& f);
Fixture readFixture(const YAML::Node& n, const YamlCtx& c, const Base& hull);
ContactParams readCaptureContact(const YAML::Node& n, const YamlCtx& c);
void checkToolsOnLeaves(const Testbed& tb);

// A link's fields come from its own entry first, then from its catalogue type.
struct Layered {
  YAML::Node own, type;
  YamlCtx own_ctx, type_ctx;

  bool has(const std::string& k) const;
  std::pair<YAML::Node, YamlCtx> get(const std::string& k) const;
  // Map-valued field: sub-key looked up in the link entry's map, then the type's map.
  bool hasSub(const std::string& k, const std::string& s) const;
  std::pair<YAML::Node, YamlCtx> getSub(const std::string& k, const std::string& s) const;
};

// Physical, joint, pad, colour and servo fields of one link (name, parent, frames: the loader).
Link readLink(const Layered& f);

// `attach: {xyz: [..], rpy_deg: [..]}`: the joint frame in the parent's frame. False if absent.
bool readAttach(const Layered& f, Transform& T);

}  // namespace fssim::detail
