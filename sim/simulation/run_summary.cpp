#include <fmt/format.h>

#include <cmath>

#include "fssim/simulation/runner.hpp"

namespace fssim {

namespace {
constexpr double kDeg = M_PI / 180.0;
}  // namespace

std::string formatSummary(const Scenario& s, const RunResult& r) {
  std::string out;
  const auto line = [&](const std::string& l) {
    out += l;
    out += '\n';
  };
  // Times rounded to 9 significant digits: no float noise such as 19.900000000000002.
  line(fmt::format("scenario {} ({}, {} bearings, {} at {:.9g} s): {:.9g} of {:.9g} s simulated{}",
                   s.name, s.testbed.name, toString(s.bearing), toString(s.integrator), s.timestep,
                   r.t_end, s.duration, r.complete ? "" : "  ** INCOMPLETE **"));
  if (!r.complete) line("  stopped: " + r.error);
  for (const auto& f : r.physics_flags) line("  ** FLAGGED: " + f);
  for (const auto& w : s.warnings) line("  ** FLAGGED: " + w);
  if (r.mujoco_warnings > 0)
    line(fmt::format("  ** FLAGGED: MuJoCo warned {} time{}; first: {}", r.mujoco_warnings,
                     r.mujoco_warnings == 1 ? "" : "s", r.first_mujoco_warning));
  const Eigen::Vector3d drift = r.base_end - r.base_start;
  line(fmt::format("  base drift      dx {:+.6f} m  dy {:+.6f} m  dyaw {:+.5f} deg", drift.x(),
                   drift.y(), drift.z() / kDeg));
  for (std::size_t i = 0; i < r.ee_end.size(); ++i)
    line(fmt::format("  end effector {}  x {:+.5f} m  y {:+.5f} m  theta {:+.4f} deg",
                     r.ee_names[i], r.ee_end[i].x, r.ee_end[i].y, r.ee_end[i].theta / kDeg));
  std::string torques;
  for (const auto& L : r.links) torques += fmt::format("  {} {:.3f}", L.name, L.peak_torque);
  line("  peak torque [N m]" + torques);
  const auto& p = r.momentum_max_abs;
  line(
      fmt::format("  momentum max |P| ({:.2e}, {:.2e}, {:.2e}) kg m/s  |L_z| {:.2e} kg m^2/s; "
                  "CoM moved {:.2e} m",
                  p[0], p[1], p[2], p[5], r.com_drift));
  long sent = 0, acc = 0;
  for (const auto& L : r.links) {
    sent += L.packets_sent;
    acc += L.packets_accepted;
  }
  line(fmt::format("  telemetry       {} of {} datagrams accepted; {} captures", acc, sent,
                   r.captures.size()));
  out += control::summaryText(r.control);  // base actuators and closed loops, when present
  const double rtf = r.wall_seconds > 0 ? r.t_end / r.wall_seconds : 0.0;
  line(fmt::format("  wall time       {:.2f} s simulating (real-time factor {:.1f}x)",
                   r.wall_seconds, rtf));
  if (!r.files.empty()) line(fmt::format("  outputs in      {}", r.out_dir.string()));
  for (const auto& nmsg : r.notices) line("  note: " + nmsg);
  return out;
}

}  // namespace fssim
