#include "fssim/devices/thrusters.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fssim::devices {

namespace {
// Schedules compare times with this slack so that k * period lands on its physics step [s].
constexpr double kTimeEps = 1e-9;
// A demand above force (1 + this) counts as saturated.
constexpr double kSaturationSlack = 1e-9;
}  // namespace

ThrusterBank::ThrusterBank(const ThrusterSet& ts, double dt, double t0)
    : ts_(ts),
      dt_(dt),
      t_period_(t0),
      units_(ts.units.size()),
      u_(ts.units.size(), 0.0),
      F_(ts.units.size(), 0.0) {
  if (!(dt > 0.0)) throw std::invalid_argument("ThrusterBank: the timestep must be positive");
}

void ThrusterBank::demand(std::span<const double> u) {
  if (u.size() != u_.size()) throw std::invalid_argument("ThrusterBank: one demand per thruster");
  std::copy(u.begin(), u.end(), u_.begin());
}

void ThrusterBank::command(Unit& u, bool open, double t) {
  if (open == u.cmd_open) return;
  u.cmd_open = open;
  if (open) u.t_opened = t;
  if (u.n_events == kMaxEvents)
    throw std::logic_error("ThrusterBank: more valve switches pending than the valve can take");
  // Sorted insert of the thrust switch this command causes.
  const Event e{t + (open ? ts_.open_delay : ts_.close_delay), open};
  int i = u.n_events++;
  while (i > 0 && u.events[static_cast<std::size_t>(i - 1)].t > e.t) {
    u.events[static_cast<std::size_t>(i)] = u.events[static_cast<std::size_t>(i - 1)];
    --i;
  }
  u.events[static_cast<std::size_t>(i)] = e;
}

void ThrusterBank::startPeriod(double t) {
  const double T = ts_.pwm_period;
  const double F = ts_.force;
  for (std::size_t k = 0; k < units_.size(); ++k) {
    Unit& un = units_[k];
    const double u = u_[k];
    if (u >= F * (1.0 - kSaturationSlack)) un.stats.saturated_time += T;  // at or beyond full
    const double frac = std::clamp(u / F, 0.0, 1.0);
    if (ts_.logic == ValveLogic::Schmitt) {
      if (!un.cmd_open && frac >= ts_.schmitt_on)
        command(un, true, t);
      else if (un.cmd_open && frac <= ts_.schmitt_off &&
               t - un.t_opened >= ts_.min_on_time - kTimeEps)
        command(un, false, t);
      continue;
    }
    // Pulse width: on-time in whole steps, with the minimum on-time.
    double t_on = std::round(frac * T / dt_) * dt_;
    if (frac > 0.0 && t_on < ts_.min_on_time - kTimeEps) {
      if (frac * T >= 0.5 * ts_.min_on_time - kTimeEps) {
        t_on = std::ceil(ts_.min_on_time / dt_ - kTimeEps) * dt_;
        ++un.stats.pulses_extended;
      } else {
        t_on = 0.0;
        ++un.stats.pulses_dropped;
      }
    }
    if (t_on <= 0.0) {
      command(un, false, t);
      un.close_at = -1.0;
      continue;
    }
    command(un, true, t);
    un.close_at = t_on >= T - kTimeEps ? -1.0 : t + t_on;
  }
}

void ThrusterBank::applyEvents(Unit& u, double t) {
  int done = 0;
  while (done < u.n_events && u.events[static_cast<std::size_t>(done)].t <= t + kTimeEps) {
    const bool on = u.events[static_cast<std::size_t>(done)].on;
    if (on && !u.thrust_on) ++u.stats.firings;
    u.thrust_on = on;
    ++done;
  }
  if (done == 0) return;
  for (int i = done; i < u.n_events; ++i)
    u.events[static_cast<std::size_t>(i - done)] = u.events[static_cast<std::size_t>(i)];
  u.n_events -= done;
}

void ThrusterBank::step(double t) {
  // Pulses that end now, then a new valve period (a full pulse runs into the next period).
  for (Unit& u : units_) {
    if (u.close_at >= 0.0 && t + kTimeEps >= u.close_at) {
      command(u, false, t);
      u.close_at = -1.0;
    }
  }
  while (t + kTimeEps >= t_period_) {
    startPeriod(t_period_);
    t_period_ += ts_.pwm_period;
  }
  const bool gas = exhausted_at_ < 0.0;
  int open = 0;
  for (std::size_t k = 0; k < units_.size(); ++k) {
    Unit& u = units_[k];
    applyEvents(u, t);
    F_[k] = gas && u.thrust_on ? ts_.force : 0.0;
    if (F_[k] > 0.0) {
      ++open;
      u.stats.on_time += dt_;
      u.stats.impulse += ts_.force * dt_;
    }
  }
  const double spend = open * ts_.massFlow() * dt_;
  if (gas && spend > 0.0 && used_ + spend >= ts_.propellant) {
    // The last of the gas lasts `share` of the step: the open valves' thrust for that share
    // (held over the step), so the gas spent never passes the budget (review finding).
    const double share = std::clamp((ts_.propellant - used_) / spend, 0.0, 1.0);
    for (std::size_t k = 0; k < units_.size(); ++k)
      if (F_[k] > 0.0) {
        F_[k] *= share;
        units_[k].stats.impulse -= ts_.force * dt_ * (1.0 - share);
      }
    used_ = ts_.propellant;
    exhausted_at_ = t + dt_;
  } else {
    used_ += spend;
  }
}

}  // namespace fssim::devices
