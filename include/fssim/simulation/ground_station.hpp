#pragma once
/// @file ground_station.hpp
/// @brief The ground station's side of the command loop: which link positions it has heard
/// (the newest accepted telemetry position per link: a reordered older datagram does not
/// override a newer one) and the command plan's velocity command per link at each tick
/// (command_plan.hpp: open-loop segments as the mean planned velocity over the tick, position
/// targets as a proportional loop on the heard position). Used by the simulation's own ground
/// station and by the reference UDP ground-station client alike.

#include <Eigen/Core>
#include <vector>

#include "fssim/scenario/command_plan.hpp"

namespace fssim {

class GroundStation {
 public:
  GroundStation() = default;
  /// `plan` (may be nullptr: no plan) must outlive the ground station. `q_initial` is what it
  /// assumes before the first datagram [rad]; ticks every `steps_per_tick` physics steps of
  /// `dt` [s].
  /// `loop_links` (empty: none): per link, 1 when a closed loop commands it instead of the plan.
  GroundStation(const CommandPlan* plan, const Eigen::VectorXd& q_initial, long steps_per_tick,
                double dt, std::vector<char> loop_links = {});

  /// True when physics step k is a ground-station tick.
  bool tickAt(long k) const { return steps_per_tick_ > 0 && k % steps_per_tick_ == 0; }
  /// True when the plan commands `link` at its ticks (it has a plan and no loop owns the link).
  bool plans(int link) const {
    return plan_ != nullptr &&
           (loop_links_.empty() || loop_links_[static_cast<std::size_t>(link)] == 0);
  }
  /// The plan's command for `link` at the tick at time t [rad/s] (0 without a plan).
  double command(int link, double t) const;
  /// A datagram from `link` with `position` [rad] arrived and passed the checksum. The last to
  /// arrive is what the ground station has heard: the packet carries no send time or sequence
  /// number, so a datagram held back behind a newer one (reordering) overrides it, as in the lab.
  void receive(int link, double position);
  /// Last heard position of `link` [rad] (q_initial until the first datagram).
  double heardPosition(int link) const { return q_heard_[static_cast<std::size_t>(link)]; }
  const std::vector<double>& heardPositions() const { return q_heard_; }
  /// Back to the state of construction.
  void reset();

  double period() const { return h_; }  ///< [s]
  long stepsPerTick() const { return steps_per_tick_; }

 private:
  const CommandPlan* plan_ = nullptr;
  std::vector<double> q0_, q_heard_;
  std::vector<char> loop_links_;
  long steps_per_tick_ = 0;
  double h_ = 0.0;
};

}  // namespace fssim
