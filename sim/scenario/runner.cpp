#include "fssim/scenario/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "fssim/devices/device_set.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/render/progress.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/scenario/outputs.hpp"
#include "fssim/scenario/physics_step.hpp"

namespace fssim {

namespace {

constexpr double kDeg = M_PI / 180.0;

float readFloatLE(const uint8_t* b) {
  const uint32_t u = static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
                     (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// Initial state: base pose and joint positions, at rest.
void setInitialState(const Scenario& s, const mjModel* m, mjData* d) {
  mj_resetData(m, d);
  const Eigen::Vector3d& b = s.base_initial;
  const int jfree = mj_name2id(m, mjOBJ_JOINT, "base_free");
  if (jfree >= 0) {
    const int a = m->jnt_qposadr[jfree];
    d->qpos[a + 0] = b.x();
    d->qpos[a + 1] = b.y();
    d->qpos[a + 2] = s.testbed.base.com_height;
    d->qpos[a + 3] = std::cos(b.z() / 2);
    d->qpos[a + 4] = 0.0;
    d->qpos[a + 5] = 0.0;
    d->qpos[a + 6] = std::sin(b.z() / 2);
  } else {
    const char* names[3] = {"base_x", "base_y", "base_yaw"};
    for (int k = 0; k < 3; ++k) {
      const int j = mj_name2id(m, mjOBJ_JOINT, names[k]);
      if (j < 0) throw std::runtime_error(std::string("model has no joint '") + names[k] + "'");
      d->qpos[m->jnt_qposadr[j]] = b[k];
    }
  }
  for (int i = 0; i < s.testbed.numJoints(); ++i) {
    const int j = mj_name2id(m, mjOBJ_JOINT, s.testbed.links[i].name.c_str());
    d->qpos[m->jnt_qposadr[j]] = s.q_initial[i];
  }
  mj_forward(m, d);
}

// "" when the state is finite and MuJoCo raised no warning, else what went wrong.
std::string divergence(const mjModel* m, const mjData* d) {
  for (int i = 0; i < mjNWARNING; ++i) {
    if (d->warning[i].number > 0)
      return fmt::format("MuJoCo warning: {}", mju_warningText(i, d->warning[i].lastinfo));
  }
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) return fmt::format("qpos[{}] is not finite", i);
  for (int i = 0; i < m->nv; ++i)
    if (!std::isfinite(d->qvel[i])) return fmt::format("qvel[{}] is not finite", i);
  return "";
}

// Renders the scenario's requests from the recorded rows.
void renderRequests(const Scenario& s, RunResult& r, const std::filesystem::path& dir,
                    const RunOptions& opt) {
  int w = 0, h = 0;
  for (const auto& req : s.render) {
    w = std::max(w, req.width);
    h = std::max(h, req.height);
  }
  MjcfOptions mo;
  mo.bearing = s.bearing;
  mo.integrator = s.integrator;
  mo.timestep = s.timestep;
  mo.offwidth = std::max(w, 640);
  mo.offheight = std::max(h, 480);
  const MjModelPtr m = buildMujocoModel(s.testbed, mo);

  StateTable st;
  st.source = (dir / "state.csv").string();
  for (const auto& L : s.testbed.links) st.links.push_back(L.name);
  const StateSampler cols(s.testbed, m.get());
  const int rows = r.state.rows();
  st.t.reserve(rows);
  st.base.reserve(rows);
  st.q.reserve(static_cast<std::size_t>(rows) * st.links.size());
  for (int row = 0; row < rows; ++row) {
    st.t.push_back(r.state.at(row, StateSampler::kT));
    std::array<double, 7> p{};
    for (int k = 0; k < 7; ++k) p[k] = r.state.at(row, StateSampler::kBaseX + k);
    st.base.push_back(p);
    for (std::size_t i = 0; i < st.links.size(); ++i)
      st.q.push_back(r.state.at(row, cols.colQ(static_cast<int>(i))));
  }
  RenderJobOptions ro;
  ro.out_dir = dir;
  ro.progress = opt.progress;
  for (const auto& req : s.render) {
    RenderRequest q = req;
    // A shortened or stopped run renders what it recorded.
    q.times.erase(std::remove_if(q.times.begin(), q.times.end(),
                                 [&](double t) { return t > r.t_end + 1e-9; }),
                  q.times.end());
    if (q.kind == RenderKind::Still && q.times.empty()) continue;
    if (q.kind == RenderKind::Video && q.t_begin > r.t_end) continue;
    if (q.kind == RenderKind::Video && q.t_end > r.t_end) q.t_end = r.t_end;
    const RenderResult rr = runRenderRequest(m.get(), st, q, ro);
    for (const auto& f : rr.files) r.files.push_back(f);
    if (!rr.notice.empty()) r.notices.push_back(rr.notice);
  }
}

}  // namespace

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Testbed& tb = s.testbed;
  const int n = tb.numJoints();

  MjcfOptions mo;
  mo.bearing = s.bearing;
  mo.integrator = s.integrator;
  mo.timestep = s.timestep;
  const MjModelPtr mp = buildMujocoModel(tb, mo);
  const mjModel* m = mp.get();
  const MjDataPtr dp(mj_makeData(m));
  mjData* d = dp.get();
  setInitialState(s, m, d);

  devices::DeviceSet dev(tb, m, s.devices, s.seed, s.devices_ctx);
  StateSampler sampler(tb, m);

  long steps = s.steps;
  if (opt.max_duration > 0)
    steps = std::min(steps, std::max(1L, std::lround(opt.max_duration / s.timestep)));
  const double dt = s.timestep;
  const double h = static_cast<double>(s.steps_per_tick) * dt;
  const int every = s.outputs.state_every;

  RunResult r;
  r.state.columns = sampler.columns();
  // Preallocate everything the loop records.
  const int cols = sampler.cols();
  r.state.values.reserve(static_cast<std::size_t>(steps / every + 2) * cols);
  double max_rate = 0.0;
  for (const auto& L : tb.links) max_rate = std::max(max_rate, L.servo.firmware_rate_hz);
  r.telemetry.reserve(static_cast<std::size_t>((steps * dt * max_rate + 2) * n));
  r.captures.reserve(s.captures.size());
  std::vector<double> tau(n, 0.0), row(cols, 0.0);
  std::vector<double> q_meas(s.q_initial.data(), s.q_initial.data() + n);
  std::vector<double> q_meas_t(n, -1.0);
  std::vector<int64_t> ticks_seen(n, 0);
  std::vector<int> qadr(n);
  for (int i = 0; i < n; ++i)
    qadr[i] = m->jnt_qposadr[mj_name2id(m, mjOBJ_JOINT, tb.links[i].name.c_str())];

  // Captures: requests in time order; rest requests wait for the rest criteria.
  std::vector<bool> taken(s.captures.size(), false);
  std::size_t next_capture = 0;
  double rest_since = -1.0;
  const auto takeCapture = [&](const CaptureRequest& req, double t, bool at_rest) {
    CaptureRecord c;
    c.t = t;
    c.label = req.label;
    c.at_rest = at_rest;
    dev.mocap().capture(m, d, c.mocap);
    c.mocap.t = t;
    c.q_reading = q_meas;
    c.q_true.resize(n);
    for (int i = 0; i < n; ++i) c.q_true[i] = d->qpos[qadr[i]];
    r.captures.push_back(std::move(c));
  };

  ProgressBar bar(fmt::format("fssim run {}", s.name), steps, opt.progress && stderrIsTerminal());
  const auto record = [&](double t) {
    for (int i = 0; i < n; ++i) tau[i] = dev.outputTorque(i);
    sampler.sample(m, d, t, tau.data(), row.data());
    r.state.values.insert(r.state.values.end(), row.begin(), row.end());
  };

  long k = 0;
  for (; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    d->time = t;
    // 1. Ground station.
    if (k % s.steps_per_tick == 0 && k < steps) {
      for (int i = 0; i < n; ++i)
        dev.setVelocityCommand(i, groundStationCommand(s.plan, i, t, h, q_meas[i]), t);
    }
    // 2. Devices, telemetry.
    dev.beforeStep(m, d);
    for (int i = 0; i < n; ++i) {
      const devices::FirmwareState& fw = dev.firmwareState(i);
      if (fw.ticks != ticks_seen[i]) {
        ticks_seen[i] = fw.ticks;
        const devices::Datagram& p = fw.last_packet;
        TelemetryRecord tr;
        tr.t = fw.t_tick;
        tr.link = i;
        tr.position = readFloatLE(p.data());
        tr.velocity = readFloatLE(p.data() + 4);
        tr.torque = readFloatLE(p.data() + 8);
        tr.checksum = readFloatLE(p.data() + 12);
        r.telemetry.push_back(tr);
      }
      devices::Telemetry tm;
      double t_sent = 0.0;
      while (dev.receiveTelemetry(i, tm, &t_sent)) {
        // Records are in time order and a datagram arrives at most a few ticks late.
        for (std::size_t j = r.telemetry.size(); j-- > 0;) {
          TelemetryRecord& rec = r.telemetry[j];
          if (rec.t < t_sent) break;
          if (rec.link == i && rec.t == t_sent && !rec.accepted) {
            rec.accepted = true;
            rec.t_received = t;
            break;
          }
        }
        if (t_sent > q_meas_t[i]) {  // a reordered older datagram does not override a newer one
          q_meas_t[i] = t_sent;
          q_meas[i] = tm.position;
        }
      }
    }
    // 3. Record and capture.
    if (k % every == 0 || k == steps) {
      record(t);
    }
    const bool at_rest = devices::Mocap::atRest(m, d, s.rest.qvel_tol);
    if (!at_rest)
      rest_since = -1.0;
    else if (rest_since < 0)
      rest_since = t;
    for (std::size_t c = next_capture; c < s.captures.size(); ++c) {
      const CaptureRequest& req = s.captures[c];
      if (req.t > t + 1e-9) break;
      if (taken[c]) continue;
      bool take = false, rest_ok = at_rest;
      if (req.trigger == CaptureRequest::Trigger::Time) {
        take = true;
      } else if (rest_since >= 0 && t - std::max(rest_since, req.t) >= s.rest.hold - 1e-12) {
        take = true;
      } else if (t - req.t >= s.rest.timeout || k == steps) {
        take = true;
        rest_ok = false;
      }
      if (take) {
        takeCapture(req, t, rest_ok);
        taken[c] = true;
      }
    }
    while (next_capture < s.captures.size() && taken[next_capture]) ++next_capture;
    if (k == steps) break;

    // 4. Physics: d holds the forward pass of this state, so only the new controls are redone.
    stepAfterForward(m, d);
    d->time = static_cast<double>(k + 1) * dt;
    mj_forward(m, d);
    // 5. Divergence.
    const std::string why = divergence(m, d);
    if (!why.empty()) {
      r.error = fmt::format("diverged at t = {} s: {}", d->time, why);
      ++k;
      break;
    }
    if ((k & 255) == 0) bar.update(k);
  }
  bar.finish();
  r.complete = r.error.empty();
  r.steps = std::min(k, steps);
  r.t_end = static_cast<double>(r.steps) * dt;
  // After a divergence MuJoCo may have reset the data: the rows recorded so far are kept, the
  // state in `d` is not used any more.

  // ---- Figures -------------------------------------------------------------------------------
  const int rows = r.state.rows();
  if (rows > 0) {
    const int last = rows - 1;
    for (int k2 = 0; k2 < 3; ++k2) {
      const int col = k2 < 2 ? StateSampler::kBaseX + k2 : StateSampler::kBaseYaw;
      r.base_start[k2] = r.state.at(0, col);
      r.base_end[k2] = r.state.at(last, col);
    }
    r.links.resize(n);
    for (int i = 0; i < n; ++i) {
      LinkSummary& L = r.links[i];
      L.name = tb.links[i].name;
      L.q_end = r.state.at(last, sampler.colQ(i));
      for (int row2 = 0; row2 < rows; ++row2) {
        L.peak_torque = std::max(L.peak_torque, std::abs(r.state.at(row2, sampler.colTau(i))));
        L.peak_speed = std::max(L.peak_speed, std::abs(r.state.at(row2, sampler.colQdot(i))));
      }
    }
    for (int row2 = 0; row2 < rows; ++row2) {
      for (int c = 0; c < 6; ++c)
        r.momentum_max_abs[c] =
            std::max(r.momentum_max_abs[c], std::abs(r.state.at(row2, sampler.colP() + c)));
      double d2 = 0.0;
      for (int c = 0; c < 3; ++c) {
        const double e =
            r.state.at(row2, sampler.colCom() + c) - r.state.at(0, sampler.colCom() + c);
        d2 += e * e;
      }
      r.com_drift = std::max(r.com_drift, std::sqrt(d2));
    }
  }
  for (int i = 0; i < n; ++i) {
    LinkSummary& L = r.links[i];
    L.packets_sent = dev.channel(i).sent();
    L.packets_lost = dev.channel(i).lost();
    L.packets_rejected = dev.rejectedPackets(i);
    L.commands_refused = dev.firmwareState(i).commands_refused;
    L.limit_stops = dev.firmwareState(i).limit_stops;
  }
  for (const auto& tr : r.telemetry)
    if (tr.accepted) ++r.links[tr.link].packets_accepted;
  // True end-effector poses (noise-free) at the end.
  if (r.complete) {
    devices::MocapConfig exact;
    devices::Mocap truth(tb, m, exact, 0);
    const devices::MocapSample ms = truth.capture(m, d);
    r.ee_end = ms.ee;
    r.ee_names = ms.ee_names;
  }

  // ---- Files ---------------------------------------------------------------------------------
  r.out_dir = opt.out_dir.empty() ? s.outputs.dir : opt.out_dir;
  if (opt.write_files) {
    r.files = writeRunOutputs(s, r, r.out_dir);
    if (opt.render && !s.render.empty() && r.state.rows() > 0) renderRequests(s, r, r.out_dir, opt);
  }
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

std::string formatSummary(const Scenario& s, const RunResult& r) {
  std::string out;
  const auto line = [&](const std::string& l) {
    out += l;
    out += '\n';
  };
  line(fmt::format("scenario {} ({}, {} bearings, {} at {} s): {} of {} s simulated{}", s.name,
                   s.testbed.name, toString(s.bearing), s.integrator, s.timestep, r.t_end,
                   s.duration, r.complete ? "" : "  ** INCOMPLETE **"));
  if (!r.complete) line("  stopped: " + r.error);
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
  const double rtf = r.wall_seconds > 0 ? r.t_end / r.wall_seconds : 0.0;
  line(fmt::format("  wall time       {:.2f} s  (real-time factor {:.1f}x)", r.wall_seconds, rtf));
  if (!r.files.empty()) line(fmt::format("  outputs in      {}", r.out_dir.string()));
  for (const auto& nmsg : r.notices) line("  note: " + nmsg);
  return out;
}

}  // namespace fssim
