#include "fssim/control/joint_tracking.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "control/delayed_gain.hpp"
#include "control/driver_feedforward.hpp"

namespace fssim::control {

namespace {
constexpr double kDeg = M_PI / 180.0;
constexpr double kTimeEps = 1e-9;
constexpr double kSpeedSlack = 1e-9;  // relative: a plan at exactly max_speed is accepted
}  // namespace

double ErrorStat::rms() const { return n > 0 ? std::sqrt(sum2 / static_cast<double>(n)) : 0.0; }

JointTracking::JointTracking(const JointTrackingSpec& spec, const Scenario& s,
                             const std::vector<int>& qpos)
    : spec_(spec), plan_(s.plan), q0_(s.q_initial), qpos_(qpos), h_(1.0 / s.ground_rate_hz) {
  for (const auto& L : s.testbed.links) names_.push_back(L.name);
  err_meas_.assign(spec_.links.size(), 0.0);
  motion_.assign(spec_.links.size(), 0.0);
  lead_before_.assign(s.testbed.links.size(), 0.0);
  requireStableDelayedGain(s, spec_.line, "control.joint_tracking.gain", spec_.gain, h_,
                           "telemetry");
  requireReachableSpeed(s);
  lead_ = std::make_unique<DriverFeedforward>(s, [this](double t, Eigen::VectorXd& q) {
    for (Eigen::Index i = 0; i < q.size(); ++i) q[i] = desired(static_cast<int>(i), t);
  });
}

JointTracking::~JointTracking() = default;

// The command is clamped to max_speed: a plan faster than that on a tracked link falls behind by
// (v - max_speed) per second until the abort, so it is refused before the run.
void JointTracking::requireReachableSpeed(const Scenario& s) const {
  for (const VelocitySegment& g : s.plan.segments()) {
    if (std::find(spec_.links.begin(), spec_.links.end(), g.link) == spec_.links.end()) continue;
    if (!(g.peakSpeed() > spec_.max_speed * (1.0 + kSpeedSlack))) continue;
    const ScenarioCommand* c =
        g.command >= 0 && g.command < static_cast<int>(s.commands.size()) ? &s.commands[g.command]
                                                                          : nullptr;
    throw InputError(
        s.file, spec_.line, "control.joint_tracking.max_speed_deg_s",
        fmt::format("the plan moves link '{}' at up to {:.4g} deg/s ({}), faster than the loop's "
                    "max_speed_deg_s {:.4g}: the link would fall behind until the abort; raise "
                    "max_speed_deg_s or slow the command",
                    names_[static_cast<std::size_t>(g.link)], g.peakSpeed() / kDeg,
                    c ? fmt::format("{} at line {}", c->type, c->line) : std::string("its plan"),
                    spec_.max_speed / kDeg));
  }
}

double JointTracking::desired(int i, double t) const { return q0_[i] + plan_.displacement(i, t); }

void JointTracking::tick(const Sensors& s, Commands& out) {
  const double t = s.t;
  t_tick_ = t;
  for (std::size_t j = 0; j < spec_.links.size(); ++j) {
    const int i = spec_.links[j];
    const HeardLink& hl = s.telemetry[static_cast<std::size_t>(i)];
    motion_[j] = (desired(i, t + h_) - desired(i, t)) / h_;
    double e = 0.0;
    if (hl.t_sent >= 0.0) e = desired(i, hl.t_sent) - hl.position;
    err_meas_[j] = e;
    meas_.add(e);
    out.qdot_set[static_cast<std::size_t>(i)] = 1;
    // The motion station keeping feeds forward is the plan's: the lead loads the driver, and
    // the correction answers a telemetry error a tick old (fed forward, it kept the joints and
    // the base in a 0.59 Hz, 0.29 deg oscillation).
    out.qdot_motion[static_cast<std::size_t>(i)] =
        std::clamp(motion_[j], -spec_.max_speed, spec_.max_speed);
  }
}

// The drivers' lead over the coming tick (driver_feedforward.hpp), from delta(t) to
// delta(t + h) with the base wrench station keeping has just commanded for it, on top of the
// plan's own motion.
void JointTracking::complete(const Sensors&, Commands& out) {
  for (int i : spec_.links) lead_before_[static_cast<std::size_t>(i)] = lead_->lead(i);
  const Eigen::Vector3d w(out.base_wrench[0], out.base_wrench[1], out.base_wrench[2]);
  lead_->advance(t_tick_, h_, out.base_wrench_set ? &w : nullptr);
  for (std::size_t j = 0; j < spec_.links.size(); ++j) {
    const int i = spec_.links[j];
    const double ff =
        motion_[j] + (lead_->lead(i) - lead_before_[static_cast<std::size_t>(i)]) / h_;
    out.qdot[static_cast<std::size_t>(i)] =
        std::clamp(ff + spec_.gain * err_meas_[j], -spec_.max_speed, spec_.max_speed);
  }
}

void JointTracking::observeTruth(double t, const mjModel*, const mjData* d) {
  if (t_tick_ < 0.0 || std::abs(t - t_tick_) > kTimeEps) return;  // at the ticks only
  for (int i : spec_.links) {
    const double e = d->qpos[qpos_[static_cast<std::size_t>(i)]] - desired(i, t);
    truth_.add(e);
    if (why_.empty() && std::abs(e) > spec_.abort_error)
      why_ = fmt::format(
          "joint tracking: link {} is {:.3g} deg off its trajectory (abort_error "
          "{:.3g} deg)",
          names_[static_cast<std::size_t>(i)], e / kDeg, spec_.abort_error / kDeg);
  }
}

ControllerReport JointTracking::report() const {
  ControllerReport r;
  r.name = name();
  r.figures = {{"gain_per_s", spec_.gain},
               {"rate_hz", 1.0 / h_},
               {"error_true_max_rad", truth_.max},
               {"error_true_rms_rad", truth_.rms()},
               {"error_telemetry_max_rad", meas_.max},
               {"error_telemetry_rms_rad", meas_.rms()}};
  r.errors = {{"joint error (true)", "error_true_max_rad", true, truth_.max, truth_.rms(),
               spec_.abort_error, "abort_error_deg"},
              {"joint error (telemetry)", "error_telemetry_max_rad", true, meas_.max, meas_.rms(),
               0.0, ""}};
  return r;
}

std::vector<std::string> JointTracking::columns() const {
  std::vector<std::string> c;
  for (int i : spec_.links) c.push_back("jt_err_" + names_[static_cast<std::size_t>(i)]);
  return c;
}

void JointTracking::sample(double* out) const {
  for (std::size_t j = 0; j < err_meas_.size(); ++j) out[j] = err_meas_[j];
}

}  // namespace fssim::control
