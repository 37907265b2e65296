#pragma once
/// @file command_plan.hpp
/// @brief The ground station's command schedule of a scenario: per link, planned velocity
/// segments (steps, ramps, sequences and single-joint maneuvers, all open loop) and joint-space
/// position targets (closed loop on telemetry). Pure time functions, no MuJoCo.
///
/// The ground station runs at a fixed rate (normally the firmware's 10 Hz). At tick k (time
/// t_k = k h) it sends each commanded link the mean of the planned velocity over the coming
/// period [t_k, t_k + h):
///
///     v_k = (D(t_k + h) - D(t_k)) / h,   D(t) = integral of the planned velocity up to t,
///
/// so a joint that holds every command for one period ends exactly where the plan says,
/// whatever the segment times are (a step at 1.05 s becomes half a step in [1.0, 1.1)). A
/// position target is a proportional loop on the last accepted telemetry position:
/// v_k = clamp(gain (q_target - q_meas), -max_speed, max_speed).

#include <string>
#include <vector>

namespace fssim {

/// Shape of a planned velocity segment over [t0, t1), T = t1 - t0.
enum class VelocityProfile {
  Constant,   ///< v(tau) = v
  Ramp,       ///< v(tau) = v + (v_end - v) tau / T
  Cosine,     ///< v(tau) = v (1 - cos(2 pi tau / T)) / 2: zero speed and acceleration at both ends
  Trapezoid,  ///< accelerate for ramp_time, cruise at v, decelerate for ramp_time
};

/// One open-loop segment of one link's planned joint velocity.
struct VelocitySegment {
  int link = -1;    ///< index into Testbed::links
  double t0 = 0.0;  ///< start [s]
  double t1 = 0.0;  ///< end [s]
  VelocityProfile profile = VelocityProfile::Constant;
  double v = 0.0;          ///< constant, start (ramp), peak (cosine) or cruise (trapezoid) [rad/s]
  double v_end = 0.0;      ///< ramp: velocity at t1 [rad/s]
  double ramp_time = 0.0;  ///< trapezoid: acceleration (= deceleration) time [s]
  int command = -1;        ///< index of the scenario command it came from

  double duration() const { return t1 - t0; }
  /// Planned velocity at time t (0 outside [t0, t1)) [rad/s].
  double velocity(double t) const;
  /// Planned displacement from t0 up to time t, clamped to the segment [rad].
  double displacement(double t) const;
  /// Displacement over the whole segment [rad].
  double total() const { return displacement(t1); }
  /// Largest |planned velocity| over the segment [rad/s].
  double peakSpeed() const;
};

/// A joint-space position target for one link, held over [t0, t1).
struct PositionTarget {
  int link = -1;
  double t0 = 0.0;
  double t1 = 0.0;         ///< [s]
  double q_target = 0.0;   ///< [rad]
  double gain = 1.0;       ///< [1/s]
  double max_speed = 0.2;  ///< [rad/s]
  int command = -1;
};

/// The whole schedule, segments sorted by link then start time, no two overlapping per link.
class CommandPlan {
 public:
  CommandPlan() = default;
  CommandPlan(int num_links, std::vector<VelocitySegment> segments,
              std::vector<PositionTarget> targets);

  int numLinks() const { return num_links_; }
  const std::vector<VelocitySegment>& segments() const { return segments_; }
  const std::vector<PositionTarget>& targets() const { return targets_; }

  /// D(t): planned open-loop displacement of `link` from time 0 up to t [rad].
  double displacement(int link, double t) const;
  /// Mean planned open-loop velocity of `link` over [ta, tb) [rad/s].
  double meanVelocity(int link, double ta, double tb) const;
  /// The target active for `link` at time t, or nullptr.
  const PositionTarget* activeTarget(int link, double t) const;
  /// True when `link` has any segment or target intersecting [ta, tb).
  bool commanded(int link, double ta, double tb) const;
  /// End of the last segment or target [s].
  double end() const;

 private:
  int num_links_ = 0;
  std::vector<VelocitySegment> segments_;
  std::vector<PositionTarget> targets_;
  std::vector<int> seg_begin_;  ///< segments of link i are [seg_begin_[i], seg_begin_[i + 1])
  std::vector<int> tgt_begin_;
};

/// Ground-station velocity command of one link at a tick [t, t + h): the target loop when a
/// target is active at t (with `q_meas` the last accepted telemetry position), else the plan's
/// mean velocity.
double groundStationCommand(const CommandPlan& plan, int link, double t, double h, double q_meas);

}  // namespace fssim
