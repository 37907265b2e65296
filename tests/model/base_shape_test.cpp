// The FSS drawn from the testbed's figures (issue 31, item 1): for every shipped testbed, the
// base's visual geoms are its decks, posts, air tank, pad studs and arm mounts, inside the
// footprint box (a mount reaches out to its arm's joint 1, a stud down to its pad), none of them
// collides, and the bodies' mass properties stay the testbed's.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <string>

#include "dynamics/dyn_test_util.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "model/body_geometry.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

constexpr double kGeomTol = 1e-9;  // written vs computed positions and sizes [m]

// Axis-aligned half extents in B of a geom of the base (boxes and z cylinders only).
Eigen::Vector3d halfExtents(const mjModel* m, int g) {
  const double* s = m->geom_size + 3 * g;
  if (m->geom_type[g] == mjGEOM_BOX) return {s[0], s[1], s[2]};
  return {s[0], s[0], s[1]};
}

TEST(BaseShape, TheFssIsBuiltFromItsFootprintPadsAndArmMounts) {
  test::MujocoWarningGuard guard;
  for (const std::string& n : test::shippedTestbeds()) {
    SCOPED_TRACE(n);
    const Testbed tb = loadTestbed(test::testbedPath(n));
    const MjModelPtr mp = buildMujocoModel(tb, ModelOptions{});
    const mjModel* m = mp.get();
    const int base = mj_name2id(m, mjOBJ_BODY, "base");
    ASSERT_GE(base, 0);
    const Eigen::Vector3d foot = tb.base.footprint / 2;
    // Decks at the footprint's bottom and top, the tank on the CoM's vertical.
    const int top = mj_name2id(m, mjOBJ_GEOM, "base_deck_top");
    const int bottom = mj_name2id(m, mjOBJ_GEOM, "base_deck_bottom");
    const int tank = mj_name2id(m, mjOBJ_GEOM, "base_tank");
    ASSERT_GE(top, 0);
    ASSERT_GE(bottom, 0);
    ASSERT_GE(tank, 0);
    EXPECT_NEAR(m->geom_pos[3 * top + 2] + m->geom_size[3 * top + 2], foot.z(), kGeomTol);
    EXPECT_NEAR(m->geom_pos[3 * bottom + 2] - m->geom_size[3 * bottom + 2], -foot.z(), kGeomTol);
    EXPECT_NEAR(m->geom_size[3 * top], foot.x(), kGeomTol);
    EXPECT_NEAR(m->geom_size[3 * top + 1], foot.y(), kGeomTol);
    EXPECT_EQ(m->geom_type[tank], mjGEOM_CYLINDER);
    EXPECT_NEAR(Eigen::Vector2d(m->geom_pos[3 * tank], m->geom_pos[3 * tank + 1]).norm(), 0.0,
                kGeomTol);
    int studs = 0, mounts = 0;
    for (int g = m->body_geomadr[base]; g < m->body_geomadr[base] + m->body_geomnum[base]; ++g) {
      const std::string name = mj_id2name(m, mjOBJ_GEOM, g);
      SCOPED_TRACE(name);
      EXPECT_EQ(m->geom_contype[g], 0);
      EXPECT_EQ(m->geom_conaffinity[g], 0);
      if (name.find("_disc") != std::string::npos) continue;  // the pads themselves
      const Eigen::Vector3d c(m->geom_pos + 3 * g);
      const Eigen::Vector3d lo = c - halfExtents(m, g), hi = c + halfExtents(m, g);
      if (name.find("_stud") != std::string::npos) {
        ++studs;  // from its pad's top face up to the bottom deck
        EXPECT_NEAR(hi.z(), -foot.z(), kGeomTol);
        EXPECT_LT(lo.z(), -foot.z());
        continue;
      }
      if (name.find("base_mount") == 0) {
        ++mounts;  // starts on a face at joint 1's height
        const Eigen::Vector3d j1 = tb.arms[static_cast<std::size_t>(mounts - 1)].T_base_joint1.p;
        EXPECT_NEAR(c.z(), j1.z(), kGeomTol);
        const bool on_face = std::abs(std::abs(lo.x()) - foot.x()) < kGeomTol ||
                             std::abs(std::abs(hi.x()) - foot.x()) < kGeomTol ||
                             std::abs(std::abs(lo.y()) - foot.y()) < kGeomTol ||
                             std::abs(std::abs(hi.y()) - foot.y()) < kGeomTol;
        EXPECT_TRUE(on_face);
        continue;
      }
      EXPECT_TRUE((lo.array() >= -foot.array() - kGeomTol).all() &&
                  (hi.array() <= foot.array() + kGeomTol).all())
          << "outside the footprint box";
    }
    int pads_below = 0;
    for (const AirPad& p : tb.base.pads)
      pads_below += p.position.z() + detail::kPadThickness < -foot.z() ? 1 : 0;
    EXPECT_EQ(studs, pads_below);
    EXPECT_EQ(mounts, static_cast<int>(tb.arms.size()));
    // Visual only: the base's mass is the testbed's (its wheel's rotor aside, base_actuators).
    if (!tb.base.actuators.wheel.fitted) {
      EXPECT_DOUBLE_EQ(m->body_mass[base], tb.base.mass);
    }
  }
}

}  // namespace
}  // namespace fssim
