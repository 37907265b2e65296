#pragma once
/// @file state_report.hpp
/// @brief The analytic model evaluated at one state, as `fssim dynamics` and the Python module
/// report it: H0, H0m, Hm (docs/NOTATION.md, "Generalized inertia"), the base twist from zero
/// momentum (thesis Eq. 29; 6-DOF and planar), the convective matrix C at the base twist used,
/// the system CoM and momentum, and the report's JSON (conventions written into it).
///
/// The base twist used for C (and the velocities behind the momentum) is, in order: the one
/// given (StateQuery::base_twist), else the planar zero-momentum rate for ideal bearings
/// (t0 = S [xdot, ydot, yawdot]), else the 6-DOF zero-momentum twist.

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fssim/dynamics/model.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim::dyn {

/// Where a state comes from, and the names its values are blamed on in InputError messages.
struct StateQuery {
  Eigen::VectorXd q;     ///< joint positions [rad or m], link order; empty = zeros
  Eigen::VectorXd qdot;  ///< joint rates; empty = zeros
  /// Base pose: x, y, yaw (planar, CoM at the testbed's height) or x, y, z, qw, qx, qy, qz;
  /// empty = (0, 0, 0).
  Eigen::VectorXd base;
  std::optional<BearingModel> bearing;  ///< gravity and planar rule; default: the testbed's
  std::optional<Vec6> base_twist;       ///< t0 = [omega_0; rdot_0] in I; default: see above
  std::string source = "command line";  ///< InputError file
  std::string q_key = "--q", qdot_key = "--qdot", base_key = "--base";
};

/// The evaluated model. Matrices and vectors in I, ordering of docs/NOTATION.md.
struct StateReport {
  std::string testbed;
  BearingModel bearing = BearingModel::Ideal;
  std::vector<std::string> joints;  ///< link names, link order
  Eigen::VectorXd q, qdot;
  BasePose pose;
  bool planar_input = true;  ///< the base pose was given as x, y, yaw
  Eigen::Vector3d gravity_I = Eigen::Vector3d::Zero();
  double total_mass = 0.0;
  Eigen::Vector3d com_I = Eigen::Vector3d::Zero();
  Eigen::MatrixXd H0, H0m, Hm;                            ///< 6x6, 6xn, nxn
  Eigen::MatrixXd C;                                      ///< (6+n)x(6+n) at u = [t0_used; qdot]
  Vec6 t0 = Vec6::Zero();                                 ///< -H0^-1 H0m qdot (zero 6-DOF momentum)
  Eigen::Vector3d planar_rate = Eigen::Vector3d::Zero();  ///< zero planar momentum rates
  Vec6 t0_used = Vec6::Zero();       ///< the base twist C and the momentum are evaluated at
  Vec6 momentum_com = Vec6::Zero();  ///< [L about the system CoM; P] at u = [t0_used; qdot]
};

/// Evaluates the analytic model of `tb` at `query`. Throws InputError (query.source, line 0,
/// the key) for a wrong number of values or a zero base quaternion.
StateReport evaluateState(const Testbed& tb, const StateQuery& query);

/// The report as `fssim dynamics` writes it (JSON object; matrices as lists of rows).
nlohmann::ordered_json stateReportJson(const StateReport& r);

}  // namespace fssim::dyn
