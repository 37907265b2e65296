#pragma once
/// @file testbed.hpp
/// @brief The immutable testbed description: floating base, link catalogue resolved per link,
/// arms mounted on the base's faces (branching allowed). Compiled once from YAML by
/// fssim::loadTestbed(); everything downstream (MJCF generator, analytic model, devices) reads
/// it and never changes it. Conventions: docs/NOTATION.md. SI units, radians inside.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "fssim/model/base_actuators.hpp"
#include "fssim/model/servo_params.hpp"

namespace fssim {

/// How the table carries the system (see docs/NOTATION.md, "Bearing models").
enum class BearingModel {
  Ideal,    ///< base on slide x, slide y, hinge z; no contacts: exact planar 3-DOF dynamics
  Contact,  ///< base on a free joint; every air pad is a frictionless contact on the table
  Free,     ///< base on a free joint, no table, no gravity: 6-DOF free-floating (space) case
};

/// MuJoCo's integrators (mjtIntegrator), as fssim names them in files: "Euler", "RK4",
/// "implicit".
enum class Integrator { Euler, RK4, Implicit };
const char* toString(Integrator i);
/// The integrator called `name`; throws std::invalid_argument listing the names otherwise.
Integrator parseIntegrator(const std::string& name);

/// Joint kind between a link and its parent.
enum class JointType { Revolute, Prismatic };

/// Rigid transform: x_parent = R * x_child + p.
struct Transform {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
};

/// Where something was given in the testbed file, for messages about it after loading
/// (line 0 and an empty key for testbeds built in code).
struct SourceRef {
  int line = 0;     ///< 1-based line in Testbed::source
  std::string key;  ///< key path, e.g. "arms[0].links[2].pad"
};

/// An air pad (porous carbon puck): a disc of radius `radius` whose bottom touches the table.
struct AirPad {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< pad centre in the body frame [m]
  double radius = 0.025;                               ///< [m]
  SourceRef source;  ///< the pad's entry in the file (or its link's entry, for a default pad)
};

/// One mounting face of the base. Face frame F: origin at the base CoM, z up, x along the
/// face's outward normal (+x: yaw 0, +y: 90 deg, -x: 180 deg, -y: -90 deg).
struct Face {
  std::string name;      ///< "+x", "-x", "+y" or "-y"
  double yaw = 0.0;      ///< rotation of F about base z [rad]
  Eigen::Vector3d mount  ///< default joint-1 position in F [m] (x out of the face, z height)
      = Eigen::Vector3d::Zero();
  double mount_theta = 0.0;  ///< default joint-1 rotation about z in F [rad]
};

/// The floating base (FSS). Base frame B: origin at the base CoM, axes along the footprint box.
struct Base {
  double mass = 0.0;                                    ///< [kg]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();    ///< about the CoM, in B [kg m^2]
  Eigen::Vector3d footprint = Eigen::Vector3d::Zero();  ///< box size x, y, z [m] (visual)
  double com_height = 0.0;                              ///< CoM above the table [m]
  std::array<Face, 4> faces;                            ///< +x, -x, +y, -y, in that order
  std::vector<AirPad> pads;                             ///< in B
  Eigen::Vector3d marker = Eigen::Vector3d::Zero();     ///< VICON marker site in B [m]
  std::array<double, 4> rgba{0.75, 0.75, 0.78, 1.0};
  /// Optional thrusters and reaction wheel; mass and inertia above include the wheel's rotor.
  BaseActuators actuators;
};

/// A capture tool at a leaf link's distal point (docs/TESTBED_FORMAT.md, "tool"). Tool frame T:
/// origin at the capture point (the tip), axes those of L (x = the approach direction, out of
/// the link). Its geometry reaches from the distal point (a, 0, 0) to the tip (a + length, 0,
/// 0) in L and collides with the vehicles' hulls and fixtures (Testbed::contact).
struct Tool {
  enum class Kind { None, Probe, Gripper };
  Kind kind = Kind::None;
  double length = 0.06;  ///< distal point to tip along L x [m]
  double radius = 0.008;  ///< probe radius; a finger's half thickness [m]
  /// Gripper: open distance between the two fingers' inner faces [m] (about L y) and the time
  /// the jaws take to close once the latch is commanded [s]; the jaws' motion itself is not
  /// simulated (rigid fingers, no joints), only its duration. Probe: 0.
  double finger_gap = 0.0, closing_time = 0.0;
  SourceRef source;  ///< the link's `tool` entry
  bool fitted() const { return kind != Kind::None; }
};

/// A capture fixture on a vehicle (docs/TESTBED_FORMAT.md, "fixture"). Capture frame C: origin
/// at the capture point, x_C = the outward capture axis (the tool approaches along -x_C), z_C =
/// the vehicle's z. A handle is a vertical bar at the capture point on a stand-off from the
/// mount; a drogue a funnel opening along x_C whose apex is the capture point.
struct Fixture {
  enum class Kind { None, Handle, Drogue };
  Kind kind = Kind::None;
  Eigen::Vector3d mount = Eigen::Vector3d::Zero();  ///< where it is fixed on the hull, in V [m]
  double yaw = 0.0;        ///< direction of x_C about V z [rad]
  double standoff = 0.05;  ///< mount to capture point along x_C [m]
  double radius = 0.01;    ///< handle bar radius; drogue mouth radius [m]
  double height = 0.08;    ///< handle bar length (about z_C); drogue depth along x_C [m]
  Transform T_V_C;         ///< the capture frame in V (from mount, yaw, standoff)
  SourceRef source;        ///< the vehicle's `fixture` entry
  bool fitted() const { return kind != Kind::None; }
};

/// Contact parameters of the capture geometry (tools, fixtures, vehicle hulls, arm links),
/// MuJoCo's soft contact (docs/TESTBED_FORMAT.md, "capture_contact"). Stiffness and damping are
/// MuJoCo's solref = (timeconst / zeta, zeta) with zeta from the restitution e of a linear
/// spring-damper, zeta = -ln e / sqrt(pi^2 + ln^2 e) (e = 0: zeta = 1, critical damping).
struct ContactParams {
  double timeconst = 0.02;   ///< [s]; MuJoCo's default solref[0]
  double restitution = 0.0;  ///< normal restitution in [0, 1)
  std::array<double, 3> solimp{0.9, 0.95, 0.001};      ///< MuJoCo's default solimp
  std::array<double, 3> friction{0.5, 0.005, 0.0001};  ///< sliding, torsional, rolling
  double dampratio() const;
};

/// One link of an arm, catalogue type resolved and per-link overrides applied.
/// Link frame L: origin on the joint axis at the joint, x toward the distal joint when the joint
/// is at zero, z = joint axis for the planar MARSMAN (`axis` in general).
struct Link {
  std::string name;  ///< unique over the testbed; also the MuJoCo body/joint/actuator name
  std::string type;  ///< catalogue entry it came from
  int arm = -1;      ///< index into Testbed::arms
  int parent = -1;   ///< index into Testbed::links, or -1 for the base
  std::vector<int> children;

  JointType joint = JointType::Revolute;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit joint axis in L
  double offset = 0.0;  ///< joint offset [rad or m]: joint motion = q + offset
  double lower = 0.0;   ///< mechanical travel [rad or m], in q (without offset)
  double upper = 0.0;
  Transform T_parent_joint;  ///< joint frame in the parent's frame (B or parent L), before motion

  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< CoM in L [m]
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the CoM, in L [kg m^2]
  double length = 0.0;        ///< joint-to-joint length a (DH) [m]; distal point at (a, 0, 0) in L
  double armature = 0.0;      ///< reflected rotor inertia: N^2 J_rotor [kg m^2] (revolute, the
                              ///< default), or a mass [kg] (prismatic, default 0)
  double torque_limit = 0.0;  ///< output torque bound on the MuJoCo actuator [N m]
  AirPad pad;                 ///< in L
  std::array<double, 4> rgba{0.2, 0.4, 0.8, 1.0};
  ServoParams servo;  ///< driver/servo settings for the device emulation
  Tool tool;          ///< capture tool (leaf links only), none by default

  bool isLeaf() const { return children.empty(); }
};

/// Another floating vehicle on the table (a target, passive: no actuators). Vehicle frame V:
/// origin at the vehicle's CoM, axes along its footprint box. It floats on its own air pads
/// under the testbed's bearing model, as the base does (docs/TESTBED_FORMAT.md, "vehicles").
/// `body` holds its mass, inertia (about its CoM, in V), footprint, CoM height, pads (in V),
/// VICON marker site and colour; its faces and actuators are unused (none fitted).
struct Vehicle {
  std::string name;   ///< MuJoCo body name (joints `<name>_x/_y/_yaw` or `<name>_free`)
  std::string vicon;  ///< its Vicon object name (default: `name`)
  Base body;
  /// Pose of V in I at t = 0: x, y [m] of the CoM, yaw [rad] about I z.
  Eigen::Vector3d pose0 = Eigen::Vector3d::Zero();
  /// Twist at t = 0: vx, vy [m/s] of the CoM in I, yaw rate [rad/s] about I z.
  Eigen::Vector3d twist0 = Eigen::Vector3d::Zero();
  Fixture fixture;   ///< capture fixture, none by default
  SourceRef source;  ///< the vehicle's entry in the file
};

/// An arm: a tree of links whose root is mounted on one face of the base.
struct Arm {
  std::string name;
  int face = 0;             ///< index into Base::faces
  Transform T_base_joint1;  ///< joint-1 frame of the root link in B
  std::vector<int> links;   ///< indices into Testbed::links, depth-first
};

/// The whole testbed. Links are stored depth-first, arm by arm, children in file order, so a
/// parent always precedes its children and link i is MuJoCo body i+2 (world 0, base 1) and the
/// i-th joint after the base's.
struct Testbed {
  std::string name;
  std::string source;                          ///< file it was read from
  BearingModel bearing = BearingModel::Ideal;  ///< default bearing model of the file
  double gravity = 9.80665;                    ///< [m/s^2]
  Eigen::Vector2d table_size{4.0, 4.0};        ///< granite monolith x, y [m]
  double timestep = 0.001;                     ///< default physics step [s]
  Base base;
  std::vector<Link> links;
  std::vector<Arm> arms;
  /// Other floating vehicles (targets), in file order; MuJoCo bodies after the base's subtree.
  std::vector<Vehicle> vehicles;
  ContactParams contact;  ///< of the capture geometry (used when a tool or fixture is fitted)

  /// True when a link carries a tool or a vehicle a fixture: the model then has contacts
  /// between tools, fixtures, vehicle hulls and arm links (and its weld constraints).
  bool hasCaptureGeometry() const;
  /// Links with a tool, in link order.
  std::vector<int> toolLinks() const;

  int numJoints() const { return static_cast<int>(links.size()); }
  /// Index of the link called `name`, or -1.
  int linkIndex(const std::string& name) const;
  /// Total mass of base and links [kg] (the servicer: vehicles not counted).
  double totalMass() const;
};

const char* toString(BearingModel m);

}  // namespace fssim
