#include "fssim/devices/base_actuator_set.hpp"

#include <stdexcept>

namespace fssim::devices {

BaseActuatorSet::BaseActuatorSet(const CompiledModel& cm) {
  const BaseActuators& a = cm.testbed().base.actuators;
  if (!a.any()) throw std::invalid_argument("BaseActuatorSet: the testbed has no base actuators");
  const ModelIndex& ix = cm.index();
  const double dt = cm.timestep();
  const mjModel* m = cm.mj();
  base_body_ = ix.base_body;
  base_mass0_ = m->body_mass[base_body_];
  for (int j = 0; j < m->njnt; ++j) {
    if (m->jnt_bodyid[j] != base_body_) continue;
    const int dof = m->jnt_dofadr[j];
    if (m->jnt_type[j] == mjJNT_SLIDE) base_trans_dof_.push_back(dof);
    if (m->jnt_type[j] == mjJNT_FREE)
      for (int k = 0; k < 3; ++k) base_trans_dof_.push_back(dof + k);
  }
  if (a.thrusters.fitted()) {
    thrusters_ = ThrusterBank(a.thrusters, dt);
    thruster_act_ = ix.thruster_actuator;
    for (const Thruster& t : a.thrusters.units) columns_.push_back("thrust_" + t.name);
    columns_.emplace_back("propellant_used");
  }
  if (a.wheel.fitted) {
    wheel_ = WheelDrive(a.wheel, dt);
    wheel_ok_ = true;
    wheel_act_ = ix.wheel_actuator;
    wheel_dof_ = ix.wheel_dof;
    for (const char* c : {"wheel_speed", "wheel_torque", "wheel_torque_cmd"})
      columns_.emplace_back(c);
  }
}

void BaseActuatorSet::beforeStep(const mjModel*, mjData* d) {
  const double t = d->time;
  if (hasThrusters()) {
    thrusters_.step(t);
    for (std::size_t k = 0; k < thruster_act_.size(); ++k)
      d->ctrl[thruster_act_[k]] = thrusters_.thrust(static_cast<int>(k));
  }
  if (wheel_ok_) d->ctrl[wheel_act_] = wheel_.step(d->qvel[wheel_dof_]);
}

void BaseActuatorSet::spendGas(mjModel* m) const {
  if (!hasThrusters()) return;
  const double mass = base_mass0_ - thrusters_.propellantUsed();
  if (m->body_mass[base_body_] == mass) return;
  m->body_mass[base_body_] = mass;
  // As mj_setConst: each body's subtree mass.
  for (int i = 0; i < m->nbody; ++i) m->body_subtreemass[i] = m->body_mass[i];
  for (int i = m->nbody - 1; i > 0; --i)
    m->body_subtreemass[m->body_parentid[i]] += m->body_subtreemass[i];
  // A translation of the base moves its whole subtree: M0 = armature + subtree mass (the
  // rotations' M0 do not see a mass at the base CoM, on the base's joint axes).
  for (int dof : base_trans_dof_)
    m->dof_M0[dof] = m->dof_armature[dof] + m->body_subtreemass[base_body_];
}

void BaseActuatorSet::sample(const mjData* d, double* out) const {
  int c = 0;
  if (hasThrusters()) {
    for (int k = 0; k < thrusters_.count(); ++k) out[c++] = thrusters_.thrust(k);
    out[c++] = thrusters_.propellantUsed();
  }
  if (wheel_ok_) {
    out[c++] = d->qvel[wheel_dof_];
    out[c++] = wheel_.torque();
    out[c++] = wheel_.demanded();
  }
}

}  // namespace fssim::devices
