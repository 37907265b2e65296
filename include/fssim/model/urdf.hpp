#pragma once
/// @file urdf.hpp
/// @brief URDF export of a testbed, for SPART (urdf2robot), Pinocchio, ROS and MuJoCo's own
/// URDF loader. The mapping, the base conventions and how each consumer reads the file are in
/// docs/URDF.md.
///
/// What the file holds (SI units, radians):
/// - links: `base` (frame B, origin at the base CoM), then one link per fssim link, named after
///   it, in the testbed's depth-first order; link frames are fssim's L_i (docs/NOTATION.md).
///   Every link has its mass, its CoM and its full inertia tensor about the CoM (a tensor with
///   off-diagonal entries is written in its principal axes: the inertial origin's rpy rotates
///   the diagonal tensor, as the MJCF writer does), its visuals (base box, link bar, servo
///   housing, air-pad discs; the same shapes as the MJCF model) and one collision per visual;
/// - joints: one per link, named after the link (revolute or prismatic), whose origin is the link
///   frame at q = 0 in the parent frame: the joint offset is folded into the origin, so the URDF
///   joint value is fssim's q (MuJoCo's qpos) and the limits are fssim's [lower, upper]; effort is
///   the torque limit, velocity the servo driver's velocity-loop limit [rad/s];
/// - the base joint, by UrdfBase (below);
/// - a `<mujoco><compiler .../></mujoco>` element (ignored by every other reader) that makes
///   MuJoCo's URDF loader keep the visuals, the static bodies and the written inertials.
/// Not representable in URDF and left out: rotor inertia (MJCF armature, written as a comment
/// on each joint), air-pad contacts with the table, sensors, sites and actuators.

#include <string>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim {

/// How the base is attached. "world" is a link without mass at the table frame I.
enum class UrdfBase {
  Root,      ///< `base` is the URDF's root link, no base joint: the form SPART's urdf2robot and
             ///< Pinocchio's buildModel(urdf, JointModelFreeFlyer()) expect (and ROS, with the
             ///< base pose as a TF); MuJoCo's loader welds a root link to its world
  Fixed,     ///< `world` -> `base` fixed joint `base_fixed` at (0, 0, com_height)
  Floating,  ///< `world` -> `base` floating joint `base_free` at (0, 0, com_height): a free joint
             ///< in MuJoCo (qpos = absolute pose of B), a free flyer in Pinocchio
  Planar,    ///< `world` -> `base` planar joint `base_planar` at (0, 0, com_height), normal z:
             ///< MuJoCo's slide `base_planar_TX`, slide `base_planar_TY`, hinge `base_planar_RZ`
             ///< (x, y, yaw of the ideal bearings), Pinocchio's JointModelPlanar
};

/// Choices for one exported URDF.
struct UrdfOptions {
  UrdfBase base = UrdfBase::Root;
};

/// The URDF text for `tb`. Deterministic: the same testbed and options give the same bytes.
/// Names are XML-escaped. Throws std::invalid_argument if a link is called `base` or `world`.
std::string generateUrdf(const Testbed& tb, const UrdfOptions& opt);

/// Parses "root" | "fixed" | "floating" | "planar"; throws std::invalid_argument otherwise.
UrdfBase parseUrdfBase(const std::string& s);
const char* toString(UrdfBase b);

/// Compiles URDF text in memory with MuJoCo's own URDF loader (mj_loadXML reads a document
/// whose root element is `robot` as URDF). Throws std::runtime_error with MuJoCo's message on
/// failure or on any compiler warning.
MjModelPtr compileUrdf(const std::string& urdf);

}  // namespace fssim
