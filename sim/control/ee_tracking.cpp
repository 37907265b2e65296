#include "fssim/control/ee_tracking.hpp"

#include <fmt/format.h>

#include <cmath>

#include "control/delayed_gain.hpp"
#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::control {

namespace {
constexpr double kTimeEps = 1e-9;
double wrap(double a) { return std::remainder(a, 2.0 * M_PI); }
}  // namespace

EeTracking::EeTracking(const EeTrackingSpec& spec, const Scenario& s, const CompiledModel& cm)
    : spec_(spec), h_(1.0 / s.ground_rate_hz) {
  const Testbed& tb = s.testbed;
  requireStableDelayedGain(s, spec_.line, "control.end_effector.gain", spec_.gain, h_,
                           "measurement");
  const ModelIndex& ix = cm.index();
  for (std::size_t k = 0; k < ix.leaf_link.size(); ++k)
    if (ix.leaf_link[k] == spec_.link) leaf_ = static_cast<int>(k);
  ee_site_ = ix.ee_site[static_cast<std::size_t>(leaf_)];
  base_body_ = ix.base_body;
  marker_ = tb.base.marker;
  z_ = tb.base.com_height;
  model_ = std::make_unique<dyn::Model>(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  ws_ = std::make_unique<dyn::Workspace>(*model_);
  q_ = s.q_initial;
  law_ = std::make_unique<ResolvedRate>(*model_, tb, spec_, s.q_initial);
  // The line from the end effector at the scenario's initial state.
  line_ = lineOf(spec_, s);
  yaw_hold_ = spec_.base_yaw.value_or(s.base_initial.z());
}

EeTracking::~EeTracking() = default;

bool EeTracking::inWindow(double t) const {
  return t >= spec_.start - kTimeEps && t <= spec_.start + spec_.duration + spec_.settle + kTimeEps;
}

dyn::BasePose EeTracking::basePose(const devices::MocapSample& f) const {
  const double yaw = f.base.theta;
  const double c = std::cos(yaw), sn = std::sin(yaw);
  const double x = f.base.x - (c * marker_.x() - sn * marker_.y());
  const double y = f.base.y - (sn * marker_.x() + c * marker_.y());
  return dyn::planarPose(x, y, yaw, z_);
}

void EeTracking::sense(const Sensors& s) {
  if (s.mocap == nullptr || s.mocap->t <= t_frame_ + kTimeEps) return;
  t_frame_ = s.mocap->t;
  if (!inWindow(t_frame_) || !spec_.mocap_sensor) return;
  const devices::Pose2& e = s.mocap->ee[static_cast<std::size_t>(leaf_)];
  err_mocap_ = (Eigen::Vector2d(e.x, e.y) - reference(t_frame_)).norm();
  mocap_.add(err_mocap_);
}

void EeTracking::tick(const Sensors& s, Commands& out) {
  const double t = s.t;
  for (int l : spec_.links) {
    out.qdot[static_cast<std::size_t>(l)] = 0.0;
    out.qdot_set[static_cast<std::size_t>(l)] = 1;
  }
  if (s.mocap == nullptr || t < spec_.start - kTimeEps) return;
  // Configuration: joints from telemetry, base from the motion capture. The telemetry is up to a tick old: carried forward to now with the rate the ground
  // station itself sent since (its own knowledge, not a measurement).
  for (std::size_t i = 0; i < s.telemetry.size(); ++i) {
    const HeardLink& hl = s.telemetry[i];
    const double age = hl.t_sent >= 0.0 ? std::max(0.0, t - hl.t_sent) : 0.0;
    q_[static_cast<Eigen::Index>(i)] = hl.position + age * s.sent[i];
  }
  dyn::forwardKinematics(*model_, basePose(*s.mocap), q_, *ws_);
  dyn::massMatrix(*model_, *ws_);
  const double len = model_->links[static_cast<std::size_t>(spec_.link)].length;
  const Eigen::Vector3d p_L(len, 0, 0);
  // Measured end effector and its time.
  Eigen::Vector2d x_m;
  double t_m = 0.0;
  if (spec_.mocap_sensor) {
    const devices::Pose2& e = s.mocap->ee[static_cast<std::size_t>(leaf_)];
    x_m << e.x, e.y;
    t_m = s.mocap->t;
  } else {
    x_m = dyn::pointPosition(*ws_, spec_.link + 1, p_L).head<2>();
    t_m = t;  // the joints carried forward to now
  }
  Eigen::Vector3d v;
  v.head<2>() = (reference(t + h_) - reference(t)) / h_ + spec_.gain * (reference(t_m) - x_m);
  v[2] = spec_.base_yaw_gain * wrap(yaw_hold_ - s.mocap->base.theta);
  const RateStep& r = law_->step(*ws_, q_, v);
  sigma_min_ = std::min(sigma_min_, r.sigma_min);
  if (r.task_scaled) ++speed_limited_ticks_;
  if (r.null_scale < 1.0) ++null_scaled_ticks_;
  if (r.sigma_min < spec_.damping_threshold) ++damped_ticks_;
  for (std::size_t j = 0; j < spec_.links.size(); ++j)
    out.qdot[static_cast<std::size_t>(spec_.links[j])] = law_->qdot()[static_cast<Eigen::Index>(j)];
}

void EeTracking::observeTruth(double t, const mjModel*, const mjData* d) {
  const mjtNum* pb = d->xpos + 3 * base_body_;
  const mjtNum* R = d->xmat + 9 * base_body_;
  const double yaw = std::atan2(R[3], R[0]);
  ref_ = reference(t);
  if (!inWindow(t)) return;
  if (!have_base0_) {
    base0_ << pb[0], pb[1], yaw;
    have_base0_ = true;
  }
  base_shift_max_ = std::max(base_shift_max_, std::hypot(pb[0] - base0_.x(), pb[1] - base0_.y()));
  base_yaw_max_ = std::max(base_yaw_max_, std::abs(wrap(yaw - base0_.z())));
  const mjtNum* e = d->site_xpos + 3 * ee_site_;
  err_true_ = (Eigen::Vector2d(e[0], e[1]) - ref_).norm();
  truth_.add(err_true_);
  if (why_.empty() && err_true_ > spec_.abort_error)
    why_ = fmt::format(
        "end-effector loop: the end effector is {:.4g} m off its line (abort_error "
        "{:.4g} m): the loop does not hold it",
        err_true_, spec_.abort_error);
}

ControllerReport EeTracking::report() const {
  ControllerReport r;
  r.name = name();
  r.figures = {{"rate_hz", 1.0 / h_},
               {"gain_per_s", spec_.gain},
               {"line_length_m", spec_.delta.norm()},
               {"line_duration_s", spec_.duration},
               {"error_true_max_m", truth_.max},
               {"error_true_rms_m", truth_.rms()},
               {"error_mocap_max_m", mocap_.max},
               {"error_mocap_rms_m", mocap_.rms()},
               {"base_shift_max_m", base_shift_max_},
               {"base_rotation_max_rad", base_yaw_max_},
               {"speed_limited_ticks", static_cast<double>(speed_limited_ticks_)},
               {"null_space_scaled_ticks", static_cast<double>(null_scaled_ticks_)},
               {"damped_ticks", static_cast<double>(damped_ticks_)},
               {"sigma_min", std::isfinite(sigma_min_) ? sigma_min_ : 0.0}};
  r.errors = {{"error (true)", "error_true_max_m", false, truth_.max, truth_.rms(),
               spec_.abort_error, "abort_error"},
              {"error (mocap)", "error_mocap_max_m", false, mocap_.max, mocap_.rms(), 0.0, ""},
              {"base shift", "base_shift_max_m", false, base_shift_max_, -1.0, 0.0, ""},
              {"base rotation", "base_rotation_max_rad", true, base_yaw_max_, -1.0, 0.0, ""}};
  if (spec_.hold_base_yaw) r.notes.push_back("base yaw held through the arm's redundancy");
  if (!spec_.mocap_sensor) r.notes.push_back("end effector measured through the model (telemetry)");
  return r;
}

std::vector<std::string> EeTracking::columns() const {
  return {"ee_ref_x", "ee_ref_y", "ee_err_mocap", "ee_err_true"};
}

void EeTracking::sample(double* out) const {
  out[0] = ref_.x();
  out[1] = ref_.y();
  out[2] = err_mocap_;
  out[3] = err_true_;
}

}  // namespace fssim::control
