#pragma once
/// @file thrusters.hpp
/// @brief The base's cold-gas thrusters as a device (parameters: fssim/model/base_actuators.hpp,
/// figures: docs/DEVICES.md "Base actuators"): valve logic, valve delays, minimum on-time, gas
/// budget, and what each thruster did.
///
/// A controller sets a demanded thrust per thruster, u_k in [0, force] [N] (demand(); more is
/// clipped; a demand at or beyond force counts as saturation: the valve can give no more). The
/// valve electronics run their own schedule of period T = pwm_period from the start, and at
/// each period start t_p take the latest demand:
/// - pulse width: the valve is commanded open at t_p for t_on = (u_k / force) T, rounded to
///   whole physics steps; a pulse shorter than min_on_time becomes min_on_time when at least
///   half of it, else no pulse; t_on = T keeps the valve open into the next period;
/// - Schmitt trigger: a closed valve is commanded open when u_k >= schmitt_on force, an open
///   one closed when u_k <= schmitt_off force and it has been open for min_on_time.
/// The thrust follows the valve command with the delays: on open_delay after a command to open,
/// off close_delay after a command to close. step() gives the thrust held over each physics
/// step [t, t + dt): force for an open valve, 0 otherwise, and spends force / (isp g0) dt of
/// gas per open valve; once the budget is spent no valve opens again (reported).
/// Preallocated; demand() and step() do not allocate.

#include <array>
#include <span>
#include <string>
#include <vector>

#include "fssim/model/base_actuators.hpp"

namespace fssim::devices {

/// What one thruster did over a run.
struct ThrusterStats {
  long firings = 0;             ///< thrust-on edges
  double on_time = 0.0;         ///< [s] with thrust on
  double impulse = 0.0;         ///< force x on_time [N s]
  double saturated_time = 0.0;  ///< valve periods whose demand was at or beyond the force [s]
  long pulses_extended = 0;     ///< pulse-width pulses raised to the minimum on-time
  long pulses_dropped = 0;      ///< pulse-width pulses below half the minimum on-time
};

class ThrusterBank {
 public:
  ThrusterBank() = default;
  /// The thrusters of `ts` stepped at `dt` [s] from time `t0` [s].
  ThrusterBank(const ThrusterSet& ts, double dt, double t0 = 0.0);

  /// Demanded thrust of every thruster [N] (count() values), latched at the next valve period.
  void demand(std::span<const double> u);
  /// Valve events due by time t, then the thrust held over [t, t + dt) (thrust()); gas spent.
  /// Call once per physics step with ascending t.
  void step(double t);

  int count() const { return static_cast<int>(units_.size()); }
  const ThrusterSet& params() const { return ts_; }
  /// Thrust over the current step [N].
  double thrust(int k) const { return F_[static_cast<std::size_t>(k)]; }
  std::span<const double> thrusts() const { return F_; }
  /// True while the valve of thruster k is commanded open.
  bool commandedOpen(int k) const { return units_[static_cast<std::size_t>(k)].cmd_open; }
  const ThrusterStats& stats(int k) const { return units_[static_cast<std::size_t>(k)].stats; }
  double propellantUsed() const { return used_; }  ///< [kg]
  /// Time the gas ran out [s], or -1.
  double exhaustedAt() const { return exhausted_at_; }

 private:
  static constexpr int kMaxEvents = 8;
  struct Event {
    double t = 0.0;
    bool on = false;
  };
  struct Unit {
    bool cmd_open = false;
    double t_opened = 0.0;   // last command to open [s]
    double close_at = -1.0;  // pulse-width: scheduled command to close [s], -1: none
    bool thrust_on = false;
    std::array<Event, kMaxEvents> events{};  // pending thrust switches, sorted by time
    int n_events = 0;
    ThrusterStats stats;
  };
  void command(Unit& u, bool open, double t);
  void startPeriod(double t);
  void applyEvents(Unit& u, double t);

  ThrusterSet ts_;
  double dt_ = 0.0;
  double t_period_ = 0.0;  // next valve period start [s]
  std::vector<Unit> units_;
  std::vector<double> u_, F_;
  double used_ = 0.0;
  double exhausted_at_ = -1.0;
};

}  // namespace fssim::devices
