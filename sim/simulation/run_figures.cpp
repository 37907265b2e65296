#include "simulation/run_figures.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fssim {

RowFigures::RowFigures(const Testbed& tb, const StateSampler& cols, int row_cols)
    : cols_(cols), links_(static_cast<std::size_t>(tb.numJoints())) {
  for (const Link& L : tb.links) {
    lower_.push_back(L.lower);
    upper_.push_back(L.upper);
  }
  first_.assign(static_cast<std::size_t>(std::max(row_cols, cols.cols())), 0.0);
  last_ = first_;
}

void RowFigures::add(std::span<const double> row) {
  const std::size_t nc = first_.size();
  if (rows_ == 0) std::copy_n(row.begin(), nc, first_.begin());
  std::copy_n(row.begin(), nc, last_.begin());
  ++rows_;
  for (std::size_t i = 0; i < links_.size(); ++i) {
    PerLink& L = links_[i];
    const int k = static_cast<int>(i);
    L.peak_torque = std::max(L.peak_torque, std::abs(row[cols_.colTau(k)]));
    L.peak_speed = std::max(L.peak_speed, std::abs(row[cols_.colQdot(k)]));
    const double q = row[cols_.colQ(k)];
    if (L.t_past >= 0 || !(upper_[i] > lower_[i])) continue;
    const bool over = q > upper_[i] + kLimitFlagTol, under = q < lower_[i] - kLimitFlagTol;
    if (!over && !under) continue;
    L.q_past = q;
    L.t_past = row[StateSampler::kT];
    L.over = over;
  }
  for (int c = 0; c < 6; ++c)
    momentum_[c] = std::max(momentum_[c], std::abs(row[cols_.colP() + c]));
  double d2 = 0.0;
  for (int c = 0; c < 3; ++c) {
    const double e = row[cols_.colCom() + c] - first_[cols_.colCom() + c];
    d2 += e * e;
  }
  com_drift_ = std::max(com_drift_, std::sqrt(d2));
}

void RowFigures::fill(const Testbed& tb, RunResult& r) const {
  r.links.resize(links_.size());
  if (rows_ == 0) return;
  for (int k = 0; k < 3; ++k) {
    const int col = k < 2 ? StateSampler::kBaseX + k : StateSampler::kBaseYaw;
    r.base_start[k] = first_[col];
    r.base_end[k] = last_[col];
  }
  for (std::size_t i = 0; i < links_.size(); ++i) {
    LinkSummary& L = r.links[i];
    L.name = tb.links[i].name;
    L.q_end = last_[cols_.colQ(static_cast<int>(i))];
    L.peak_torque = links_[i].peak_torque;
    L.peak_speed = links_[i].peak_speed;
  }
  r.momentum_max_abs = momentum_;
  r.com_drift = com_drift_;
}

// A joint past its travel while its firmware never stopped it (links[i].limit_stops 0).
void RowFigures::flagJointsPastLimits(const Testbed& tb, RunResult& r) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const PerLink& P = links_[i];
    if (r.links[i].limit_stops > 0 || P.t_past < 0) continue;
    const Link& L = tb.links[i];
    const bool rotary = L.joint == JointType::Revolute;
    const double unit = rotary ? M_PI / 180.0 : 1.0;
    const char* u = rotary ? "deg" : "m";
    r.physics_flags.push_back(
        fmt::format("link '{}' at q = {:.6g} {} (t = {:.6g} s), past its {} travel {:.6g} {}, with "
                    "links[{}].limit_stops 0 (the firmware never stopped it)",
                    L.name, P.q_past / unit, u, P.t_past, P.over ? "upper" : "lower",
                    (P.over ? L.upper : L.lower) / unit, u, i));
  }
}

void fillRunFigures(const Simulation& sim, const RowFigures& rows, const PadEdgeWatch& pads,
                    const std::vector<int64_t>& accepted, RunResult& r) {
  const Testbed& tb = sim.model().testbed();
  const int n = tb.numJoints();
  rows.fill(tb, r);
  const devices::DeviceSet& dev = sim.devices();
  for (int i = 0; i < n; ++i) {
    LinkSummary& L = r.links[static_cast<std::size_t>(i)];
    L.packets_sent = dev.channel(i).sent();
    L.packets_lost = dev.channel(i).lost();
    L.packets_rejected = dev.rejectedPackets(i);
    L.commands_refused = dev.firmwareState(i).commands_refused;
    L.limit_stops = dev.firmwareState(i).limit_stops;
    L.packets_accepted = accepted[static_cast<std::size_t>(i)];
  }
  pads.flag(tb, r.physics_flags);
  rows.flagJointsPastLimits(tb, r);
  // True end-effector poses (noise-free) at the end. After a divergence MuJoCo may have reset
  // the data: only the recorded rows are used then.
  if (r.complete) {
    devices::Mocap truth(sim.model(), devices::MocapConfig{}, 0);
    const devices::MocapSample ms = truth.capture(sim.mj(), sim.data());
    r.ee_end = ms.ee;
    r.ee_names = ms.ee_names;
  }
}

}  // namespace fssim
