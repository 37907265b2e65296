#pragma once
/// @file model.hpp
/// @brief The analytic floating-base model compiled from a fssim::Testbed (never from MJCF), and
/// the preallocated workspace every evaluation writes into.
///
/// Conventions (docs/NOTATION.md, "Analytic dynamics model"):
/// - generalized velocity u = [t0; qmdot], N = 6 + n entries; t0 = [omega_0; rdot_0] is the base
///   twist at the base CoM, both parts in I;
/// - bodies are numbered b = 0 (base) and b = i + 1 for link i; body twists t_b = [omega; v] are
///   taken at the body's CoM, in I; wrenches are [n; f] with the moment about the body CoM, in I;
/// - joint motion = q_i + offset_i (q as MuJoCo's qpos, without offset);
/// - armature enters the diagonal of Hm only.
///
/// A Model is immutable after construction. A Workspace is sized once for its model; no
/// evaluation function allocates heap memory.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/testbed.hpp"

namespace fssim::dyn {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat63 = Eigen::Matrix<double, 6, 3>;
/// External wrenches, one column per body (0 = base, i + 1 = link i): [n about CoM; f], in I.
using Wrenches = Eigen::Matrix<double, 6, Eigen::Dynamic>;

/// One link as the algorithms need it (fixed-size types only).
struct LinkModel {
  int parent = -1;         ///< index of the parent link (any earlier link), -1 = base
  bool revolute = true;
  Eigen::Vector3d axis_L = Eigen::Vector3d::UnitZ();  ///< unit joint axis in J_i (= in L_i)
  Eigen::Matrix3d R_pJ = Eigen::Matrix3d::Identity(); ///< joint frame J_i in the parent frame
  Eigen::Vector3d p_pJ = Eigen::Vector3d::Zero();     ///< joint origin in the parent frame
  Eigen::Matrix3d R_pJ_K = Eigen::Matrix3d::Zero();   ///< R_pJ [axis]x (Rodrigues, factored)
  Eigen::Matrix3d R_pJ_K2 = Eigen::Matrix3d::Zero();  ///< R_pJ [axis]x^2
  double offset = 0.0;     ///< joint offset [rad or m]
  double mass = 0.0;       ///< [kg]
  Eigen::Vector3d com_L = Eigen::Vector3d::Zero();    ///< CoM in L_i [m]
  Eigen::Matrix3d inertia_L = Eigen::Matrix3d::Zero();///< about the CoM, in L_i [kg m^2]
  double armature = 0.0;   ///< reflected rotor inertia [kg m^2 or kg]
  double length = 0.0;     ///< distal point (length, 0, 0) in L_i [m]
  std::string name;
};

/// The analytic model of one testbed.
class Model {
 public:
  /// Compiles `tb` (validated with fssim::validateTestbed). `gravity_I` is the gravity
  /// acceleration in I (e.g. gravityFor()).
  Model(const Testbed& tb, const Eigen::Vector3d& gravity_I);

  int n = 0;                ///< number of joints (= links)
  int nv = 6;               ///< 6 + n
  double base_mass = 0.0;
  Eigen::Matrix3d base_inertia_B = Eigen::Matrix3d::Zero();
  double base_com_height = 0.0;  ///< base CoM above the table [m]
  double total_mass = 0.0;
  Eigen::Vector3d gravity_I = Eigen::Vector3d::Zero();
  std::vector<LinkModel> links;

  /// Index of the link called `name`, or -1.
  int linkIndex(const std::string& name) const;
};

/// Gravity in I for a bearing model: zero for Free, (0, 0, -g) otherwise.
Eigen::Vector3d gravityFor(const Testbed& tb, BearingModel bearing);

/// Base pose: x_I = R_IB x_B + p_I_B (p_I_B is the base CoM).
struct BasePose {
  Eigen::Matrix3d R_IB = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_I_B = Eigen::Vector3d::Zero();
};

/// Planar base pose (ideal bearings): position (x, y) on the table, yaw about I z, CoM height z.
BasePose planarPose(double x, double y, double yaw, double z);

/// Planar selection S (6x3): t0 = S [xdot, ydot, yawdot] (omega_0 = yawdot e_z, rdot_0 =
/// (xdot, ydot, 0)). The planar dynamics are the 6-DOF ones restricted by this constant S.
Mat63 planarSelection();

/// Kinematic and dynamic quantities of one body, in I, filled by the evaluation functions.
struct BodyState {
  // Position level (forwardKinematics).
  Eigen::Matrix3d R_IL = Eigen::Matrix3d::Identity();  ///< body frame (B or L_i) in I
  Eigen::Vector3d o_I = Eigen::Vector3d::Zero();  ///< body frame origin (joint point for links)
  Eigen::Vector3d r_I = Eigen::Vector3d::Zero();  ///< CoM
  Eigen::Vector3d l_I = Eigen::Vector3d::Zero();  ///< joint frame J_i origin (links)
  Eigen::Vector3d e_I = Eigen::Vector3d::Zero();  ///< joint axis (links)
  Eigen::Matrix3d I_I = Eigen::Matrix3d::Zero();  ///< inertia about the CoM (R I R^T)
  Vec6 s0 = Vec6::Zero();   ///< joint motion axis as a twist at the base CoM: B_i0^-1 p_i
  // Composite body of the subtree rooted here, about the base CoM r_0 (massMatrix).
  double cm = 0.0;                                   ///< mass
  Eigen::Vector3d ch = Eigen::Vector3d::Zero();      ///< first moment sum m (r - r_0)
  Eigen::Matrix3d cI = Eigen::Matrix3d::Zero();      ///< rotational inertia about r_0
  // Velocity level (twists).
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();       ///< CoM velocity
  Eigen::Vector3d e_dot = Eigen::Vector3d::Zero();   ///< d/dt e_I = omega_parent x e_I
  Eigen::Vector3d l_dot = Eigen::Vector3d::Zero();   ///< velocity of the joint point l_I
  // Acceleration level (accelerations / inverse dynamics).
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();       ///< CoM acceleration
  Vec6 w0 = Vec6::Zero();   ///< subtree wrench sum about r_0 (inverse dynamics)
};

/// Preallocated storage for one model. Sized once; evaluation never resizes it.
struct Workspace {
  explicit Workspace(const Model& m);

  std::vector<BodyState> body;   ///< n + 1 bodies: 0 = base, i + 1 = link i
  Eigen::MatrixXd H;             ///< N x N generalized inertia [[H0, H0m], [H0m^T, Hm]]
  Eigen::MatrixXd C;             ///< N x N convective matrix (coriolisMatrix)
  Eigen::VectorXd qm;            ///< joint positions of the last forwardKinematics
  Eigen::VectorXd u;             ///< generalized velocity of the last twists() call
  Eigen::VectorXd rhs;           ///< scratch N
  Eigen::MatrixXd J, Jdot, X;    ///< scratch 6 x N
  Eigen::LLT<Eigen::MatrixXd> llt;
  BasePose pose;
};

}  // namespace fssim::dyn
