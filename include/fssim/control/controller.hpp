#pragma once
/// @file controller.hpp
/// @brief What every closed loop of the `control:` section has in common: it runs at its own
/// rate on what the fitted sensors deliver (never the true state), writes commands for the
/// devices, is watched against the true state for its figures and its divergence check, and
/// reports. The loops themselves: joint_tracking.hpp, station_keeping.hpp, ee_tracking.hpp;
/// they are run by control_stage.hpp.

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "fssim/devices/mocap.hpp"

namespace fssim::control {

/// The newest accepted telemetry of one link at the ground station.
struct HeardLink {
  double t_sent = -1.0;  ///< firmware tick of the datagram [s]; -1 before the first
  double position = 0.0, velocity = 0.0;  ///< [rad, rad/s]
};

/// What the loops read: only fitted sensors.
struct Sensors {
  double t = 0.0;                               ///< now [s]
  const devices::MocapSample* mocap = nullptr;  ///< newest delivered frame (t = capture), or null
  std::span<const HeardLink> telemetry;         ///< per link
  /// Per link, the velocity the ground station last sent it [rad/s] (the plan's or a loop's):
  /// the ground station's own knowledge, not a measurement.
  std::span<const double> sent;
  double wheel_speed = 0.0;  ///< tachometer [rad/s]; 0 without a wheel
};

/// What the loops command (the stage forwards what was set).
struct Commands {
  std::vector<double> qdot;    ///< per link [rad/s], the ground station's UDP command
  std::vector<char> qdot_set;  ///< per link: commanded this tick
  /// Per link, the planned joint velocity the command carries out [rad/s], NaN: qdot itself.
  /// Joint tracking sends its plan's rate plus the drivers' lead and a telemetry correction;
  /// station keeping feeds forward the reaction of the planned motion only (control_stage.hpp).
  std::vector<double> qdot_motion;
  std::vector<double> thrust;  ///< per thruster demand [N]
  bool thrust_set = false;
  double wheel_torque = 0.0;  ///< wheel motor torque demand [N m]
  bool wheel_set = false;
  /// The planar wrench on the base that the thrust and wheel demands just set give, as
  /// commanded: [f_x, f_y] = the thrusts' force [N] in B, tau_z = their moment about the base CoM
  /// less the wheel motor's torque [N m] (station keeping; held until the loop's next tick).
  std::array<double, 3> base_wrench{};
  bool base_wrench_set = false;
};

/// Max and RMS of an error over the samples given.
struct ErrorStat {
  double max = 0.0, sum2 = 0.0;
  long n = 0;
  void add(double e) {
    max = std::max(max, std::abs(e));
    sum2 += e * e;
    ++n;
  }
  double rms() const;
};

/// An error a loop keeps, for the console and the summary's `bounds`: its max and rms [m or
/// rad], and the configured bound it is held to (the abort key; bound <= 0: none).
struct ErrorFigure {
  std::string what;              ///< "position error (true)"
  std::string figure;            ///< the figures key of its max ("position_error_true_max_m")
  bool angle = false;            ///< rad (printed in deg) or m (printed in mm)
  double max = 0.0, rms = -1.0;  ///< rms < 0: not kept
  double bound = 0.0;            ///< [m or rad]
  std::string bound_key;         ///< the control-section key that sets it ("abort_error")
  bool held() const { return !(bound > 0.0) || max <= bound; }
};

/// One loop's figures for the summary: named numbers (SI units in the name's suffix), its
/// errors against their bounds, and notes.
struct ControllerReport {
  std::string name;
  std::vector<std::pair<std::string, double>> figures;
  std::vector<ErrorFigure> errors;
  std::vector<std::string> notes;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  /// Period of its ticks [s] (a whole number of physics steps).
  virtual double period() const = 0;
  /// Every physics step, before a tick: sensor data that arrive faster than the ticks (mocap
  /// frames for an estimator).
  virtual void sense(const Sensors&) {}
  /// One tick at s.t.
  virtual void tick(const Sensors& s, Commands& out) = 0;
  /// After every loop due at s.t has ticked, before the joint commands go out: a loop whose
  /// command takes what a later loop commanded (joint tracking's lead takes station keeping's
  /// base wrench, Commands::base_wrench) completes `out` here.
  virtual void complete(const Sensors&, Commands&) {}
  /// Every physics step: the true state at time t (figures and divergence only).
  virtual void observeTruth(double t, const mjModel* m, const mjData* d) = 0;
  /// "" while the loop holds, else why it failed (the simulation stops as diverged).
  virtual std::string divergence() const { return ""; }
  virtual ControllerReport report() const = 0;
  /// Its state-row columns and their current values.
  virtual std::vector<std::string> columns() const = 0;
  virtual void sample(double* out) const = 0;
};

}  // namespace fssim::control
