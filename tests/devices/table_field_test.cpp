// The table height field (table_map.hpp) and the air tube of the disturbance model: the file
// format and its refusals, the gradient against finite differences, the pads' static loads, the
// table tilt as the degree-1 field (equal wrenches to round-off on every shipped testbed), the
// tube's spring-damper force.
#include "fssim/devices/table_map.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <random>

#include "fssim/devices/device_config.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::devices {
namespace {

// Wrenches of the order of m g 1e-4 ~ 1e-2 N: equal to round-off means within 1e-15 N of them.
constexpr double kRoundOff = 1e-15;

TableField parseText(const std::string& text, const std::string& file = "map.yaml") {
  return parseTableMap(YAML::Load(text), YamlCtx{file, ""});
}

// Seeded random field of every term up to `degree`, coefficients up to `amp` [m].
TableField randomField(std::mt19937_64& rng, int degree, double amp) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TableField f;
  f.origin = Eigen::Vector2d(u(rng), u(rng));
  f.scale = 2.0;
  for (int d = 1; d <= degree; ++d)
    for (int i = d; i >= 0; --i) f.terms.push_back({i, d - i, amp * u(rng)});
  return f;
}

TEST(TableMap, ReadsTheDocumentedFormatAndWritesItBack) {
  const TableField f = parseText(R"(
format: fssim-table-map
version: 1
origin: [0.5, -0.25]
scale: 2.0
terms: {x1y0: -40.0, x2y0: 15.0, x1y1: 3.5, x0y2: 15.0}
)");
  ASSERT_EQ(f.terms.size(), 4u);
  EXPECT_EQ(f.degree(), 2);
  EXPECT_TRUE(f.any());
  EXPECT_DOUBLE_EQ(f.terms[0].c, -40e-6);
  // z at (x0 + L, y0): u = 1, v = 0 -> c10 + c20.
  EXPECT_NEAR(f.height(2.5, -0.25), (-40.0 + 15.0) * 1e-6, 1e-18);
  const TableField g = parseText(formatTableMap(f, {"a header"}));
  ASSERT_EQ(g.terms.size(), f.terms.size());
  EXPECT_EQ(g.origin, f.origin);
  EXPECT_EQ(g.scale, f.scale);
  for (const TableTerm& t : f.terms) {
    bool seen = false;
    for (const TableTerm& s : g.terms)
      if (s.i == t.i && s.j == t.j) {
        seen = true;
        EXPECT_NEAR(s.c, t.c, 1e-15 * std::abs(t.c)) << t.i << "," << t.j;
      }
    EXPECT_TRUE(seen);
  }
}

TEST(TableMap, RefusesBadInputNamingFileLineAndKey) {
  const char* head = "format: fssim-table-map\nversion: 1\n";
  const struct {
    std::string text, key;
    int line;
  } bad[] = {
      {std::string(head) + "terms: {x1y0: 1, y2: 3}\n", "terms.y2", 3},
      {std::string(head) + "terms: {x7y0: 1}\n", "terms.x7y0", 3},
      {std::string(head) + "terms:\n  x1y0: abc\n", "terms.x1y0", 4},
      {std::string(head) + "terms: {x1y0: 1e9}\n", "terms.x1y0", 3},
      {std::string(head) + "scale: -1\nterms: {}\n", "scale", 3},
      {std::string(head) + "origin: [1]\nterms: {}\n", "origin", 3},
      {std::string(head) + "terms: {}\nslope: 3\n", "slope", 4},
      {"format: fssim-table-map\nversion: 2\nterms: {}\n", "version", 2},
      {"format: other\nversion: 1\nterms: {}\n", "format", 1},
      {"format: fssim-table-map\nversion: 1\n", "", 1},  // "missing required key 'terms'"
  };
  for (const auto& b : bad) {
    try {
      parseText(b.text, "granite.yaml");
      ADD_FAILURE() << "accepted:\n" << b.text;
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "granite.yaml") << b.text;
      EXPECT_EQ(e.key(), b.key) << e.what();
      if (b.line > 0) {
        EXPECT_EQ(e.line(), b.line) << e.what();
      }
    }
  }
}

TEST(TableMap, TheScenarioNamesTheFileRelativeToItselfAndAMissingOneIsRefused) {
  test::TempDir dir("table_map");
  {
    std::ofstream o(dir.path() / "granite.yaml");
    o << "format: fssim-table-map\nversion: 1\nterms: {x2y0: 5}\n";
  }
  const std::string scen = (dir.path() / "s.yaml").string();
  const DeviceConfig c =
      parseDeviceConfig(YAML::Load("table_map: granite.yaml"), YamlCtx{scen, "devices"});
  EXPECT_TRUE(c.hasDisturbances());
  EXPECT_EQ(c.table.degree(), 2);
  try {
    parseDeviceConfig(YAML::Load("\ntable_map: nowhere.yaml"), YamlCtx{scen, "devices"});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), scen);
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.key(), "devices.table_map");
  }
  EXPECT_THROW(parseDeviceConfig(YAML::Load("tube: {stiffness: 1}"), YamlCtx{scen, "devices"}),
               InputError);  // no anchor
  EXPECT_THROW(parseDeviceConfig(YAML::Load("stiffness: 1"), YamlCtx{scen, "devices"}),
               InputError);  // a tube key out of place
}

TEST(TableMap, GradientIsTheHeightsDerivative) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (int k = 0; k < 20; ++k) {
    const TableField f = randomField(rng, kMaxTableDegree, 50e-6);
    const double x = u(rng), y = u(rng), h = 1e-4;
    const Eigen::Vector2d g = f.gradient(x, y);
    const double gx = (f.height(x + h, y) - f.height(x - h, y)) / (2 * h);
    const double gy = (f.height(x, y + h) - f.height(x, y - h)) / (2 * h);
    EXPECT_NEAR(g.x(), gx, 1e-11);
    EXPECT_NEAR(g.y(), gy, 1e-11);
  }
}

std::vector<BodyKinematics> randomState(std::mt19937_64& rng, const DisturbanceModel& dm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<BodyKinematics> s(static_cast<std::size_t>(dm.numBodies()));
  for (int b = 0; b < dm.numBodies(); ++b) {
    BodyKinematics& k = s[b];
    k.R_IB = Eigen::AngleAxisd(M_PI * u(rng), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    k.p_I = Eigen::Vector3d(1.5 * u(rng), 1.5 * u(rng), 0.2);
    k.p_I_com = k.p_I + k.R_IB * dm.body(b).com_B;
    k.v_I_com = Eigen::Vector3d(0.1 * u(rng), 0.1 * u(rng), 0.0);
    k.omega_I = Eigen::Vector3d(0.0, 0.0, 0.3 * u(rng));
  }
  return s;
}

TEST(TableField, PadLoadsCarryTheWeightAndCentreOnTheCoMOnEveryShippedTestbed) {
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "models")) {
    if (e.path().extension() != ".yaml") continue;
    const Testbed tb = loadTestbed(e.path().string());
    const DisturbanceModel dm(tb, DeviceConfig{});
    for (int b = 0; b < dm.numBodies(); ++b) {
      const auto& body = dm.body(b);
      double m = 0.0;
      Eigen::Vector2d c = Eigen::Vector2d::Zero();
      for (const auto& p : body.pads) {
        m += p.load;
        c += p.load * p.p_B.head<2>();
        EXPECT_GT(p.load, 0.0) << e.path() << " " << body.name;
      }
      EXPECT_NEAR(m, body.mass, 1e-12) << e.path() << " " << body.name;
      EXPECT_LT((c / m - body.com_B.head<2>()).norm(), 1e-12) << e.path() << " " << body.name;
    }
  }
}

TEST(TableField, TiltIsTheDegreeOneFieldToRoundOffOnEveryShippedTestbed) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ang(1e-6, 2e-4), dir(-M_PI, M_PI);
  for (const auto& e : std::filesystem::directory_iterator(test::sourceDir() / "models")) {
    if (e.path().extension() != ".yaml") continue;
    const Testbed tb = loadTestbed(e.path().string());
    for (int k = 0; k < 5; ++k) {
      DeviceConfig tilt, plane;
      tilt.tilt.angle = ang(rng);
      tilt.tilt.direction = dir(rng);
      plane.table = tiltPlane(tilt.tilt.angle, tilt.tilt.direction);
      const DisturbanceModel a(tb, tilt), b(tb, plane);
      const auto s = randomState(rng, a);
      std::vector<Wrench> wa(s.size()), wb(s.size());
      a.wrenches(s, wa);
      b.wrenches(s, wb);
      for (std::size_t i = 0; i < s.size(); ++i)
        EXPECT_LT((wa[i] - wb[i]).cwiseAbs().maxCoeff(), kRoundOff)
            << e.path() << " body " << i << ": " << wa[i].transpose() << " vs "
            << wb[i].transpose();
      EXPECT_GT(wa[0].segment<2>(3).norm(), 1e-5);  // the tilt pushes
    }
  }
}

TEST(TableField, ABowlPullsEachPadTowardItsCentreByItsLoad) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  DeviceConfig cfg;
  const double a = 20e-6;  // z = a r^2 [1/m]
  cfg.table.terms = {{2, 0, a}, {0, 2, a}};
  const DisturbanceModel dm(tb, cfg);
  std::mt19937_64 rng(3);
  const auto s = randomState(rng, dm);
  std::vector<Wrench> w(s.size());
  dm.wrenches(s, w);
  for (int b = 0; b < dm.numBodies(); ++b) {
    // Sum over the pads: -g 2 a sum m_k p_k = -m g 2 a p_com (loads centred on the CoM).
    const Eigen::Vector2d expect = -dm.body(b).mass * tb.gravity * 2 * a * s[b].p_I_com.head<2>();
    EXPECT_LT((w[b].segment<2>(3) - expect).norm(), 1e-15) << b << ": " << w[b].transpose() << " / " << expect.transpose();
  }
}

TEST(Tube, SpringDamperAtTheAttachPoint) {
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  DeviceConfig cfg;
  cfg.tube = {0.3, 0.7, Eigen::Vector2d(1.0, -2.0), Eigen::Vector2d(-0.16, 0.05)};
  const DisturbanceModel dm(tb, cfg);
  EXPECT_TRUE(dm.stateDependent());
  std::mt19937_64 rng(5);
  const auto s = randomState(rng, dm);
  std::vector<Wrench> w(s.size());
  dm.wrenches(s, w);
  const Eigen::Vector3d r = s[0].R_IB * Eigen::Vector3d(-0.16, 0.05, 0.0);
  const Eigen::Vector3d p = s[0].p_I_com + r, v = s[0].v_I_com + s[0].omega_I.cross(r);
  Eigen::Vector3d f = -0.3 * (p - Eigen::Vector3d(1.0, -2.0, p.z())) - 0.7 * v;
  f.z() = 0.0;
  EXPECT_LT((w[0].tail<3>() - f).norm(), 1e-15);
  EXPECT_LT((w[0].head<3>() - r.cross(f)).norm(), 1e-15);
  for (std::size_t b = 1; b < s.size(); ++b) EXPECT_EQ(w[b].norm(), 0.0);
}

}  // namespace
}  // namespace fssim::devices
