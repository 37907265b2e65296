#include "fssim/control/report.hpp"

#include <fmt/format.h>

#include "fssim/control/control_stage.hpp"

namespace fssim::control {

namespace {
constexpr double kRpm = 60.0 / (2.0 * M_PI);
}  // namespace

RunControlReport makeReport(const devices::BaseActuatorSet* act, const ControlStage* stage,
                            const mjData* d) {
  RunControlReport r;
  if (act != nullptr) {
    const devices::ThrusterBank& tb = act->thrusters();
    r.thrusters = act->hasThrusters();
    if (r.thrusters) {
      r.thruster_params = tb.params();
      for (int k = 0; k < tb.count(); ++k) {
        r.thruster_lines.push_back(
            {tb.params().units[static_cast<std::size_t>(k)].name, tb.stats(k)});
        r.total_impulse += tb.stats(k).impulse;
      }
      r.propellant_used = tb.propellantUsed();
      r.exhausted_at = tb.exhaustedAt();
    }
    r.wheel = act->hasWheel();
    if (r.wheel) {
      r.wheel_params = act->wheel().params();
      r.wheel_stats = act->wheel().stats();
      r.wheel_speed_end = d != nullptr ? act->wheelSpeed(d) : 0.0;
    }
  }
  if (stage != nullptr)
    for (const auto& loop : stage->controllers()) r.loops.push_back(loop->report());
  return r;
}

void addToSummary(const RunControlReport& r, nlohmann::json& j) {
  using nlohmann::json;
  if (r.thrusters || r.wheel) {
    json a;
    if (r.thrusters) {
      const ThrusterSet& p = r.thruster_params;
      json units = json::array();
      double saturated = 0.0;
      for (const ThrusterLine& l : r.thruster_lines) {
        const devices::ThrusterStats& s = l.stats;
        saturated += s.saturated_time;
        units.push_back({{"name", l.name},
                         {"firings", s.firings},
                         {"on_time_s", s.on_time},
                         {"impulse_Ns", s.impulse},
                         {"demand_saturated_s", s.saturated_time},
                         {"pulses_extended_to_min_on_time", s.pulses_extended},
                         {"pulses_dropped_below_min_on_time", s.pulses_dropped}});
      }
      a["thrusters"] = {
          {"count", p.count()},
          {"force_N", p.force},
          {"isp_s", p.isp},
          {"open_delay_s", p.open_delay},
          {"close_delay_s", p.close_delay},
          {"min_on_time_s", p.min_on_time},
          {"valve_logic", toString(p.logic)},
          {"pwm_period_s", p.pwm_period},
          {"propellant_budget_kg", p.propellant},
          {"propellant_used_kg", r.propellant_used},
          {"propellant_exhausted_at_s", r.exhausted_at < 0 ? json(nullptr) : json(r.exhausted_at)},
          {"total_impulse_Ns", r.total_impulse},
          {"demand_saturated_s", saturated},
          {"units", units}};
    }
    if (r.wheel) {
      const ReactionWheel& w = r.wheel_params;
      const devices::WheelStats& s = r.wheel_stats;
      a["reaction_wheel"] = {{"inertia_kg_m2", w.inertia},
                             {"torque_limit_Nm", w.torque_limit},
                             {"speed_limit_rad_s", w.speed_limit},
                             {"time_constant_s", w.time_constant},
                             {"peak_speed_rad_s", s.peak_speed},
                             {"peak_torque_Nm", s.peak_torque},
                             {"speed_end_rad_s", r.wheel_speed_end},
                             {"torque_limited_s", s.torque_limited_time},
                             {"speed_limited_s", s.speed_limited_time}};
    }
    j["base_actuators"] = a;
  }
  if (!r.loops.empty()) {
    json c;
    for (const ControllerReport& l : r.loops) {
      json o;
      for (const auto& [k, v] : l.figures) o[k] = v;
      json bounds = json::array();
      for (const ErrorFigure& e : l.errors)
        if (e.bound > 0.0)
          bounds.push_back(
              {{"figure", e.figure}, {"bound", e.bound}, {"key", e.bound_key}, {"held", e.held()}});
      if (!bounds.empty()) o["bounds"] = bounds;
      if (!l.notes.empty()) o["notes"] = l.notes;
      c[l.name] = o;
    }
    j["control"] = c;
  }
}

std::string summaryText(const RunControlReport& r) {
  std::string out;
  const auto line = [&](const std::string& l) {
    out += l;
    out += '\n';
  };
  if (r.thrusters) {
    long firings = 0;
    double saturated = 0.0;
    for (const ThrusterLine& l : r.thruster_lines) {
      firings += l.stats.firings;
      saturated += l.stats.saturated_time;
    }
    line(fmt::format(
        "  thrusters       {} x {} N: {} firings, impulse {:.4f} N s, propellant "
        "{:.2f} of {:.0f} g{}; demand saturated {:.2f} thruster-s",
        r.thruster_params.count(), r.thruster_params.force, firings, r.total_impulse,
        1e3 * r.propellant_used, 1e3 * r.thruster_params.propellant,
        r.exhausted_at >= 0 ? fmt::format(" (EXHAUSTED at {:.3f} s)", r.exhausted_at) : "",
        saturated));
  }
  if (r.wheel) {
    const devices::WheelStats& s = r.wheel_stats;
    line(fmt::format(
        "  reaction wheel  peak {:.0f} of {:.0f} rpm, peak torque {:.4f} of {:.3f} N m; "
        "at torque limit {:.2f} s, at speed limit {:.2f} s",
        s.peak_speed * kRpm, r.wheel_params.speed_limit * kRpm, s.peak_torque,
        r.wheel_params.torque_limit, s.torque_limited_time, s.speed_limited_time));
  }
  for (const ControllerReport& l : r.loops) {
    // Lengths in mm and angles in deg, as the drift line; each error beside its bound.
    std::string figs;
    for (const ErrorFigure& e : l.errors) {
      const double k = e.angle ? 180.0 / M_PI : 1e3;
      const char* unit = e.angle ? "deg" : "mm";
      figs += fmt::format("{}{} max {:.4g} {}", figs.empty() ? "" : "; ", e.what, k * e.max, unit);
      if (e.rms >= 0.0) figs += fmt::format(", rms {:.4g} {}", k * e.rms, unit);
      if (e.bound > 0.0)
        figs += fmt::format(" ({} {:.4g} {}: {})", e.bound_key, k * e.bound, unit,
                            e.held() ? "held" : "EXCEEDED");
    }
    line(fmt::format("  {:<15} {}", l.name, figs));
    for (const std::string& n : l.notes) line("    note: " + n);
  }
  return out;
}

}  // namespace fssim::control
