#pragma once
/// @file state_csv.hpp
/// @brief Recorded states (the scenario runner's states CSV) and posing a MuJoCo model from them,
/// so renders can be made from a recorded run without simulating again.
///
/// CSV: a header row, then one row per sample. Columns are found by name: `t`, `base_x`,
/// `base_y`, `base_z`, `base_qw`, `base_qx`, `base_qy`, `base_qz` (base body pose in I) and
/// `q_<link>` for every link (joint coordinate without offset); optional, when the base has
/// them: `thrust_<thruster>` [N] per thruster and `wheel_speed` [rad/s] (the base actuators'
/// columns, fssim/devices/base_actuator_set.hpp) and, per floating vehicle of the testbed,
/// `<vehicle>_x`, `<vehicle>_y` [m] and `<vehicle>_yaw` [rad] (its pose in I,
/// fssim/simulation/vehicles.hpp); other columns are ignored.

#include <mujoco/mujoco.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "fssim/render/renderer.hpp"

namespace fssim {

/// A recorded trajectory.
struct StateTable {
  std::string source;              ///< file name, for messages
  std::vector<std::string> links;  ///< from the q_<link> columns, in column order
  std::vector<double> t;           ///< [s], non-decreasing
  /// Base pose per row: x, y, z [m], qw, qx, qy, qz (unit quaternion, R_IB).
  std::vector<std::array<double, 7>> base;
  std::vector<double> q;  ///< rows x links.size(), row-major [rad or m]
  std::vector<std::string> thrusters;  ///< from the thrust_<name> columns, in column order
  std::vector<double> thrust;          ///< rows x thrusters.size(), row-major [N]
  std::vector<double> wheel_speed;     ///< per row [rad/s]; empty without a wheel column
  /// Vehicles with a recorded pose (`<name>_x`, `_y`, `_yaw` columns), in column order.
  std::vector<std::string> vehicles;
  std::vector<double> vehicle_pose;  ///< rows x vehicles x (x, y [m], yaw [rad]), row-major

  int rows() const { return static_cast<int>(t.size()); }
  double qAt(int row, int j) const { return q[static_cast<std::size_t>(row) * links.size() + j]; }
  double thrustAt(int row, int k) const {
    return thrust[static_cast<std::size_t>(row) * thrusters.size() + k];
  }
  /// Pose (x, y, yaw) of recorded vehicle k at `row`.
  std::array<double, 3> vehicleAt(int row, std::size_t k) const {
    const std::size_t i = (static_cast<std::size_t>(row) * vehicles.size() + k) * 3;
    return {vehicle_pose[i], vehicle_pose[i + 1], vehicle_pose[i + 2]};
  }
  double tBegin() const { return t.front(); }
  double tEnd() const { return t.back(); }
};

/// Parses states CSV text; `file` names it in fssim::InputError messages (file, line, column).
StateTable parseStateCsv(const std::string& text, const std::string& file);
/// Reads and parses a states CSV file.
StateTable loadStateCsv(const std::filesystem::path& path);

/// Base pose at time `t` (clamped to the table's span): position interpolated linearly,
/// orientation by normalised linear interpolation of the quaternions.
BasePose interpolateBasePose(const StateTable& s, double t);

/// Sets an mjData's qpos from a state table for any bearing model of the generated model:
/// `base_free` (contact, free) takes the pose as it stands; `base_x`, `base_y`, `base_yaw`
/// (ideal) take x, y and yaw = 2 atan2(qz, qw). The q_<link> columns are matched to the
/// testbed's links by name. A recorded vehicle of the testbed takes its pose (x, y, yaw: the
/// ideal model's slides and hinge from its t = 0 pose; a free joint at its t = 0 height, turned
/// by yaw about z); a vehicle without columns stays at its t = 0 pose.
class StatePoser {
 public:
  /// Throws fssim::InputError (naming the CSV) when a link of the testbed has no column or a
  /// column names no link of the testbed.
  StatePoser(const CompiledModel& cm, const StateTable& s);

  /// qpos from row `row` (qvel, qacc untouched).
  void setRow(int row, mjData* d) const;
  /// qpos at time `t` (clamped to the span), interpolated between the neighbouring rows.
  void setTime(double t, mjData* d) const;
  /// setTime + mj_forward: positions, camera poses and the rest current for rendering.
  void poseAt(double t, mjData* d) const;
  /// Index of the last row with time <= t (0 before the start).
  int rowAtOrBefore(double t) const;

  const StateTable& table() const { return s_; }

 private:
  void setBase(const std::array<double, 7>& pose, mjData* d) const;
  const mjModel* m_;
  const StateTable& s_;
  bool free_base_ = false;
  int adr_free_ = -1, adr_x_ = -1, adr_y_ = -1, adr_yaw_ = -1;
  std::array<double, 3> p0_{};  ///< base body position at qpos = 0 (ideal model)
  std::vector<int> link_adr_;   ///< qpos address per CSV link column
  /// Per recorded vehicle of the model: its table index, first qpos address, whether its joint
  /// is free, and its t = 0 pose (x, y, yaw).
  struct VehicleAdr {
    std::size_t column = 0;
    int qpos = -1;
    bool free = false;
    std::array<double, 3> pose0{};
  };
  std::vector<VehicleAdr> vehicles_;
  void setVehicles(int i, double w, mjData* d) const;
};

}  // namespace fssim
