#pragma once
// Internals of the reactionless planner shared by its source files (not a public header): the
// geometric path search in the reaction null space (planner_path.cpp) and small helpers.

#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

#include "fssim/reactionless/planner.hpp"

namespace fssim::reactionless::detail {

constexpr double kDeg = M_PI / 180.0;

inline double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

/// The geometric path found by the search: joint knots and end-effector poses [x, y, theta].
struct Path {
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::Vector3d> ee;
};

/// What the path search needs to know about one planning request.
struct Search {
  const dyn::Model& m;
  const Goal& goal;
  const PlannerOptions& opt;
  const Planar& b0;
  const Eigen::VectorXd& q0;
  Eigen::Vector3d x0;  ///< end-effector pose at q0
  int ee_link = -1;
  double lim = 0.0;  ///< planning joint limit: firmware limit less the margin [rad]
  int task = 2;      ///< task size: 2 (position) or 3 (with orientation)
};

/// Marks `p` refused with reason `reason`; returns false (for `return refuse(...)`).
bool refuse(Plan& p, Refusal r, std::string reason);

/// |q_i| <= lim for every joint; `worst` (may be null) gets the joint of largest |q_i|.
bool withinLimits(const Eigen::VectorXd& q, double lim, int* worst);

/// Joint vector in degrees for messages: "[20.0, 40.0] deg".
std::string fmtQ(const Eigen::VectorXd& q);

/// End point q_b near q_ref such that the straight segment q_a -> q_b takes the base from b_a
/// to b_target (Newton on the predicted base pose, minimum-norm corrections through G).
Eigen::VectorXd correctKnot(PlanarMotion& pm, const Planar& b_a, const Eigen::VectorXd& q_a,
                            const Eigen::VectorXd& q_ref, const Planar& b_target);

/// Reaction-null-space steering dq = N (J N)^+ e from q0 to the goal (n - 3 >= task size).
/// Returns false with `plan` refused (Stalled, JointLimit) when the goal is not reached.
bool steerPath(PlanarMotion& pm, const Search& s, Path& path, Plan& plan);

/// 1-D reaction null space: the path along the single reactionless curve through q0 to the
/// closest approach to a position goal, or to the asked travel. Returns false with `plan`
/// refused (OffCurve, JointLimit) when the curve misses the goal.
bool tracePath(PlanarMotion& pm, const Search& s, Path& path, Plan& plan);

}  // namespace fssim::reactionless::detail
