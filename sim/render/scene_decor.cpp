#include "render/scene_decor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fssim::render_detail {

namespace {

constexpr float kScaleRgba[4] = {0.95f, 0.95f, 0.92f, 1.0f};
constexpr float kAxisRgba[3][4] = {
    {0.90f, 0.15f, 0.15f, 1.0f}, {0.15f, 0.80f, 0.20f, 1.0f}, {0.20f, 0.40f, 0.95f, 1.0f}};
// Scale bar: length, half width, half height, tick spacing, inset from the table edge [m].
constexpr double kScaleLength = 0.5;
constexpr double kScaleHalfWidth = 0.008;
constexpr double kScaleHalfHeight = 0.002;
constexpr double kScaleTick = 0.1;
constexpr double kGuideInset = 0.18;
constexpr double kScaleLabelLift = 0.06;  // the label's offset along +y from the bar [m]
// The axes glyph's x [m]: right of the time label (which takes the top left up to about x = 0
// in the top view at 320x240), and with the scale bar left of the legend's corner.
constexpr double kGuideX = 0.2;
// Axes glyph: arrow length and shaft radius [m].
constexpr double kAxisLength = 0.3;
constexpr double kAxisRadius = 0.012;
// Marker ring of a pad off the table: radius and half height [m].
constexpr double kPadMarkRadius = 0.06;
constexpr double kPadMarkHalfHeight = 0.004;

using RowMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

// A rotation whose z axis is `z` (unit).
RowMat3 frameWithZ(const Eigen::Vector3d& z) {
  const Eigen::Vector3d a = std::abs(z.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d x = a.cross(z).normalized();
  RowMat3 R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

void push(mjvScene& scn, int type, const double size[3], const Eigen::Vector3d& pos,
          const RowMat3& R, const float rgba[4], float emission) {
  mjvGeom* g = nextGeom(scn);
  if (!g) return;
  mjtNum sz[3] = {size[0], size[1], size[2]};
  mjv_initGeom(g, type, sz, pos.data(), R.data(), rgba);
  g->category = mjCAT_DECOR;
  g->emission = emission;
  g->segid = scn.ngeom;
  ++scn.ngeom;
}

// Text at `pos` (MuJoCo draws a scene geom's label at its position): an invisible speck.
void addLabel(mjvScene& scn, const Eigen::Vector3d& pos, const char* text) {
  constexpr float kClear[4] = {0, 0, 0, 0};
  const double size[3] = {0.001, 0.001, 0.001};
  const int before = scn.ngeom;
  push(scn, mjGEOM_SPHERE, size, pos, RowMat3::Identity(), kClear, 0.0f);
  if (scn.ngeom > before)
    std::snprintf(scn.geoms[before].label, sizeof(scn.geoms[before].label), "%s", text);
}

Eigen::Matrix3d bodyRotation(const mjData* d, int body) {
  return Eigen::Map<const RowMat3>(d->xmat + 9 * body);
}

}  // namespace

DecorTargets::DecorTargets(const CompiledModel& cm) {
  const mjModel* m = cm.mj();
  base_body = cm.index().base_body;
  for (int g = 0; g < m->ngeom; ++g) {
    const int type = m->geom_type[g];
    if (m->geom_bodyid[g] == base_body && base_body >= 0 && type != mjGEOM_MESH &&
        type != mjGEOM_PLANE && type != mjGEOM_HFIELD && m->geom_group[g] < 3)
      base_geoms.push_back(g);
  }
  thruster_sites = cm.index().thruster_site;
  for (const auto& th : cm.testbed().base.actuators.thrusters.units)
    thrust_dir.push_back(th.direction.normalized());
  pad_sites = cm.index().base_pad_site;
  for (int s : cm.index().link_pad_site) pad_sites.push_back(s);
  link_joints = cm.index().link_joint;
  if (mj_name2id(m, mjOBJ_GEOM, "table") >= 0) table_half = cm.testbed().table_size / 2;
}

void addPlumes(const DecorTargets& t, const mjData* d, std::span<const double> thrust,
               mjvScene& scn) {
  if (t.base_body < 0) return;
  const Eigen::Matrix3d R_IB = bodyRotation(d, t.base_body);
  const std::size_t n = std::min(thrust.size(), t.thruster_sites.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!(thrust[k] > kPlumeMinThrust)) continue;
    const double len = kPlumeMetersPerNewton * thrust[k];
    const Eigen::Vector3d e = -(R_IB * t.thrust_dir[k]);  // exhaust direction in I
    const Eigen::Vector3d nozzle(d->site_xpos + 3 * t.thruster_sites[k]);
    const RowMat3 R = frameWithZ(e);
    const double r = kPlumeRadius0 + kPlumeSpread * len;
    const double sheath[3] = {r, r, 0.5 * len};
    push(scn, mjGEOM_ELLIPSOID, sheath, nozzle + 0.5 * len * e, R, kPlumeSheathRgba, 0.6f);
    const double core[3] = {kPlumeCoreWidth * r, kPlumeCoreWidth * r, kPlumeCoreLength * len};
    push(scn, mjGEOM_ELLIPSOID, core, nozzle + kPlumeCoreLength * len * e, R, kPlumeCoreRgba,
         1.0f);
  }
}

int addPadsOffTable(const DecorTargets& t, const mjData* d, mjvScene& scn) {
  if (!(t.table_half.x() > 0)) return 0;
  int off = 0;
  for (int s : t.pad_sites) {
    const Eigen::Vector3d p(d->site_xpos + 3 * s);
    if (std::abs(p.x()) <= t.table_half.x() && std::abs(p.y()) <= t.table_half.y()) continue;
    ++off;
    const double size[3] = {kPadMarkRadius, kPadMarkHalfHeight, 0};
    push(scn, mjGEOM_CYLINDER, size, p, RowMat3::Identity(), kPadOffRgba, 0.8f);
  }
  return off;
}

void addRuleMarks(const DecorTargets& t, const mjData* d, std::span<const std::uint8_t> marks,
                  mjvScene& scn) {
  const std::size_t n = std::min(marks.size(), t.link_joints.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!marks[k] || t.link_joints[k] < 0) continue;
    const Eigen::Vector3d p(d->xanchor + 3 * t.link_joints[k]);
    const double size[3] = {kRuleMarkRadius, kRuleMarkRadius, kRuleMarkRadius};
    push(scn, mjGEOM_SPHERE, size, p + Eigen::Vector3d(0, 0, kRuleMarkLift), RowMat3::Identity(),
         kRuleRgba, 0.9f);
  }
}

void addGuides(const DecorTargets& t, mjvScene& scn) {
  if (!(t.table_half.x() > 0)) return;
  // Along the table's far (+y) edge, clear of the time overlay in the top view and in sight
  // of the oblique camera; between the time label and the legend.
  const Eigen::Vector2d c(kGuideX, t.table_half.y() - kGuideInset);
  // Scale bar from x0 along +x, beside the axes glyph.
  const double x0 = c.x() + kAxisLength + kGuideInset, z = kScaleHalfHeight;
  const double bar[3] = {0.5 * kScaleLength, kScaleHalfWidth, kScaleHalfHeight};
  push(scn, mjGEOM_BOX, bar, Eigen::Vector3d(x0 + 0.5 * kScaleLength, c.y(), z),
       RowMat3::Identity(), kScaleRgba, 0.5f);
  for (double x = 0; x <= kScaleLength + 1e-9; x += kScaleTick) {
    const double tick[3] = {kScaleHalfWidth, 3 * kScaleHalfWidth, kScaleHalfHeight};
    push(scn, mjGEOM_BOX, tick, Eigen::Vector3d(x0 + x, c.y(), z), RowMat3::Identity(),
         kScaleRgba, 0.5f);
  }
  // Its label beyond its far side, from its left end (not past its right end: in sight of the
  // oblique camera's right edge).
  addLabel(scn, Eigen::Vector3d(x0, c.y() + kScaleLabelLift, 0.02), "0.5 m");
  // Axes of I: arrows along x, y, z from the corner point.
  const Eigen::Vector3d o(c.x(), c.y(), 0.0);
  const char* names[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d dir = Eigen::Vector3d::Unit(k);
    const double size[3] = {kAxisRadius, kAxisRadius, kAxisLength};
    push(scn, mjGEOM_ARROW, size, o, frameWithZ(dir), kAxisRgba[k], 0.4f);
    addLabel(scn, o + (kAxisLength + 0.05) * dir, names[k]);
  }
}

void addGhost(const DecorTargets& t, const mjModel* m, const Eigen::Vector3d& p_I_B,
              const Eigen::Quaterniond& q_IB, mjvScene& scn) {
  const Eigen::Matrix3d R_IB = q_IB.normalized().toRotationMatrix();
  for (int gid : t.base_geoms) {
    const Eigen::Vector3d p_B(m->geom_pos + 3 * gid);
    const mjtNum* qg = m->geom_quat + 4 * gid;
    const Eigen::Matrix3d R_BG = Eigen::Quaterniond(qg[0], qg[1], qg[2], qg[3]).toRotationMatrix();
    const RowMat3 R_IG = R_IB * R_BG;
    const double size[3] = {m->geom_size[3 * gid], m->geom_size[3 * gid + 1],
                            m->geom_size[3 * gid + 2]};
    push(scn, m->geom_type[gid], size, p_I_B + R_IB * p_B, R_IG, kGhostRgba, 0.0f);
  }
}

}  // namespace fssim::render_detail
