#pragma once
/// @file mocap.hpp
/// @brief VICON motion capture: planar poses [x, y, theta_z] of the base (site `base_marker`)
/// and of every end effector (site `<leaf>_ee`), with Gaussian noise on position and angle.
/// theta_z is the rotation of the site frame's x axis about I z, atan2(R(1,0), R(0,0)).

#include <mujoco/mujoco.h>

#include <cstdint>
#include <string>
#include <vector>

#include "fssim/devices/device_config.hpp"
#include "fssim/devices/rng.hpp"
#include "fssim/model/compiled_model.hpp"

namespace fssim::devices {

struct Pose2 {
  double x = 0.0, y = 0.0, theta = 0.0;  ///< [m, m, rad] in I
};

struct MocapSample {
  double t = 0.0;
  Pose2 base;
  std::vector<Pose2> ee;              ///< one per leaf link, in link order
  std::vector<std::string> ee_names;  ///< the leaf links' names
};

class Mocap {
 public:
  Mocap() = default;
  /// The motion capture of `cm`'s base marker and end-effector sites.
  Mocap(const CompiledModel& cm, const MocapConfig& cfg, uint64_t seed);

  /// A capture of the poses in `d`. Reads d->site_xpos / site_xmat, which mj_forward (or
  /// mj_kinematics) computes: after mj_step they describe the state before that step.
  MocapSample capture(const mjModel* m, const mjData* d);
  /// Same, into `out` (reuses its storage).
  void capture(const mjModel* m, const mjData* d, MocapSample& out);

  /// True when every generalized velocity is below `qvel_tol` in magnitude ("at rest", when the
  /// lab takes its captures).
  static bool atRest(const mjModel* m, const mjData* d, double qvel_tol);

 private:
  Pose2 pose(const mjData* d, int site);
  MocapConfig cfg_;
  Rng rng_;
  int base_site_ = -1;
  std::vector<int> ee_sites_;
  std::vector<std::string> ee_names_;
};

}  // namespace fssim::devices
