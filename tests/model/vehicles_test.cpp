// Vehicles (Testbed::vehicles): the loader reads them as written, refuses bad ones naming file,
// line and key (unknown keys, off the table, overlapping another vehicle, the base or an arm
// link at t = 0, names that clash with the generated ones), and the generated MJCF gives each
// a floating body on the base's joint structure, standing at its t = 0 pose.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "fssim/model/compiled_model.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/vehicle_layout.hpp"
#include "fssim/model/yaml_util.hpp"
#include "model/bad_testbeds.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

using ::testing::HasSubstr;
constexpr double kDeg = M_PI / 180.0;
constexpr double kExact = 1e-15;
constexpr double kPoseTol = 1e-12;  // model placement vs the file's pose [m, rad]

// The nominal testbed with `vehicles` (YAML text of the list, indented as a top-level key).
std::string withVehicles(const std::string& list) {
  return test::nominalText() + "\nvehicles:\n" + list;
}

const char* kTarget =
    "  - name: target\n"                                      // line +1
    "    mass: 6.0\n"                                         // +2
    "    inertia: [0.1, 0.1, 0.12]\n"                         // +3
    "    footprint: [0.3, 0.2, 0.3]\n"                        // +4
    "    com_height: 0.15\n"                                  // +5
    "    vicon: client\n"                                     // +6
    "    pose: {x: 0.9, y: -0.9, yaw_deg: 30}\n"              // +7
    "    twist: {vx: 0.01, vy: -0.02, yaw_rate_deg_s: 2}\n";  // +8

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

Testbed parse(const std::string& text) { return parseTestbed(YAML::Load(text), "v.yaml"); }

// The InputError of `text`, which must be refused.
InputError refusal(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "accepted:\n" << text;
  return InputError("", 0, "", "");
}

TEST(Vehicles, ReadAsWritten) {
  const Testbed tb = parse(withVehicles(kTarget));
  ASSERT_EQ(tb.vehicles.size(), 1u);
  const Vehicle& v = tb.vehicles[0];
  EXPECT_EQ(v.name, "target");
  EXPECT_EQ(v.vicon, "client");
  EXPECT_DOUBLE_EQ(v.body.mass, 6.0);
  EXPECT_DOUBLE_EQ(v.body.inertia(2, 2), 0.12);
  EXPECT_EQ(v.body.footprint, Eigen::Vector3d(0.3, 0.2, 0.3));
  ASSERT_EQ(v.body.pads.size(), 1u);  // the default pad under the CoM
  EXPECT_DOUBLE_EQ(v.body.pads[0].position.z(), -0.15);
  EXPECT_NEAR(v.pose0.z(), 30 * kDeg, kExact);
  EXPECT_NEAR(v.twist0.z(), 2 * kDeg, kExact);
  EXPECT_DOUBLE_EQ(v.twist0.y(), -0.02);
  EXPECT_NEAR(tb.totalMass(), 12.0 + 4 * 2.88, 1e-12);  // the servicer only
}

struct BadVehicle {
  const char* what;
  std::string from, to;  // edit of kTarget
  int line;              // line of the entry's text it names (1: the entry's first)
  const char* key;
  const char* message;
};

TEST(Vehicles, BadVehiclesNameFileLineAndKey) {
  const int first = lines(test::nominalText()) + 3;  // a blank line, "vehicles:", the entry
  const std::vector<BadVehicle> cases = {
      {"unknown key", "    vicon: client\n", "    vicon: client\n    colour: red\n", 7,
       "vehicles[0].colour", "unknown key"},
      {"off the table", "x: 0.9, y: -0.9", "x: 1.9, y: -0.9", 7, "vehicles[0].pose",
       "off the 4 m x 4 m table"},
      {"on the base", "x: 0.9, y: -0.9", "x: 0.1, y: -0.2", 7, "vehicles[0].pose",
       "overlaps the base's footprint"},
      {"on the arm", "x: 0.9, y: -0.9", "x: 0.9, y: 0.1", 7, "vehicles[0].pose",
       "overlaps link 'B'"},
      {"a base name", "name: target", "name: base_wheel", 1, "vehicles[0].name", "base_"},
      {"a link's name", "name: target", "name: C", 1, "vehicles[0].name", "duplicate name 'C'"},
      {"footprint", "[0.3, 0.2, 0.3]", "[0.3, 0, 0.3]", 4, "vehicles[0].footprint", "positive"},
  };
  for (const BadVehicle& c : cases) {
    const std::string text = withVehicles(test::edit(kTarget, c.from, c.to));
    const InputError e = refusal(text);
    EXPECT_EQ(e.file(), "v.yaml") << c.what;
    EXPECT_EQ(e.line(), first + c.line - 1) << c.what << ": " << e.what();
    EXPECT_EQ(e.key(), c.key) << c.what << ": " << e.what();
    EXPECT_THAT(e.what(), HasSubstr(c.message)) << c.what;
  }
}

TEST(Vehicles, TwoVehiclesMustNotOverlap) {
  const std::string second = test::edit(test::edit(kTarget, "name: target", "name: other"),
                                        "vicon: client", "vicon: other");
  const std::string moved = test::edit(second, "x: 0.9, y: -0.9", "x: 1.0, y: -1.0");
  const InputError e = refusal(withVehicles(std::string(kTarget) + moved));
  EXPECT_EQ(e.key(), "vehicles[1].pose");
  EXPECT_THAT(e.what(), HasSubstr("overlaps vehicle 'target'"));
  // Apart (footprint diagonals 0.36 m): accepted.
  const std::string apart = test::edit(second, "x: 0.9, y: -0.9", "x: 0.9, y: -1.4");
  EXPECT_EQ(parse(withVehicles(std::string(kTarget) + apart)).vehicles.size(), 2u);
  // The same Vicon object twice is refused.
  const std::string same = test::edit(apart, "vicon: other", "vicon: client");
  EXPECT_EQ(refusal(withVehicles(std::string(kTarget) + same)).key(), "vehicles[1].vicon");
}

// Seeded random layouts: the check agrees with a brute-force one (points of one footprint
// inside the other on a grid) for rectangles far from touching.
TEST(Vehicles, LayoutCheckAgreesWithPointSampling) {
  Testbed tb = parse(withVehicles(kTarget));
  tb.vehicles.push_back(tb.vehicles[0]);
  tb.vehicles[1].name = "other";
  std::srand(7);
  auto uni = [](double a, double b) { return a + (b - a) * std::rand() / double(RAND_MAX); };
  auto inside = [](const Vehicle& v, const Eigen::Vector2d& p) {
    const Eigen::Vector2d d = Eigen::Rotation2Dd(-v.pose0.z()) * (p - v.pose0.head<2>());
    return std::abs(d.x()) < v.body.footprint.x() / 2 && std::abs(d.y()) < v.body.footprint.y() / 2;
  };
  int overlaps = 0, missed_by_grid = 0;
  for (int k = 0; k < 200; ++k) {
    tb.vehicles[1].pose0 = Eigen::Vector3d(uni(0.6, 1.2), uni(-1.2, -0.6), uni(-M_PI, M_PI));
    bool sampled = false;
    for (int i = 0; i <= 60 && !sampled; ++i)
      for (int j = 0; j <= 60 && !sampled; ++j) {
        const Eigen::Vector2d p(0.5 + 0.8 * i / 60.0, -1.3 + 0.8 * j / 60.0);
        sampled = inside(tb.vehicles[0], p) && inside(tb.vehicles[1], p);
      }
    const VehicleLayoutProblem p =
        vehicleLayoutProblem(tb, Eigen::Vector3d::Zero(), Eigen::VectorXd::Zero(4));
    const bool found = p && p.what.find("overlaps vehicle") != std::string::npos;
    if (sampled) {
      EXPECT_TRUE(found) << k;  // a grid point in both is a true overlap
    }
    overlaps += found;
    missed_by_grid += found && !sampled;  // overlaps thinner than the 13 mm grid
  }
  EXPECT_LE(missed_by_grid, 20);
  EXPECT_GT(overlaps, 20);
  EXPECT_LT(overlaps, 180);
}

TEST(Vehicles, GeneratedBodyStandsAtItsPoseOnEveryBearingModel) {
  test::MujocoWarningGuard guard;
  const Testbed tb = parse(withVehicles(kTarget));
  for (BearingModel b : {BearingModel::Ideal, BearingModel::Contact, BearingModel::Free}) {
    ModelOptions o;
    o.bearing = b;
    const CompiledModelPtr cm = CompiledModel::build(tb, o);
    const mjModel* m = cm->mj();
    const ModelIndex& ix = cm->index();
    ASSERT_EQ(ix.vehicle_body.size(), 1u);
    EXPECT_EQ(m->nv, (b == BearingModel::Ideal ? 3 : 6) * 2 + 4);
    mjData* d = mj_makeData(m);
    mj_forward(m, d);
    const int body = ix.vehicle_body[0];
    EXPECT_NEAR(d->xpos[3 * body], 0.9, kPoseTol) << toString(b);
    EXPECT_NEAR(d->xpos[3 * body + 1], -0.9, kPoseTol);
    EXPECT_NEAR(d->xpos[3 * body + 2], 0.15, kPoseTol);
    EXPECT_NEAR(std::atan2(d->xmat[9 * body + 3], d->xmat[9 * body]), 30 * kDeg, kPoseTol);
    EXPECT_DOUBLE_EQ(m->body_mass[body], 6.0);
    EXPECT_EQ(m->body_parentid[body], 0);  // floats on its own
    EXPECT_GE(ix.vehicle_marker_site[0], 0);
    mj_deleteData(d);
  }
}

}  // namespace
}  // namespace fssim
