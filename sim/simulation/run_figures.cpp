#include "simulation/run_figures.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>


namespace fssim {

namespace {

void baseAndLinks(const Testbed& tb, const StateSampler& cols, RunResult& r) {
  const int rows = r.state.rows();
  const int n = tb.numJoints();
  const int last = rows - 1;
  for (int k = 0; k < 3; ++k) {
    const int col = k < 2 ? StateSampler::kBaseX + k : StateSampler::kBaseYaw;
    r.base_start[k] = r.state.at(0, col);
    r.base_end[k] = r.state.at(last, col);
  }
  r.links.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    LinkSummary& L = r.links[static_cast<std::size_t>(i)];
    L.name = tb.links[static_cast<std::size_t>(i)].name;
    L.q_end = r.state.at(last, cols.colQ(i));
    for (int row = 0; row < rows; ++row) {
      L.peak_torque = std::max(L.peak_torque, std::abs(r.state.at(row, cols.colTau(i))));
      L.peak_speed = std::max(L.peak_speed, std::abs(r.state.at(row, cols.colQdot(i))));
    }
  }
}

void momentumAndCom(const StateSampler& cols, RunResult& r) {
  for (int row = 0; row < r.state.rows(); ++row) {
    for (int c = 0; c < 6; ++c)
      r.momentum_max_abs[c] =
          std::max(r.momentum_max_abs[c], std::abs(r.state.at(row, cols.colP() + c)));
    double d2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double e = r.state.at(row, cols.colCom() + c) - r.state.at(0, cols.colCom() + c);
      d2 += e * e;
    }
    r.com_drift = std::max(r.com_drift, std::sqrt(d2));
  }
}

// A joint past its travel while its firmware never stopped it (links[i].limit_stops 0).
void jointsPastLimits(const Testbed& tb, const StateSampler& cols, const RunResult& r,
                      std::vector<std::string>& flags) {
  for (int i = 0; i < tb.numJoints(); ++i) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    if (r.links[static_cast<std::size_t>(i)].limit_stops > 0 || !(L.upper > L.lower)) continue;
    const bool rotary = L.joint == JointType::Revolute;
    const double unit = rotary ? M_PI / 180.0 : 1.0;
    const char* u = rotary ? "deg" : "m";
    for (int row = 0; row < r.state.rows(); ++row) {
      const double q = r.state.at(row, cols.colQ(i));
      const bool over = q > L.upper + kLimitFlagTol, under = q < L.lower - kLimitFlagTol;
      if (!over && !under) continue;
      flags.push_back(fmt::format(
          "link '{}' at q = {:.6g} {} (t = {:.6g} s), past its {} travel {:.6g} {}, with "
          "links[{}].limit_stops 0 (the firmware never stopped it)",
          L.name, q / unit, u, r.state.at(row, StateSampler::kT), over ? "upper" : "lower",
          (over ? L.upper : L.lower) / unit, u, i));
      break;
    }
  }
}

}  // namespace

void fillRunFigures(const Simulation& sim, const StateSampler& cols, const PadEdgeWatch& pads,
                    RunResult& r) {
  const Testbed& tb = sim.model().testbed();
  const int n = tb.numJoints();
  if (r.state.rows() > 0) {
    baseAndLinks(tb, cols, r);
    momentumAndCom(cols, r);
  }
  r.links.resize(static_cast<std::size_t>(n));
  const devices::DeviceSet& dev = sim.devices();
  for (int i = 0; i < n; ++i) {
    LinkSummary& L = r.links[static_cast<std::size_t>(i)];
    L.packets_sent = dev.channel(i).sent();
    L.packets_lost = dev.channel(i).lost();
    L.packets_rejected = dev.rejectedPackets(i);
    L.commands_refused = dev.firmwareState(i).commands_refused;
    L.limit_stops = dev.firmwareState(i).limit_stops;
  }
  pads.flag(tb, r.physics_flags);
  jointsPastLimits(tb, cols, r, r.physics_flags);
  for (const auto& tr : r.telemetry)
    if (tr.accepted) ++r.links[static_cast<std::size_t>(tr.link)].packets_accepted;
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
