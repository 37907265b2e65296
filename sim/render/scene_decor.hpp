#pragma once
// Geoms the renderer adds to MuJoCo's abstract scene besides the model's own (renderer.hpp):
// plumes of firing thrusters, markers on pads off the table, the ghost of a second base pose.
#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/render/palette.hpp"

namespace fssim::render_detail {

// Plume length per newton of thrust [m/N]: the standard 0.15 N valve gives a 0.24 m plume.
inline constexpr double kPlumeMetersPerNewton = 1.6;
// Colours shared by the drawing and the legend (fssim/render/palette.hpp: the one table).
inline constexpr const float* kBaseTrailRgba = palette::kBaseTrail.data();
inline constexpr const float* kEeTrailRgba = palette::kEeTrail.data();
inline constexpr const float* kGhostRgba = palette::kGhost.data();
inline constexpr const float* kPlumeSheathRgba = palette::kPlumeSheath.data();
inline constexpr const float* kPlumeCoreRgba = palette::kPlumeCore.data();
inline constexpr const float* kPadOffRgba = palette::kPadOff.data();
inline constexpr const float* kRuleRgba = palette::kRule.data();
// Thrust below this is not drawn [N].
inline constexpr double kPlumeMinThrust = 1e-6;
// Plume radius at the nozzle and its growth per metre of length [m, m/m]; the core's radius
// (of the sheath's) and half length (of the plume's length) [fractions].
inline constexpr double kPlumeRadius0 = 0.012;
inline constexpr double kPlumeSpread = 0.18;
inline constexpr double kPlumeCoreWidth = 0.45;
inline constexpr double kPlumeCoreLength = 0.3;
// Ball over a joint where the limit rule acted: radius, height above the joint anchor [m].
inline constexpr double kRuleMarkRadius = 0.045;
inline constexpr double kRuleMarkLift = 0.09;

// What the decor follows in the model, found once.
struct DecorTargets {
  int base_body = -1;
  std::vector<int> base_geoms;              // primitive geoms of the base body (the ghost)
  std::vector<int> thruster_sites;          // testbed order
  std::vector<Eigen::Vector3d> thrust_dir;  // unit force direction on the base, in B
  std::vector<int> pad_sites;               // base and link pads
  std::vector<int> link_joints;             // testbed link order
  Eigen::Vector2d table_half = Eigen::Vector2d::Zero();  // [m]; zero: no table (free space)

  explicit DecorTargets(const CompiledModel& cm);
};

// Next free scene geom, or nullptr when the scene is full (then the decor is cut short).
inline mjvGeom* nextGeom(mjvScene& scn) {
  return scn.ngeom >= scn.maxgeom ? nullptr : scn.geoms + scn.ngeom;
}

// A plume per thruster whose thrust (testbed order, [N]) is above kPlumeMinThrust: a bright
// core inside a translucent sheath, both ellipsoids along the exhaust (-direction in I) from
// the nozzle, of length kPlumeMetersPerNewton * thrust. Kinematics must be current in `d`.
void addPlumes(const DecorTargets& t, const mjData* d, std::span<const double> thrust,
               mjvScene& scn);

// A red ring at every pad whose centre is off the table (|x| or |y| beyond the half size);
// returns how many are off.
int addPadsOffTable(const DecorTargets& t, const mjData* d, mjvScene& scn);

// A bright ball kRuleMarkLift above the joint of every link whose `marks` entry is nonzero
// (the firmware's joint-limit rule just refused a command or stopped the link there).
void addRuleMarks(const DecorTargets& t, const mjData* d, std::span<const std::uint8_t> marks,
                  mjvScene& scn);

// Guides on the table (none in free space), along its far (+y) edge: an axes glyph of I (x red,
// y green, z blue arrows, labelled) at x = 0.2 m, and beside it a 0.5 m scale bar with 0.1 m
// ticks and the label "0.5 m" beyond it.
void addGuides(const DecorTargets& t, mjvScene& scn);

// The base body's primitive geoms at pose (p_I_B, q_IB) instead of the base's own pose.
void addGhost(const DecorTargets& t, const mjModel* m, const Eigen::Vector3d& p_I_B,
              const Eigen::Quaterniond& q_IB, mjvScene& scn);

}  // namespace fssim::render_detail
