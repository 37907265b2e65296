#include "fssim/simulation/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/physics_step.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/simulation/vehicles.hpp"
#include "fssim/util/error.hpp"
#include "simulation/model_checks.hpp"

namespace fssim {

namespace {

// Slack when stepping to a time [s]: a time a whole number of steps away lands on its step.
constexpr double kTimeEps = 1e-9;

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

// The scenario a testbed opened on its own runs: no plan, no end.
std::shared_ptr<const Scenario> testbedScenario(const Testbed& tb, const TestbedOptions& o) {
  auto s = std::make_shared<Scenario>();
  s->name = tb.name;
  s->file = tb.source;
  s->testbed_file = tb.source;
  s->testbed = tb;
  s->bearing = o.bearing.value_or(tb.bearing);
  s->integrator = o.integrator;
  s->timestep = effectiveTimestep(tb, o.timestep);
  s->seed = o.seed;
  s->devices = o.devices;
  s->ground_rate_hz = o.ground_rate_hz > 0 ? o.ground_rate_hz
                      : tb.links.empty()   ? 10.0
                                           : tb.links.front().servo.firmware_rate_hz;
  const double ratio = 1.0 / (s->ground_rate_hz * s->timestep);
  s->steps_per_tick = std::max(1L, std::lround(ratio));
  if (std::abs(ratio - static_cast<double>(s->steps_per_tick)) > 1e-6 * ratio)
    throw std::invalid_argument(
        fmt::format("the ground-station period ({} s) is not a whole number of timesteps ({} s)",
                    1.0 / s->ground_rate_hz, s->timestep));
  const int n = tb.numJoints();
  if (o.q_initial.size() != 0 && o.q_initial.size() != n)
    throw std::invalid_argument(
        fmt::format("{} initial joint positions for {} links", o.q_initial.size(), n));
  s->q_initial = o.q_initial.size() == n ? o.q_initial : Eigen::VectorXd::Zero(n);
  s->base_initial = o.base_initial;
  s->plan = CommandPlan(n, {}, {});
  s->where.model = {"bearing", 0};
  s->where.timestep = {"timestep", 0};
  return s;
}

}  // namespace

std::unique_ptr<Simulation> Simulation::open(const std::filesystem::path& path,
                                             const OpenOptions& opt) {
  return std::make_unique<Simulation>(std::make_shared<const Scenario>(loadScenario(path)), opt);
}

Simulation::Simulation(std::shared_ptr<const Scenario> scenario, const OpenOptions& opt)
    : scenario_(std::move(scenario)), run_plan_(opt.run_plan) {
  total_steps_ = scenario_->steps;
  init(opt);
}

Simulation::Simulation(const Testbed& tb, const TestbedOptions& opt)
    : scenario_(testbedScenario(tb, opt)), run_plan_(false) {
  init({});
}

Simulation::~Simulation() = default;

void Simulation::init(const OpenOptions& opt) {
  const Scenario& s = *scenario_;
  cm_ = opt.shared_model ? checkSharedModel(s, opt.shared_model)
                         : compileScenarioModel(s, opt.min_offwidth, opt.min_offheight);
  rm_ = RunModel(cm_, opt.own_model || runNeedsOwnModel(s));
  d_.reset(mj_makeData(mj()));
  if (!d_) throw std::runtime_error("MuJoCo could not allocate the simulation's data");
  dt_ = cm_->timestep();
  makeDevices();
  checkScenarioAgainstModel(s, *cm_, *dev_);
  const int n = cm_->numLinks();
  tau_.assign(static_cast<std::size_t>(n), 0.0);
  ticks_seen_.assign(static_cast<std::size_t>(n), 0);
  // At most one datagram per link and firmware tick, plus what a channel held back.
  emitted_.reserve(static_cast<std::size_t>(n));
  received_.reserve(static_cast<std::size_t>(n) * (devices::UdpChannel::kCapacity + 1));
  const control::ControlSpec* cs = control::controlOf(s);
  gs_ = GroundStation(run_plan_ ? &s.plan : nullptr, s.q_initial, s.steps_per_tick, dt_,
                      cs ? control::loopLinks(*cs, cm_->numLinks()) : std::vector<char>{});
  setInitialState();
}

void Simulation::makeDevices() {
  dev_.reset();  // detaches the old devices' hook from d_ first
  const Scenario& s = *scenario_;
  dev_ = std::make_unique<devices::DeviceSet>(*cm_, s.devices, s.seed, s.devices_ctx, d_.get());
  // Base actuators when fitted, the scenario's closed loops when configured.
  ctl_.reset();
  act_.reset();
  if (cm_->testbed().base.actuators.any()) act_ = std::make_unique<devices::BaseActuatorSet>(*cm_);
  if (const control::ControlSpec* cs = control::controlOf(s))
    ctl_ = std::make_unique<control::ControlStage>(*cs, s, *cm_);
  cap_.reset();
  if (const CaptureSpec* cap = captureOf(s)) cap_ = std::make_unique<CaptureMonitor>(*cap, *cm_);
  extra_columns_.clear();
  if (act_) extra_columns_ = act_->columns();
  if (ctl_)
    extra_columns_.insert(extra_columns_.end(), ctl_->columns().begin(), ctl_->columns().end());
  if (cap_)
    for (const std::string& c : CaptureMonitor::columns()) extra_columns_.push_back(c);
}

// Initial state: base pose and joint positions, at rest; the vehicles at their pose and twist.
void Simulation::setInitialState() {
  const Scenario& s = *scenario_;
  const mjModel* m = mj();
  mjData* d = d_.get();
  const ModelIndex& ix = cm_->index();
  mj_resetData(m, d);
  const Eigen::Vector3d& b = s.base_initial;
  if (ix.free_base) {
    mjtNum* q = d->qpos + ix.base_qpos;
    q[0] = b.x();
    q[1] = b.y();
    q[2] = s.testbed.base.com_height;
    q[3] = std::cos(b.z() / 2);
    q[4] = 0.0;
    q[5] = 0.0;
    q[6] = std::sin(b.z() / 2);
  } else {
    for (int k = 0; k < 3; ++k) d->qpos[m->jnt_qposadr[ix.base_planar_joint[k]]] = b[k];
  }
  for (int i = 0; i < cm_->numLinks(); ++i) d->qpos[ix.link_qpos[i]] = s.q_initial[i];
  setVehicleInitialTwist(*cm_, d);  // their poses: the model's qpos0
  mj_forward(m, d);
}

void Simulation::reset() {
  rm_.restore();
  makeDevices();
  setInitialState();
  gs_.reset();
  k_ = 0;
  error_.clear();
  std::fill(tau_.begin(), tau_.end(), 0.0);
  std::fill(ticks_seen_.begin(), ticks_seen_.end(), 0);
  emitted_.clear();
  received_.clear();
}

void Simulation::endAfter(long steps) {
  if (steps < k_)
    throw std::invalid_argument(fmt::format(
        "steps = {} is before the current step {} (the run is past it; reset() to start again)",
        steps, k_));
  total_steps_ = total_steps_ < 0 ? steps : std::min(total_steps_, steps);
}

bool Simulation::loopCommands(int link) const { return ctl_ && ctl_->ownsLink(link); }

devices::Arrival Simulation::sendVelocityCommand(int link, double rad_per_s, int64_t tag) {
  if (link < 0 || link >= numLinks())
    throw std::out_of_range(fmt::format("link {} of a testbed with {} links", link, numLinks()));
  const Link& L = cm_->testbed().links[static_cast<std::size_t>(link)];
  const double limit = maxVelocityCommand(L.servo);
  if (!std::isfinite(rad_per_s))
    throw std::invalid_argument(fmt::format(
        "rad_per_s = {} for link {}: not finite (the link's command decoder refuses it)", rad_per_s,
        L.name));
  if (std::abs(rad_per_s) > limit)
    throw std::invalid_argument(
        fmt::format("rad_per_s = {} for link {}: beyond the driver's 32-bit velocity register "
                    "(|v| <= {:.2f} rad/s; the link's command decoder refuses it)",
                    rad_per_s, L.name, limit));
  return send(link, rad_per_s, time(), tag);
}

// One command from the ground station (the plan's or the caller's): to the firmware as the
// float32 on the wire, and noted for the closed loops as that same float32.
devices::Arrival Simulation::send(int link, double rad_per_s, double t, int64_t tag) {
  const devices::Arrival a = dev_->setVelocityCommand(link, rad_per_s, t, tag);
  if (ctl_) ctl_->noteSent(link, static_cast<double>(static_cast<float>(rad_per_s)));
  return a;
}

void Simulation::updateDevices() {
  if (diverged()) throw Error(ErrorKind::Diverged, "", 0, "", "the simulation diverged: " + error_);
  const double t = time();
  d_->time = t;
  const bool last = total_steps_ >= 0 && k_ >= total_steps_;
  dev_->clearEvents();
  if (gs_.tickAt(k_) && !last)
    for (int i = 0; i < numLinks(); ++i)
      if (gs_.plans(i)) send(i, gs_.command(i, t), t, -1);
  if (ctl_) ctl_->update(k_, mj(), d_.get(), *dev_, act_.get());
  dev_->beforeStep(mj(), d_.get());
  if (act_) act_->beforeStep(mj(), d_.get());
  for (int i = 0; i < numLinks(); ++i) tau_[static_cast<std::size_t>(i)] = dev_->outputTorque(i);
  collectTelemetry();
}

void Simulation::collectTelemetry() {
  emitted_.clear();
  received_.clear();
  const double t = time();
  for (int i = 0; i < numLinks(); ++i) {
    const devices::FirmwareState& fw = dev_->firmwareState(i);
    if (fw.ticks != ticks_seen_[static_cast<std::size_t>(i)]) {
      ticks_seen_[static_cast<std::size_t>(i)] = fw.ticks;
      emitted_.push_back({i, fw.t_tick, fw.last_packet});
    }
    devices::Telemetry tm;
    double t_sent = 0.0;
    while (dev_->receiveTelemetry(i, tm, &t_sent)) {
      received_.push_back({i, t_sent, t, tm});
      gs_.receive(i, tm.position);
      if (ctl_) ctl_->receive(i, t_sent, tm.position, tm.velocity);
    }
  }
}

void Simulation::integrate() {
  if (diverged()) throw Error(ErrorKind::Diverged, "", 0, "", "the simulation diverged: " + error_);
  if (finished()) throw std::logic_error("the scenario has ended");
  const mjModel* m = mj();
  mjData* d = d_.get();
  // d holds the forward pass of this state, so only the new controls are redone.
  stepAfterForward(m, d);
  ++k_;
  d->time = time();
  // The gas the thrusters spent over the step leaves the base before the new state's pass.
  if (act_ && rm_.owned()) act_->spendGas(rm_.mutableCopy());
  mj_forward(m, d);
  std::string why = divergence(m, d);
  if (why.empty() && ctl_) why = ctl_->divergence();  // a closed loop that failed
  if (!why.empty()) error_ = fmt::format("diverged at t = {} s: {}", d->time, why);
  // A latch at this step: its impulse before the next step (capture.hpp).
  if (cap_ && why.empty() && cap_->afterStep(rm_.mutableCopy(), d, d->time, tau_))
    applyLatchImpulse(mj(), d, cap_->weld());
}

void Simulation::step() {
  updateDevices();
  integrate();
}

long Simulation::stepsTo(double t) const {
  if (!std::isfinite(t)) throw std::invalid_argument(fmt::format("t = {} s is not finite", t));
  const long end = total_steps_ >= 0 ? total_steps_ : std::numeric_limits<long>::max();
  const double target = t - kTimeEps;
  const double x = target / dt_;
  if (x >= static_cast<double>(end)) return std::max(0L, end - k_);
  // The first k with k dt >= target, as time() computes k dt.
  long k = x <= 0.0 ? 0 : static_cast<long>(std::ceil(x));
  while (k > 0 && static_cast<double>(k - 1) * dt_ >= target) --k;
  while (static_cast<double>(k) * dt_ < target) ++k;
  return std::max(0L, std::min(k, end) - k_);
}

long Simulation::advanceTo(double t) {
  const long n = stepsTo(t);
  long done = 0;
  for (; done < n && !diverged(); ++done) step();
  return done;
}

BaseState Simulation::base() const {
  const mjModel* m = mj();
  const mjData* d = d_.get();
  const int b = cm_->index().base_body;
  BaseState s;
  for (int k = 0; k < 3; ++k) s.p_I_B[k] = d->xpos[3 * b + k];
  for (int k = 0; k < 4; ++k) s.quat_IB[k] = d->xquat[4 * b + k];
  const mjtNum* R = d->xmat + 9 * b;
  s.yaw = std::atan2(R[3], R[0]);
  mjtNum vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);  // [omega; v] at the base CoM, in I
  for (int k = 0; k < 3; ++k) {
    s.omega_I[k] = vel[k];
    s.v_I[k] = vel[3 + k];
  }
  return s;
}

devices::MocapSample Simulation::captureMocap() { return dev_->capture(mj(), d_.get()); }

void Simulation::captureMocap(devices::MocapSample& out) { dev_->capture(mj(), d_.get(), out); }

Eigen::Matrix<double, 6, 1> Simulation::momentum() const {
  Eigen::Vector3d P, L, c;
  systemMomentum(mj(), d_.get(), P, L, c);
  Eigen::Matrix<double, 6, 1> h;
  h << P, L;
  return h;
}

void Simulation::sampleExtra(double* out) const {
  if (act_) {
    act_->sample(d_.get(), out);
    out += act_->columns().size();
  }
  if (ctl_) {
    ctl_->sample(out);
    out += ctl_->columns().size();
  }
  if (cap_) cap_->sample(mj(), d_.get(), out);
}

Eigen::Vector3d Simulation::centerOfMass() const {
  Eigen::Vector3d P, L, c;
  systemMomentum(mj(), d_.get(), P, L, c);
  return c;
}

}  // namespace fssim
