#include "fssim/simulation/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

#include "fssim/model/mujoco_messages.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/progress.hpp"
#include "simulation/run_figures.hpp"

namespace fssim {

namespace {

float readFloatLE(const uint8_t* b) {
  const uint32_t u = static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
                     (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// The telemetry log: every emitted datagram, marked when it reaches the ground station.
void logTelemetry(const Simulation& sim, std::vector<TelemetryRecord>& log) {
  for (const EmittedTelemetry& e : sim.emittedTelemetry()) {
    TelemetryRecord tr;
    tr.t = e.t_sent;
    tr.link = e.link;
    tr.position = readFloatLE(e.bytes.data());
    tr.velocity = readFloatLE(e.bytes.data() + 4);
    tr.torque = readFloatLE(e.bytes.data() + 8);
    tr.checksum = readFloatLE(e.bytes.data() + 12);
    log.push_back(tr);
  }
  for (const ReceivedTelemetry& rx : sim.receivedTelemetry()) {
    // Records are in time order and a datagram arrives at most a few ticks late.
    for (std::size_t j = log.size(); j-- > 0;) {
      TelemetryRecord& rec = log[j];
      if (rec.t < rx.t_sent) break;
      if (rec.link == rx.link && rec.t == rx.t_sent && !rec.accepted) {
        rec.accepted = true;
        rec.t_received = rx.t_received;
        break;
      }
    }
  }
}

// Captures: requests in time order; rest requests wait for the rest criteria.
class CaptureScheduler {
 public:
  explicit CaptureScheduler(const Scenario& s) : s_(s), taken_(s.captures.size(), false) {}

  void check(Simulation& sim, bool last, std::vector<CaptureRecord>& out) {
    const double t = sim.time();
    const bool at_rest = devices::Mocap::atRest(sim.mj(), sim.data(), s_.rest.qvel_tol);
    if (!at_rest)
      rest_since_ = -1.0;
    else if (rest_since_ < 0)
      rest_since_ = t;
    for (std::size_t c = next_; c < s_.captures.size(); ++c) {
      const CaptureRequest& req = s_.captures[c];
      if (req.t > t + 1e-9) break;
      if (taken_[c]) continue;
      bool take = false, rest_ok = at_rest;
      if (req.trigger == CaptureRequest::Trigger::Time) {
        take = true;
      } else if (rest_since_ >= 0 && t - std::max(rest_since_, req.t) >= s_.rest.hold - 1e-12) {
        take = true;
      } else if (t - req.t >= s_.rest.timeout || last) {
        take = true;
        rest_ok = false;
      }
      if (take) {
        out.push_back(capture(sim, req, rest_ok));
        taken_[c] = true;
      }
    }
    while (next_ < s_.captures.size() && taken_[next_]) ++next_;
  }

 private:
  static CaptureRecord capture(Simulation& sim, const CaptureRequest& req, bool at_rest) {
    CaptureRecord c;
    c.t = sim.time();
    c.label = req.label;
    c.at_rest = at_rest;
    c.mocap = sim.captureMocap();
    c.mocap.t = c.t;
    c.q_reading = sim.groundStation().heardPositions();
    c.q_true.resize(static_cast<std::size_t>(sim.numLinks()));
    for (int i = 0; i < sim.numLinks(); ++i) c.q_true[static_cast<std::size_t>(i)] = sim.q(i);
    return c;
  }

  const Scenario& s_;
  std::vector<bool> taken_;
  std::size_t next_ = 0;
  double rest_since_ = -1.0;
};

// Preallocates everything the loop records.
void reserve(const Scenario& s, long steps, int every, int cols, RunResult& r) {
  r.state.values.reserve(static_cast<std::size_t>(steps / every + 2) * cols);
  double max_rate = 0.0;
  for (const auto& L : s.testbed.links) max_rate = std::max(max_rate, L.servo.firmware_rate_hz);
  r.telemetry.reserve(static_cast<std::size_t>(
      (static_cast<double>(steps) * s.timestep * max_rate + 2) * s.testbed.numJoints()));
  r.captures.reserve(s.captures.size());
}

}  // namespace

long runSteps(const Scenario& s, const RunOptions& opt) {
  if (!(opt.max_duration > 0)) return s.steps;
  const double k = opt.max_duration / s.timestep;  // compared in double: no overflow
  if (k >= static_cast<double>(s.steps)) return s.steps;
  return std::max(1L, std::lround(k));
}

RunResult runSimulation(Simulation& sim, const RunOptions& opt) {
  const auto wall0 = std::chrono::steady_clock::now();
  const Scenario& s = sim.scenario();
  if (sim.totalSteps() < 0)
    throw std::invalid_argument("runSimulation needs a simulation opened from a scenario");
  const long steps = runSteps(s, opt);
  sim.endAfter(steps);
  const std::size_t warned0 = mujocoWarningCount();
  const int every = opt.state_every > 0 ? opt.state_every : s.outputs.state_every;
  StateSampler sampler(sim.model());

  RunResult r;
  r.state.columns = sampler.columns();
  const std::vector<std::string>& extra = sim.extraColumns();  // actuators, loops
  r.state.columns.insert(r.state.columns.end(), extra.begin(), extra.end());
  const int cols = r.state.cols();
  reserve(s, steps, every, cols, r);
  std::vector<double> row(static_cast<std::size_t>(cols), 0.0);
  CaptureScheduler captures(s);
  PadEdgeWatch pads(sim);
  ProgressBar bar(fmt::format("fssim run {}", s.name), steps, opt.progress && stderrIsTerminal());

  long k = sim.stepIndex();
  for (; k <= steps; ++k) {
    sim.updateDevices();
    logTelemetry(sim, r.telemetry);
    if (k % every == 0 || k == steps) {
      sampler.sample(sim.mj(), sim.data(), sim.time(), sim.outputTorques().data(), row.data());
      sim.sampleExtra(row.data() + sampler.cols());
      r.state.values.insert(r.state.values.end(), row.begin(), row.end());
      pads.check(sim);
    }
    captures.check(sim, k == steps, r.captures);
    if (k == steps) break;
    sim.integrate();
    if (sim.diverged()) {
      r.error = sim.error();
      ++k;
      break;
    }
    if ((k & 255) == 0) bar.update(k);
  }
  bar.finish();
  r.complete = r.error.empty();
  r.steps = std::min(k, steps);
  r.t_end = static_cast<double>(r.steps) * s.timestep;
  fillRunFigures(sim, sampler, pads, r);
  noteMujocoWarnings(warned0, r);
  r.control = control::makeReport(sim.baseActuators(), sim.control(), sim.data());
  r.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return r;
}

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  Simulation sim(std::make_shared<const Scenario>(s));
  RunResult r = runSimulation(sim, opt);
  r.out_dir = opt.out_dir.empty() ? s.outputs.dir : opt.out_dir;
  if (opt.write_files) r.files = writeRunOutputs(s, r, r.out_dir);
  return r;
}

}  // namespace fssim
