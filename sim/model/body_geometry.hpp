#pragma once
// Geometry and mass properties of the generated bodies, shared by the model writers (MJCF in
// sim/model/mjcf.cpp, URDF in sim/model/urdf.cpp), so both describe the same bodies from one
// computation: link frames at q = 0, principal axes of the inertia tensors, and the primitive
// shapes drawn for the base, the links and the air pads. Frames and units: docs/NOTATION.md.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"

namespace fssim::detail {

// Visual sizes of a MARSMAN link [m].
inline constexpr double kLinkWidth = 0.07;
inline constexpr double kLinkThickness = 0.05;
inline constexpr double kHousingRadius = 0.045;
inline constexpr double kPadThickness = 0.012;

// Colours of the parts that are not set per testbed (RGBA).
inline constexpr std::array<double, 4> kPadRgba{0.08, 0.08, 0.08, 1.0};
inline constexpr std::array<double, 4> kHousingRgba{0.25, 0.25, 0.27, 1.0};
inline constexpr std::array<double, 4> kTankRgba{0.52, 0.55, 0.60, 1.0};
// Visual sizes of the FSS's structure (basePartShapes) [m, or a fraction of the footprint's
// smaller side or of a pad's radius]: deck plates, corner posts, the compressed-air tank
// (TESTBED_FACTS: "the FSS houses a tank of compressed air"), the pads' ball studs and the arm
// mount plates on the faces.
inline constexpr double kDeckThickness = 0.012;
inline constexpr double kPostRadius = 0.012;
inline constexpr double kTankRadiusFraction = 0.3;
inline constexpr double kStudRadiusFraction = 0.3;
inline constexpr double kMountPlateHalfWidth = 0.05;
inline constexpr double kMountPlateHalfHeight = 0.045;
// The lab around the table (visual only): the granite monolith's half thickness, the gap under
// the table plane that keeps its top face from z-fighting, its top's height above the floor,
// the floor's half size [m], and the granite texture's size [texels].
inline constexpr double kSlabHalfThickness = 0.15;
inline constexpr double kSlabGap = 0.001;
inline constexpr double kTableHeight = 0.8;
inline constexpr double kFloorHalfSize = 8.0;
inline constexpr int kGraniteTexels = 512;
// The top camera's view: the table's half size times this fills half the image height.
inline constexpr double kTopMargin = 1.25;

/// Link frame L_i at q = 0 in its parent's frame (B or L_parent): the joint frame J_i moved by
/// the joint offset (revolute: rotated by `offset` about `axis`; prismatic: translated by
/// `offset` along `axis`). A joint value q then moves L_i from here by q.
Transform linkZeroFrame(const Link& L);

/// Principal axes of a symmetric inertia tensor: I = R diag(d) R^T with R a proper rotation
/// (det R = +1, columns = principal axes). Decomposed in double precision (MuJoCo 2.2's own
/// decomposition of a full tensor is good to only about 1e-7 relative). A tensor without
/// off-diagonal entries is `diagonal`: then R = 1 and d = diag(I) exactly.
struct PrincipalInertia {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  bool diagonal = true;
};
PrincipalInertia principalInertia(const Eigen::Matrix3d& I);

/// A primitive shape fixed in a body frame, centred at `pos` [m]. `half`: a box's half extents;
/// a cylinder's (radius, half length along the body z, 0); a sphere's (radius, 0, 0).
struct Shape {
  enum class Type { Box, Cylinder, Sphere };
  Type type = Type::Box;
  Eigen::Vector3d pos = Eigen::Vector3d::Zero();
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

/// The base's footprint box, centred on the base CoM, in B.
Shape baseBox(const Base& B);

/// One visual part of the FSS's structure, in B: a name suffix (the geom is `<body>_<suffix>`)
/// and what it is made of.
struct BasePart {
  enum class Material { Deck, Post, Tank, Stud, Mount };
  std::string suffix;
  Material material = Material::Deck;
  Shape shape;
};
/// Joint 1 of an arm mounted on the base: its face's yaw [rad] (a multiple of 90 deg) and the
/// joint's position in B [m].
struct ArmMount {
  double yaw = 0.0;
  Eigen::Vector3d joint1 = Eigen::Vector3d::Zero();
};
/// The FSS drawn from the testbed's figures, all inside the footprint box F = footprint (fx, fy,
/// fz) centred on the CoM: a bottom and a top deck (fx x fy x kDeckThickness, at z = -fz/2 and
/// +fz/2 - kDeckThickness), four corner posts between them, the air tank on the CoM's vertical
/// (radius kTankRadiusFraction min(fx, fy), from deck to deck), a ball stud from each pad's top
/// face up to the bottom deck (where the pad lies below it), and for each arm a plate on its
/// face at joint 1's height, reaching out to joint 1 when that lies beyond the face. Visual
/// only: the bodies' mass and inertia are the testbed's.
std::vector<BasePart> basePartShapes(const Base& B, const std::vector<ArmMount>& arms);
/// The arm mounts of a testbed's base (one per arm, from its root link's joint frame).
std::vector<ArmMount> armMounts(const Testbed& tb);
/// A link's bar from its joint to its distal joint (a, 0, 0), in L (only drawn when a > 0).
Shape linkBar(const Link& L);
/// A leaf link's tool (Tool) as boxes in L from its distal point: a probe, one box of the
/// tool's length and 2 radius square (the MJCF draws it as a capsule with the same tip); a
/// gripper, its two fingers either side of L x, finger_gap apart, the link's thickness high.
/// None without a tool.
std::vector<Shape> toolShapes(const Link& L);
/// The servo housing: a cylinder on the link frame's z axis at the joint, in L.
Shape linkHousing();
/// An air pad's disc: radius of the pad, its bottom face centred on the pad's contact point.
Shape padDisc(const AirPad& pad);
/// The contact sphere of the contact bearing model: its lowest point is the contact point.
Shape padContactSphere(const AirPad& pad);

}  // namespace fssim::detail
