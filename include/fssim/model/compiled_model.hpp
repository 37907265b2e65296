#pragma once
/// @file compiled_model.hpp
/// @brief The one compiled MuJoCo model of a run: the testbed it came from, the resolved
/// options (bearing model, integrator, timestep: one home each), the `mjModel`, and an index of
/// every id the rest of fssim needs (bodies, joints, actuators, sites, sensors, cameras), looked
/// up once by the stable names of mjcf.hpp. Devices, the state sampler, the motion capture, the
/// renderer and the comparison take a CompiledModel; no other code looks names up.
///
/// Immutable once built: every method is const and the object is shared (std::shared_ptr)
/// between the simulation, its recorders and the renders of the same run. Each build compiles
/// the MJCF once; compileCount() counts compilations in this process (a test holds a run to
/// one).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed.hpp"

namespace fssim {

/// Where everything sits in the compiled model (MuJoCo ids and addresses).
struct ModelIndex {
  bool free_base = false;    ///< base on `base_free` (contact, free) or slide-slide-hinge (ideal)
  int base_body = -1;        ///< body `base`
  int base_free_joint = -1;  ///< `base_free` (free base), else -1
  std::array<int, 3> base_planar_joint{-1, -1, -1};     ///< `base_x`, `base_y`, `base_yaw` (ideal)
  int base_qpos = 0;                                    ///< first qpos entry of the base joint(s)
  int base_dof = 0;                                     ///< first dof of the base joint(s)
  Eigen::Vector3d base_pos0 = Eigen::Vector3d::Zero();  ///< base body position at qpos = 0 [m]
  int base_marker_site = -1;                            ///< VICON marker `base_marker`
  std::vector<int> base_pad_site;                       ///< `base_pad<k>`, one per base pad

  // Per link i (testbed order).
  std::vector<int> link_body, link_joint, link_qpos, link_dof, link_actuator;
  std::vector<int> link_pad_site;                                     ///< `<link>_pad`
  std::vector<int> link_sensor_q, link_sensor_qdot, link_sensor_tau;  ///< sensor ids

  // Per leaf link, in link order.
  std::vector<int> leaf_link;  ///< testbed link index of each leaf
  std::vector<int> ee_site;    ///< `<leaf>_ee`

  // Named cameras (-1 when absent).
  int camera_top = -1, camera_oblique = -1, camera_track = -1;

  // Base actuators (fssim/model/base_actuators.hpp), when fitted.
  std::vector<int> thruster_site, thruster_actuator;  ///< `base_thruster_<name>`, testbed order
  int wheel_body = -1, wheel_joint = -1;              ///< `base_wheel` (-1: no wheel)
  int wheel_qpos = -1, wheel_dof = -1, wheel_actuator = -1;

  // Per vehicle (testbed order; empty for a model without the vehicles' bodies, e.g. the URDF
  // export's import): body `<vehicle>`, first qpos entry and dof of its joint(s) (free joint:
  // 7 and 6 of them; ideal: x, y, yaw), VICON site `<vehicle>_marker` (-1 in jointIndex).
  std::vector<int> vehicle_body, vehicle_qpos, vehicle_dof, vehicle_marker_site;

  // Capture interfaces (sim/model/capture_mjcf.hpp names), when fitted: per tool (link order)
  // its link and site `<link>_tool`; per vehicle its site `<vehicle>_capture` (-1: no
  // fixture); the weld of tool t and vehicle v at capture_weld[t * vehicles + v] (-1: none).
  std::vector<int> tool_link, tool_site, fixture_site, capture_weld;

  int nv = 0;  ///< MuJoCo nv

  int nbodies() const { return 1 + static_cast<int>(link_body.size()); }  ///< base + links
};

class CompiledModel {
 public:
  /// Generates the MJCF of `tb` with `opt`, compiles it (once), builds the index. Throws
  /// std::runtime_error (MuJoCo's message, or a missing name) or std::invalid_argument (a
  /// negative or NaN timestep). options() are `opt` resolved: the timestep effectiveTimestep's.
  static std::shared_ptr<const CompiledModel> build(const Testbed& tb, const ModelOptions& opt);

  const mjModel* mj() const { return m_.get(); }
  const Testbed& testbed() const { return tb_; }
  const ModelIndex& index() const { return ix_; }
  const ModelOptions& options() const { return opt_; }
  double timestep() const { return m_->opt.timestep; }
  int numLinks() const { return tb_.numJoints(); }

  /// Id of a model camera by name (any camera of the MJCF), or -1.
  int cameraId(const std::string& name) const;

  /// Number of MJCF compilations in this process so far (compileMjcf calls).
  static long compileCount();

  CompiledModel(const CompiledModel&) = delete;
  CompiledModel& operator=(const CompiledModel&) = delete;

 private:
  CompiledModel(const Testbed& tb, const ModelOptions& opt, MjModelPtr m);
  Testbed tb_;
  ModelOptions opt_;
  MjModelPtr m_;
  ModelIndex ix_;
};

using CompiledModelPtr = std::shared_ptr<const CompiledModel>;

/// The index of `m`, generated from `tb` (mjcf.hpp names). Throws std::runtime_error naming
/// the first id that is missing.
ModelIndex buildModelIndex(const Testbed& tb, const mjModel* m);

/// The joint part of the index (base body and joints, every link's joint and body, the wheel's
/// hinge, nv) of a MuJoCo model with fssim's joint and body names that fssim did not generate
/// (e.g. MuJoCo's import of the URDF export); its sites, sensors and actuators stay -1/empty.
/// fssim's own models: CompiledModel::index(). Throws std::runtime_error as buildModelIndex.
ModelIndex jointIndex(const Testbed& tb, const mjModel* m);

}  // namespace fssim
