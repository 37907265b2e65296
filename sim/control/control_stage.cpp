#include "fssim/control/control_stage.hpp"

#include <cmath>

#include "fssim/control/ee_tracking.hpp"
#include "fssim/control/joint_tracking.hpp"
#include "fssim/control/station_keeping.hpp"

namespace fssim::control {

ControlStage::ControlStage(const ControlSpec& spec, const Scenario& s, const CompiledModel& cm)
    : dt_(cm.timestep()) {
  const int n = cm.numLinks();
  const ModelIndex& ix = cm.index();
  if (spec.mocap.fitted)
    mocap_ = std::make_unique<devices::MocapStream>(cm, s.devices.mocap, spec.mocap.rate_hz,
                                                    spec.mocap.latency, s.seed);
  const double mocap_rate = spec.mocap.fitted ? spec.mocap.rate_hz : 1.0;
  if (spec.station_keeping)
    loops_.push_back(std::make_unique<StationKeeping>(*spec.station_keeping, s, cm, mocap_rate));
  if (spec.joint_tracking)
    loops_.push_back(std::make_unique<JointTracking>(*spec.joint_tracking, s, ix.link_qpos));
  if (spec.end_effector) loops_.push_back(std::make_unique<EeTracking>(*spec.end_effector, s, cm));

  for (std::size_t j = 0; j < loops_.size(); ++j)
    if (!spec.station_keeping || j > 0) tick_order_.push_back(j);
  if (spec.station_keeping) tick_order_.push_back(0);  // loops_[0], after the arm's loops
  owned_ = loopLinks(spec, n);
  heard_.assign(static_cast<std::size_t>(n), HeardLink{});
  for (int i = 0; i < n; ++i) heard_[static_cast<std::size_t>(i)].position = s.q_initial[i];
  sent_.assign(static_cast<std::size_t>(n), 0.0);
  cmd_.qdot.assign(static_cast<std::size_t>(n), 0.0);
  cmd_.qdot_set.assign(static_cast<std::size_t>(n), 0);
  cmd_.qdot_motion.assign(static_cast<std::size_t>(n), std::nan(""));
  cmd_.thrust.assign(s.testbed.base.actuators.thrusters.units.size(), 0.0);
  send_order_.reserve(static_cast<std::size_t>(n));
  due_.assign(loops_.size(), 0);
  for (const auto& loop : loops_) {
    period_steps_.push_back(std::max(1L, std::lround(loop->period() / dt_)));
    column_offset_.push_back(static_cast<int>(columns_.size()));
    for (const std::string& c : loop->columns()) columns_.push_back(c);
  }
}

void ControlStage::update(long k, const mjModel* m, const mjData* d, devices::DeviceSet& dev,
                          devices::BaseActuatorSet* act) {
  const double t = d->time;
  if (mocap_) mocap_->update(m, d);
  Sensors s;
  s.t = t;
  s.mocap = mocap_ ? mocap_->latest() : nullptr;
  s.telemetry = heard_;
  s.sent = sent_;
  s.wheel_speed = act != nullptr ? act->wheelSpeed(d) : 0.0;
  for (const std::size_t j : tick_order_) {
    loops_[j]->sense(s);
    due_[j] = k % period_steps_[j] == 0;
    if (!due_[j]) continue;
    loops_[j]->tick(s, cmd_);
    // What the ground station sends, as it knows it (a later loop reads it, Sensors::sent).
    for (std::size_t i = 0; i < cmd_.qdot_set.size(); ++i) {
      if (!cmd_.qdot_set[i]) continue;
      sent_[i] = std::isnan(cmd_.qdot_motion[i]) ? cmd_.qdot[i] : cmd_.qdot_motion[i];
      cmd_.qdot_set[i] = 0;
      send_order_.push_back(static_cast<int>(i));  // within its reserve: no allocation
      cmd_.qdot_motion[i] = std::nan("");
    }
    if (act != nullptr && cmd_.thrust_set && act->hasThrusters()) act->demandThrust(cmd_.thrust);
    if (act != nullptr && cmd_.wheel_set && act->hasWheel())
      act->demandWheelTorque(cmd_.wheel_torque);
    cmd_.thrust_set = false;
    cmd_.wheel_set = false;
  }
  for (const std::size_t j : tick_order_)
    if (due_[j]) loops_[j]->complete(s, cmd_);
  // The joint commands go out in the order the loops set them.
  for (const int i : send_order_)
    dev.setVelocityCommand(i, cmd_.qdot[static_cast<std::size_t>(i)], t);
  send_order_.clear();
  for (const auto& loop : loops_) loop->observeTruth(t, m, d);
}

void ControlStage::receive(int link, double t_sent, double position, double velocity) {
  HeardLink& h = heard_[static_cast<std::size_t>(link)];
  if (t_sent <= h.t_sent) return;  // a reordered older datagram does not override a newer one
  h.t_sent = t_sent;
  h.position = position;
  h.velocity = velocity;
}

std::string ControlStage::divergence() const {
  for (const auto& loop : loops_) {
    std::string why = loop->divergence();
    if (!why.empty()) return why;
  }
  return "";
}

void ControlStage::sample(double* out) const {
  for (std::size_t j = 0; j < loops_.size(); ++j) loops_[j]->sample(out + column_offset_[j]);
}

}  // namespace fssim::control
