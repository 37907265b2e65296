#pragma once
/// @file vehicles.hpp
/// @brief The testbed's other floating vehicles (Testbed::vehicles) in a run: their state at
/// t = 0, their state-row columns and their summary figures. Passive bodies: nothing acts on
/// them but the bearing model (and contacts, where the model has them).

#include <mujoco/mujoco.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/scenario/state_samples.hpp"

namespace fssim {

/// Writes every vehicle's t = 0 twist (Vehicle::twist0) into d->qvel; its t = 0 pose is the
/// model's qpos0 (mjcf.hpp), so call this after mj_resetData. Ideal bearings: qvel of the
/// slides = (vx, vy) (their axes are I x, I y), of the hinge = yaw rate; free joint: qvel =
/// [v_I (3), omega_body (3)] with omega_body = (0, 0, yaw rate) (the body starts level).
void setVehicleInitialTwist(const CompiledModel& cm, mjData* d);

/// State-row columns of the vehicles (after the end effectors', run_recorder.hpp), per vehicle
/// in testbed order: `<v>_x`, `<v>_y` [m], its CoM (body origin) in I; `<v>_yaw` [rad], the
/// rotation of its x axis about I z, unwrapped over the run; `<v>_vx`, `<v>_vy` [m/s], its CoM
/// velocity in I; `<v>_wz` [rad/s], its angular velocity about I z. None without vehicles.
std::vector<std::string> vehicleColumns(const CompiledModel& cm);

class VehicleSampler {
 public:
  explicit VehicleSampler(const CompiledModel& cm);
  int cols() const { return 6 * static_cast<int>(body_.size()); }
  /// Writes cols() values for the state in `d` (forward pass current). No allocation.
  void sample(const mjModel* m, const mjData* d, double* out);

 private:
  std::vector<int> body_;
  std::vector<double> prev_yaw_;
  bool have_prev_ = false;
};

/// A vehicle's figures of a run: pose (x, y [m], yaw [rad]) at the first and last row.
struct VehicleSummary {
  std::string name, vicon;
  Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
};

/// The vehicles' figures from the run's first and last state rows (whose vehicle columns start
/// at `first_col`); none when no row was recorded (empty rows). The rows need not be kept: a
/// streamed recording keeps only these two.
std::vector<VehicleSummary> vehicleSummaries(const Testbed& tb, const std::vector<double>& first,
                                             const std::vector<double>& last, int first_col);

}  // namespace fssim
