#include "fssim/simulation/run_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fssim/simulation/rule_events.hpp"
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

// Capture `c` (sized by its first fill) of the current state, in place.
void capture(Simulation& sim, bool at_rest, CaptureRecord& c) {
  c.t = sim.time();
  c.at_rest = at_rest;
  sim.captureMocap(c.mocap);
  c.mocap.t = c.t;
  c.q_reading = sim.groundStation().heardPositions();
  c.q_true.resize(static_cast<std::size_t>(sim.numLinks()));
  for (int i = 0; i < sim.numLinks(); ++i) c.q_true[static_cast<std::size_t>(i)] = sim.q(i);
}

}  // namespace

std::vector<std::string> eeColumns(const CompiledModel& cm) {
  std::vector<std::string> cols;
  for (int i : cm.index().leaf_link)
    for (const char* k : {"_ee_x", "_ee_y", "_ee_theta"})
      cols.push_back(cm.testbed().links[static_cast<std::size_t>(i)].name + k);
  return cols;
}

namespace {
// Telemetry records in `horizon` [s] at most (one datagram per link and firmware tick), and a
// margin: the open window's capacity.
std::size_t openWindow(const Scenario& s, double horizon) {
  double rate = 0.0;
  for (const auto& L : s.testbed.links) rate += L.servo.firmware_rate_hz;
  return static_cast<std::size_t>(std::ceil(rate * (horizon + 0.1))) + 64;
}
}  // namespace

RunRecorder::RunRecorder(const Simulation& sim, const RecorderOptions& o)
    : s_(sim.scenario()),
      o_(o),
      sampler_(sim.model()),
      truth_(sim.model(), devices::MocapConfig{}, 0),
      vehicles_(sim.model()),
      pads_(sim),
      open_(openWindow(s_, o.accept_horizon)),
      accepted_(static_cast<std::size_t>(s_.testbed.numJoints()), 0) {
  o_.state_every = std::max(1, o_.state_every);
  r_.state.columns = sampler_.columns();
  const std::vector<std::string> ee = eeColumns(sim.model());
  r_.state.columns.insert(r_.state.columns.end(), ee.begin(), ee.end());
  vehicle_col_ = r_.state.cols();
  const std::vector<std::string> vc = vehicleColumns(sim.model());
  r_.state.columns.insert(r_.state.columns.end(), vc.begin(), vc.end());
  truth_.capture(sim.mj(), sim.data(), pose_);  // sized once
  const std::vector<std::string>& extra = sim.extraColumns();  // actuators, loops
  r_.state.columns.insert(r_.state.columns.end(), extra.begin(), extra.end());
  row_.assign(static_cast<std::size_t>(r_.state.cols()), 0.0);
  figures_ = std::make_unique<RowFigures>(s_.testbed, sampler_, r_.state.cols());
  r_.captures.reserve(s_.captures.size());
  taken_.assign(s_.captures.size(), 0);
  pending_.resize(s_.captures.size());
  for (std::size_t c = 0; c < pending_.size(); ++c) {
    pending_[c].label = s_.captures[c].label;
    pending_[c].mocap.ee.reserve(pose_.ee.size());
    pending_[c].mocap.ee_names = pose_.ee_names;
    pending_[c].q_reading.reserve(static_cast<std::size_t>(sim.numLinks()));
    pending_[c].q_true.reserve(static_cast<std::size_t>(sim.numLinks()));
  }
  if (o_.sink) return;  // rows leave as they come: nothing grows with the run
  const auto steps = static_cast<std::size_t>(std::max(o_.expected_steps, 1L));
  r_.state.values.reserve((steps / static_cast<std::size_t>(o_.state_every) + 2) * row_.size());
  // At most one datagram per link and firmware tick.
  double max_rate = 0.0;
  for (const auto& L : s_.testbed.links) max_rate = std::max(max_rate, L.servo.firmware_rate_hz);
  r_.telemetry.reserve(static_cast<std::size_t>(
      (static_cast<double>(steps) * sim.timestep() * max_rate + 2) * s_.testbed.numJoints()));
  // At most a refusal and a stop per link and tick.
  r_.rule_events.reserve(2 * r_.telemetry.capacity());
}

RunRecorder::~RunRecorder() = default;

void RunRecorder::afterUpdate(Simulation& sim, bool final) {
  logTelemetry(sim);
  // The rule's events for fssim run's renders; a streamed recording (the twin) renders nothing
  // from them and keeps nothing that grows with the run.
  if (!o_.sink)
    for (const devices::CommandEvent& e : sim.commandEvents())
      if (isRuleEvent(e)) r_.rule_events.push_back(e);
  if (sim.stepIndex() % o_.state_every == 0 || final) {
    sampler_.sample(sim.mj(), sim.data(), sim.time(), sim.outputTorques().data(), row_.data());
    double* out = row_.data() + sampler_.cols();
    truth_.capture(sim.mj(), sim.data(), pose_);
    for (const devices::Pose2& p : pose_.ee) {
      *out++ = p.x;
      *out++ = p.y;
      *out++ = p.theta;
    }
    vehicles_.sample(sim.mj(), sim.data(), out);
    out += vehicles_.cols();
    sim.sampleExtra(out);
    figures_->add(row_);
    if (o_.sink) {
      o_.sink->stateRow(row_);
      ++r_.streamed_state_rows;
    } else {
      r_.state.values.insert(r_.state.values.end(), row_.begin(), row_.end());
    }
    pads_.check(sim);
    if (hook_) hook_(row_);
  }
  checkCaptures(sim, final);
}

// Every emitted datagram, marked when it reaches the ground station; the records that became
// final leave the open window.
void RunRecorder::logTelemetry(const Simulation& sim) {
  for (const EmittedTelemetry& e : sim.emittedTelemetry()) {
    TelemetryRecord tr;
    tr.t = e.t_sent;
    tr.link = e.link;
    tr.position = readFloatLE(e.bytes.data());
    tr.velocity = readFloatLE(e.bytes.data() + 4);
    tr.torque = readFloatLE(e.bytes.data() + 8);
    tr.checksum = readFloatLE(e.bytes.data() + 12);
    if (open_.full()) closeTelemetry(sim.time());
    if (open_.full()) closeOldest();  // it leaves as it is
    open_.push(tr);
  }
  if (o_.accept_on_arrival)
    for (const ReceivedTelemetry& rx : sim.receivedTelemetry()) {
      const int64_t i = telemetryRecord(rx.link, rx.t_sent);
      if (i >= 0) markAccepted(i, rx.t_received);
    }
  closeTelemetry(sim.time());
}

// The oldest open records final at time t leave the window, in emission order.
void RunRecorder::closeTelemetry(double t) {
  while (!open_.empty() && (open_.front().accepted || open_.front().t < t - o_.accept_horizon))
    closeOldest();
}

void RunRecorder::closeOldest() {
  const TelemetryRecord& rec = open_.front();
  if (rec.accepted) ++accepted_[static_cast<std::size_t>(rec.link)];
  if (o_.sink) {
    o_.sink->telemetryRow(rec);
    ++r_.streamed_telemetry_rows;
  } else {
    r_.telemetry.push_back(rec);
  }
  open_.popFront();
}

int64_t RunRecorder::telemetryRecord(int link, double t_sent) const {
  // Records are in time order and a datagram arrives at most a few ticks late.
  for (int64_t j = open_.endSeq(); j-- > open_.firstSeq();) {
    const TelemetryRecord& rec = *open_.find(j);
    if (rec.t < t_sent) break;
    if (rec.link == link && rec.t == t_sent && !rec.accepted) return j;
  }
  return -1;
}

void RunRecorder::markAccepted(int64_t i, double t) {
  TelemetryRecord* rec = open_.find(i);
  if (rec == nullptr || rec->accepted) return;
  rec->accepted = true;
  rec->t_received = t;
}

// Captures: requests in time order; rest requests wait for the rest criteria.
void RunRecorder::checkCaptures(Simulation& sim, bool final) {
  if (next_capture_ >= s_.captures.size()) return;
  const double t = sim.time();
  const bool at_rest = devices::Mocap::atRest(sim.mj(), sim.data(), s_.rest.qvel_tol);
  if (!at_rest)
    rest_since_ = -1.0;
  else if (rest_since_ < 0)
    rest_since_ = t;
  for (std::size_t c = next_capture_; c < s_.captures.size(); ++c) {
    const CaptureRequest& req = s_.captures[c];
    if (req.t > t + 1e-9) break;
    if (taken_[c]) continue;
    bool take = false, rest_ok = at_rest;
    if (req.trigger == CaptureRequest::Trigger::Time) {
      take = true;
    } else if (rest_since_ >= 0 && t - std::max(rest_since_, req.t) >= s_.rest.hold - 1e-12) {
      take = true;
    } else if (t - req.t >= s_.rest.timeout || final) {
      take = true;
      rest_ok = false;
    }
    if (take) {
      capture(sim, rest_ok, pending_[c]);
      r_.captures.push_back(std::move(pending_[c]));
      if (o_.sink) o_.sink->captureRow(r_.captures.back());
      taken_[c] = 1;
    }
  }
  while (next_capture_ < s_.captures.size() && taken_[next_capture_]) ++next_capture_;
}

void RunRecorder::finish(const Simulation& sim, const std::string& error,
                         const MujocoWarningScope& warnings) {
  r_.error = error;
  r_.complete = error.empty();
  r_.steps = sim.stepIndex();
  r_.t_end = static_cast<double>(r_.steps) * s_.timestep;
  while (!open_.empty()) closeOldest();
  fillRunFigures(sim, *figures_, pads_, accepted_, r_);
  if (figures_->rows() > 0)
    r_.vehicles = vehicleSummaries(s_.testbed, figures_->first(), figures_->last(), vehicle_col_);
  r_.mujoco_warnings = warnings.count();
  r_.first_mujoco_warning = warnings.first();
  r_.control = control::makeReport(sim.baseActuators(), sim.control(), sim.data());
  if (sim.capture()) r_.capture = sim.capture()->resultAtEnd(sim.time());
}

}  // namespace fssim
