#include "fssim/scenario/command_plan.hpp"

#include <algorithm>
#include <cmath>

namespace fssim {

double VelocitySegment::velocity(double t) const {
  if (t < t0 || t >= t1) return 0.0;
  const double tau = t - t0;
  const double T = duration();
  switch (profile) {
    case VelocityProfile::Constant:
      return v;
    case VelocityProfile::Ramp:
      return v + (v_end - v) * tau / T;
    case VelocityProfile::Cosine:
      return 0.5 * v * (1.0 - std::cos(2.0 * M_PI * tau / T));
    case VelocityProfile::Trapezoid: {
      const double a = v / ramp_time;  // signed acceleration
      if (tau < ramp_time) return a * tau;
      if (tau > T - ramp_time) return a * (T - tau);
      return v;
    }
  }
  return 0.0;
}

double VelocitySegment::displacement(double t) const {
  const double T = duration();
  const double tau = std::clamp(t - t0, 0.0, T);
  switch (profile) {
    case VelocityProfile::Constant:
      return v * tau;
    case VelocityProfile::Ramp:
      return v * tau + 0.5 * (v_end - v) * tau * tau / T;
    case VelocityProfile::Cosine:
      // integral of v (1 - cos(2 pi s / T)) / 2 from 0 to tau
      return 0.5 * v * (tau - T / (2.0 * M_PI) * std::sin(2.0 * M_PI * tau / T));
    case VelocityProfile::Trapezoid: {
      const double ta = ramp_time;
      const double a = v / ta;
      if (tau <= ta) return 0.5 * a * tau * tau;
      const double full = v * (T - ta);  // area of the trapezoid
      if (tau >= T - ta) {
        const double rest = T - tau;
        return full - 0.5 * a * rest * rest;
      }
      return 0.5 * v * ta + v * (tau - ta);
    }
  }
  return 0.0;
}

double VelocitySegment::peakSpeed() const {
  if (profile == VelocityProfile::Ramp) return std::max(std::abs(v), std::abs(v_end));
  return std::abs(v);
}

CommandPlan::CommandPlan(int num_links, std::vector<VelocitySegment> segments,
                         std::vector<PositionTarget> targets)
    : num_links_(num_links), segments_(std::move(segments)), targets_(std::move(targets)) {
  const auto by_link_time = [](const auto& a, const auto& b) {
    return a.link != b.link ? a.link < b.link : a.t0 < b.t0;
  };
  std::stable_sort(segments_.begin(), segments_.end(), by_link_time);
  std::stable_sort(targets_.begin(), targets_.end(), by_link_time);
  seg_begin_.assign(num_links + 1, 0);
  tgt_begin_.assign(num_links + 1, 0);
  for (const auto& s : segments_) ++seg_begin_[s.link + 1];
  for (const auto& g : targets_) ++tgt_begin_[g.link + 1];
  for (int i = 0; i < num_links; ++i) {
    seg_begin_[i + 1] += seg_begin_[i];
    tgt_begin_[i + 1] += tgt_begin_[i];
  }
}

double CommandPlan::displacement(int link, double t) const {
  double D = 0.0;
  for (int k = seg_begin_[link]; k < seg_begin_[link + 1]; ++k) {
    const VelocitySegment& s = segments_[k];
    if (s.t0 >= t) break;
    D += s.displacement(t);
  }
  return D;
}

double CommandPlan::meanVelocity(int link, double ta, double tb) const {
  return (displacement(link, tb) - displacement(link, ta)) / (tb - ta);
}

const PositionTarget* CommandPlan::activeTarget(int link, double t) const {
  for (int k = tgt_begin_[link]; k < tgt_begin_[link + 1]; ++k) {
    const PositionTarget& g = targets_[k];
    if (t >= g.t0 && t < g.t1) return &g;
  }
  return nullptr;
}

bool CommandPlan::commanded(int link, double ta, double tb) const {
  for (int k = seg_begin_[link]; k < seg_begin_[link + 1]; ++k)
    if (segments_[k].t0 < tb && segments_[k].t1 > ta) return true;
  for (int k = tgt_begin_[link]; k < tgt_begin_[link + 1]; ++k)
    if (targets_[k].t0 < tb && targets_[k].t1 > ta) return true;
  return false;
}

double CommandPlan::end() const {
  double e = 0.0;
  for (const auto& s : segments_) e = std::max(e, s.t1);
  for (const auto& g : targets_) e = std::max(e, g.t1);
  return e;
}

double groundStationCommand(const CommandPlan& plan, int link, double t, double h, double q_meas) {
  if (const PositionTarget* g = plan.activeTarget(link, t)) {
    return std::clamp(g->gain * (g->q_target - q_meas), -g->max_speed, g->max_speed);
  }
  return plan.meanVelocity(link, t, t + h);
}

}  // namespace fssim
