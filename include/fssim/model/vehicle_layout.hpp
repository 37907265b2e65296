#pragma once
/// @file vehicle_layout.hpp
/// @brief Where the testbed's vehicles stand at t = 0, checked against the table and the other
/// bodies on it, in the table plane (projections onto I's x-y plane):
/// - a vehicle's footprint box (its size x, y at its pose (x, y, yaw), Vehicle::pose0) must lie
///   on the table: every corner within |x| <= table x / 2, |y| <= table y / 2;
/// - it must not intersect another vehicle's footprint, the base's footprint (base at the pose
///   given), or an arm link's outline (the link's bar, servo housing and pad disc as drawn in
///   the generated model, body_geometry.hpp, projected onto the plane) at the joints given.
/// Outlines are convex polygons tested by separating axes; touching (a shared edge) is not an
/// intersection.

#include <Eigen/Core>
#include <string>

#include "fssim/model/testbed.hpp"

namespace fssim {

/// The first problem found, vehicle by vehicle in file order.
struct VehicleLayoutProblem {
  int vehicle = -1;  ///< index into Testbed::vehicles; -1: the layout is valid
  std::string what;  ///< e.g. "vehicle 'target' overlaps the base's footprint at t = 0"
  explicit operator bool() const { return vehicle >= 0; }
};

/// The layout's first problem with the base at `base_pose` (x, y [m], yaw [rad] in I) and the
/// joints at `q` (testbed link order, [rad] or [m]); no problem when it has none.
VehicleLayoutProblem vehicleLayoutProblem(const Testbed& tb, const Eigen::Vector3d& base_pose,
                                          const Eigen::VectorXd& q);

}  // namespace fssim
