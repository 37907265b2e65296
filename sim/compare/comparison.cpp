#include "fssim/compare/comparison.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>

#include "fssim/compare/actuator_inputs.hpp"
#include "fssim/compare/disturbance_wrenches.hpp"
#include "fssim/devices/disturbances.hpp"
#include "fssim/dynamics/drift.hpp"
#include "fssim/dynamics/model.hpp"
#include "fssim/dynamics/thruster_wrenches.hpp"

namespace fssim::compare {

namespace {

constexpr double kDeg = M_PI / 180.0;
// Slack when matching times that are whole numbers of timesteps [s].
constexpr double kTimeTol = 1e-9;

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

// The recorded run as the comparison needs it.
struct Recording {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> sim;  // x, y, yaw
  std::vector<dyn::BasePose> pose;
  std::vector<dyn::Vec6> twist;  // [omega; v] at the base CoM, in I
  Eigen::MatrixXd q, qdot;       // n x K

  // Row whose time is `t` (nearest).
  int row(double time) const {
    const auto it = std::lower_bound(t.begin(), t.end(), time - kTimeTol);
    if (it == t.end()) return static_cast<int>(t.size()) - 1;
    int k = static_cast<int>(it - t.begin());
    if (k > 0 && std::abs(t[k - 1] - time) < std::abs(t[k] - time)) --k;
    return k;
  }
};

Recording readRecording(const Scenario& s, const RunResult& r, dyn::BaseDof dof) {
  const StateSamples& st = r.state;
  const int rows = st.rows();
  if (rows < 2) throw std::invalid_argument("compare: the run recorded fewer than 2 state rows");
  const int n = s.testbed.numJoints();
  const int ct = st.column("t"), cx = st.column("base_x"), cy = st.column("base_y"),
            cz = st.column("base_z"), cqw = st.column("base_qw"), cyaw = st.column("base_yaw"),
            cw = st.column("base_wx"), cv = st.column("base_vx");
  std::vector<int> cq(n), cqd(n);
  for (int i = 0; i < n; ++i) {
    cq[i] = st.column("q_" + s.testbed.links[i].name);
    cqd[i] = st.column("qdot_" + s.testbed.links[i].name);
  }
  // One row per physics step: consecutive times one timestep apart.
  for (int k = 1; k < rows; ++k) {
    const double gap = st.at(k, ct) - st.at(k - 1, ct);
    if (std::abs(gap - s.timestep) > kTimeTol)
      throw std::invalid_argument(fmt::format(
          "compare: state rows {} s apart at t = {} s; the comparison needs one row per "
          "physics step ({} s, outputs.state_every = 1)",
          gap, st.at(k - 1, ct), s.timestep));
  }
  Recording rec;
  rec.t.resize(rows);
  rec.sim.resize(rows);
  rec.pose.resize(rows);
  rec.twist.resize(rows);
  rec.q.resize(n, rows);
  rec.qdot.resize(n, rows);
  for (int k = 0; k < rows; ++k) {
    rec.t[k] = st.at(k, ct);
    const double yaw = st.at(k, cyaw);
    rec.sim[k] = Eigen::Vector3d(st.at(k, cx), st.at(k, cy), yaw);
    if (dof == dyn::BaseDof::Planar) {
      rec.pose[k] = dyn::planarPose(st.at(k, cx), st.at(k, cy), yaw, st.at(k, cz));
    } else {
      rec.pose[k].p_I_B = Eigen::Vector3d(st.at(k, cx), st.at(k, cy), st.at(k, cz));
      rec.pose[k].R_IB =
          Eigen::Quaterniond(st.at(k, cqw), st.at(k, cqw + 1), st.at(k, cqw + 2), st.at(k, cqw + 3))
              .normalized()
              .toRotationMatrix();
    }
    for (int j = 0; j < 3; ++j) {
      rec.twist[k][j] = st.at(k, cw + j);
      rec.twist[k][3 + j] = st.at(k, cv + j);
    }
    for (int i = 0; i < n; ++i) {
      rec.q(i, k) = st.at(k, cq[i]);
      rec.qdot(i, k) = st.at(k, cqd[i]);
    }
  }
  return rec;
}

Eigen::Vector3d poseOf(const dyn::DriftSample& d) {
  return Eigen::Vector3d(d.pose.p_I_B.x(), d.pose.p_I_B.y(), d.yaw);
}

// Error statistics of predictions `pred` against rows [i0, i0 + pred.size()) of the recording.
ErrorStats errorStats(const std::vector<Eigen::Vector3d>& pred, const Recording& rec, int i0) {
  ErrorStats e;
  for (std::size_t k = 0; k < pred.size(); ++k) {
    const Eigen::Vector3d& s = rec.sim[static_cast<std::size_t>(i0) + k];
    const double dx = pred[k].x() - s.x(), dy = pred[k].y() - s.y();
    const double dyaw = wrapAngle(pred[k].z() - s.z());
    e.max_pos = std::max(e.max_pos, std::hypot(dx, dy));
    e.max_yaw = std::max(e.max_yaw, std::abs(dyaw));
    if (k + 1 == pred.size()) {
      e.final_x = dx;
      e.final_y = dy;
      e.final_yaw = dyaw;
      e.final_pos = std::hypot(dx, dy);
    }
  }
  return e;
}

std::string commandLabel(const Scenario& s, const ScenarioCommand& c) {
  std::string links;
  for (int l : c.links)
    links += (links.empty() ? "" : ",") + s.testbed.links[static_cast<std::size_t>(l)].name;
  if (c.type == "move") return fmt::format("move {} to {:.6g} deg", links, c.q_to / kDeg);
  return fmt::format("{} {}", c.type, links);
}

// Everything that predicts base poses from a start state over a run of sample times. With
// the recorded actuators (`act`) it owns its model (spinModel(): its base mass falls as the
// gas is spent) and advances one physics step at a time, each step's thrusts, wheel torque and
// base mass held as the simulation held them (actuator_inputs.hpp).
class Predictor {
 public:
  Predictor(std::string name, const Scenario& s, const dyn::Model& shared,
            const dyn::JointTrajectory& traj, dyn::BaseDof dof, const CompareOptions& opt,
            dyn::AttitudeMode mode, const devices::DisturbanceModel* dist,
            const RecordedActuators* act)
      : name_(std::move(name)), frozen_(mode == dyn::AttitudeMode::Frozen), act_(act) {
    dyn::DriftOptions o;
    o.dof = dof;
    o.attitude = mode;
    o.ode = opt.ode;
    dyn::DriftTerms terms;
    if (act_ != nullptr) {
      own_ = std::make_unique<dyn::Model>(spinModel(s.testbed, shared.gravity_I));
      base_mass_ = own_->base_mass;
      const BaseActuators& a = s.testbed.base.actuators;
      if (act_->thrusters()) {
        thr_ = std::make_unique<dyn::ThrusterWrenches>(a.thrusters);
        terms.wrenches.push_back(thr_.get());
      }
      if (act_->wheel()) {
        spin_ = std::make_unique<RotorSpin>(a.wheel.inertia);
        terms.internal = spin_.get();
      }
    }
    const dyn::Model& m = own_ ? *own_ : shared;
    if (dist != nullptr) {
      wrenches_ = std::make_unique<DisturbanceWrenches>(*dist, m);
      terms.wrenches.push_back(wrenches_.get());
    }
    prop_ = std::make_unique<dyn::DriftPropagator>(m, traj, o, std::move(terms));
  }
  const std::string& name() const { return name_; }
  bool frozen() const { return frozen_; }

  // Momentum of the simulated state at row k, as this predictor's model sees it (the rotor's
  // spin and the base mass of that row).
  dyn::Vec6 momentum(const Recording& rec, int k) {
    if (act_ != nullptr) {
      const double h_s = spin_ ? spin_->absoluteSpin(rec.pose[k].R_IB, rec.twist[k],
                                                     act_->wheelSpeed(k))
                               : 0.0;
      holdStep(rec, k, h_s);
    }
    return prop_->momentum(rec.t[static_cast<std::size_t>(k)], rec.pose[k], rec.twist[k]);
  }

  // Predictions at rec.t[i0..i1] from `pose0`, `yaw0`, momentum `h` at rec.t[i0] (as
  // momentum(rec, i0) left the actuators); `h` is updated to the momentum at rec.t[i1].
  std::vector<dyn::DriftSample> run(const Recording& rec, int i0, int i1,
                                    const dyn::BasePose& pose0, double yaw0, dyn::Vec6& h) {
    std::vector<dyn::DriftSample> out;
    if (act_ == nullptr) {
      const std::vector<double> times(rec.t.begin() + i0, rec.t.begin() + i1 + 1);
      out = prop_->run(rec.t[i0], pose0, yaw0, h, times);
    } else {
      out = actuatedRun(rec, i0, i1, pose0, yaw0, h);
    }
    h = out.back().h_O;
    return out;
  }

 private:
  // Step k's thrusts, wheel torque (rotor spin h_s at t_k) and base mass.
  void holdStep(const Recording& rec, int k, double h_s) {
    setBaseMass(*own_, base_mass_ - act_->spentBefore(k));
    if (thr_) thr_->setThrust(act_->thrust(k));
    if (spin_) spin_->setStep(rec.t[static_cast<std::size_t>(k)], h_s, act_->wheelTorque(k));
  }

  // One step at a time; where the base lost gas at a step's start, the momentum loses what
  // the gas carried (the base velocity is continuous) and the propagation restarts there.
  std::vector<dyn::DriftSample> actuatedRun(const Recording& rec, int i0, int i1,
                                            const dyn::BasePose& pose0, double yaw0,
                                            const dyn::Vec6& h) {
    std::vector<dyn::DriftSample> out;
    out.reserve(static_cast<std::size_t>(i1 - i0 + 1));
    prop_->start(rec.t[i0], pose0, yaw0, h);
    out.push_back(prop_->advance(rec.t[i0]));
    for (int k = i0; k < i1; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (k > i0) {
        const double m_before = own_->base_mass;
        holdStep(rec, k, spin_ ? spin_->spin(rec.t[ks]) : 0.0);
        const double dm = m_before - own_->base_mass;
        if (dm != 0.0) {
          const dyn::DriftSample& s = out.back();
          prop_->start(rec.t[ks], s.pose, s.yaw,
                       spendGas(s.h_O, dm, s.pose.p_I_B, s.t0.tail<3>()));
        }
      }
      out.push_back(prop_->advance(rec.t[ks + 1]));
    }
    return out;
  }

  std::string name_;
  bool frozen_ = false;
  const RecordedActuators* act_ = nullptr;
  std::unique_ptr<dyn::Model> own_;  // with actuators: the base mass falls
  double base_mass_ = 0.0;           // own_'s full-tank base mass [kg]
  std::unique_ptr<dyn::ThrusterWrenches> thr_;
  std::unique_ptr<RotorSpin> spin_;
  std::unique_ptr<DisturbanceWrenches> wrenches_;  // the informed prediction's disturbances
  std::unique_ptr<dyn::DriftPropagator> prop_;
};

}  // namespace

int Comparison::track(const std::string& name) const {
  for (std::size_t i = 0; i < tracks.size(); ++i)
    if (tracks[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<Maneuver> maneuverWindows(const Scenario& s, double t_end) {
  std::vector<int> order(s.commands.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return s.commands[a].t0 < s.commands[b].t0; });
  std::vector<Maneuver> out;
  double group_end = -1.0;
  for (int c : order) {
    const ScenarioCommand& cmd = s.commands[static_cast<std::size_t>(c)];
    if (cmd.t0 >= t_end - kTimeTol) break;  // starts after a shortened run ended
    if (!out.empty() && cmd.t0 < group_end - kTimeTol) {
      // Overlaps the current maneuver: joins it.
      Maneuver& m = out.back();
      m.commands.push_back(c);
      m.label += " + " + commandLabel(s, cmd);
      group_end = std::max(group_end, cmd.t1);
      continue;
    }
    if (!out.empty()) out.back().t1 = cmd.t0;
    Maneuver m;
    m.commands = {c};
    m.label = commandLabel(s, cmd);
    m.t0 = cmd.t0;
    out.push_back(m);
    group_end = cmd.t1;
  }
  if (!out.empty()) out.back().t1 = t_end;
  return out;
}

RunResult runForComparison(Simulation& sim, double max_duration, bool progress) {
  RunOptions ro;
  ro.write_files = false;
  ro.progress = progress;
  ro.max_duration = max_duration;
  ro.state_every = 1;
  return runSimulation(sim, ro);
}

RunResult runForComparison(const Scenario& s, double max_duration, bool progress) {
  Simulation sim(std::make_shared<const Scenario>(s));
  return runForComparison(sim, max_duration, progress);
}

namespace {

// The whole run from the simulated state at t = 0, in pieces split at the maneuver starts
// (the frozen attitude is taken afresh at each; the others carry their state on).
Track wholeRun(Predictor& p, const Recording& rec, const std::vector<int>& starts) {
  const int K = static_cast<int>(rec.t.size());
  Track tr;
  tr.name = p.name();
  tr.pose.reserve(static_cast<std::size_t>(K));
  std::vector<int> cuts = {0};
  if (p.frozen())
    for (int k : starts)
      if (k > cuts.back()) cuts.push_back(k);
  cuts.push_back(K - 1);
  dyn::Vec6 h = p.momentum(rec, 0);
  dyn::BasePose pose = rec.pose[0];
  double yaw = rec.sim[0].z();
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const std::vector<dyn::DriftSample> seg = p.run(rec, cuts[c], cuts[c + 1], pose, yaw, h);
    for (std::size_t j = tr.pose.empty() ? 0 : 1; j < seg.size(); ++j)
      tr.pose.push_back(poseOf(seg[j]));
    pose = seg.back().pose;
    yaw = seg.back().yaw;
  }
  // The 6-DOF yaw is atan2's: continue it like the simulated one.
  for (std::size_t k = 1; k < tr.pose.size(); ++k)
    tr.pose[k].z() = tr.pose[k - 1].z() + wrapAngle(tr.pose[k].z() - tr.pose[k - 1].z());
  tr.error = errorStats(tr.pose, rec, 0);
  return tr;
}

// One maneuver [rows i0, i1] from the simulated state at its start.
ManeuverPrediction oneManeuver(Predictor& p, const Recording& rec, int i0, int i1, Maneuver& m) {
  ManeuverPrediction mp;
  mp.name = p.name();
  if (i1 <= i0) return mp;
  dyn::Vec6 hm = p.momentum(rec, i0);
  const std::vector<dyn::DriftSample> seg = p.run(rec, i0, i1, rec.pose[i0], rec.sim[i0].z(), hm);
  std::vector<Eigen::Vector3d> poses;
  poses.reserve(seg.size());
  for (const auto& d : seg) poses.push_back(poseOf(d));
  for (std::size_t k = 1; k < poses.size(); ++k)
    poses[k].z() = poses[k - 1].z() + wrapAngle(poses[k].z() - poses[k - 1].z());
  mp.drift = poses.back() - poses.front();
  mp.error = errorStats(poses, rec, i0);
  m.sim_drift = rec.sim[i1] - rec.sim[i0];
  return mp;
}

// Each prediction's error at the capture instants.
void compareCaptures(const RunResult& r, const Recording& rec, Comparison& out) {
  for (const CaptureRecord& c : r.captures) {
    CaptureComparison cc;
    cc.t = c.t;
    cc.label = c.label;
    const int k = rec.row(c.t);
    cc.sim = rec.sim[k];
    for (const Track& tr : out.tracks) {
      Eigen::Vector3d e = tr.pose[k] - rec.sim[k];
      e.z() = wrapAngle(e.z());
      cc.error.push_back(e);
    }
    out.captures.push_back(std::move(cc));
  }
}

}  // namespace

Comparison compareRun(const Scenario& s, const RunResult& r, const CompareOptions& opt) {
  const dyn::BaseDof dof =
      s.bearing == BearingModel::Free ? dyn::BaseDof::Full : dyn::BaseDof::Planar;
  const Recording rec = readRecording(s, r, dof);
  const dyn::Model model(s.testbed, dyn::gravityFor(s.testbed, s.bearing));
  const dyn::HermiteTrajectory traj(rec.t, rec.q, rec.qdot);

  Comparison out;
  out.scenario = s.name;
  out.file = s.file;
  out.testbed = s.testbed.name;
  out.bearing = toString(s.bearing);
  out.integrator = toString(s.integrator);
  out.timestep = s.timestep;
  out.t_end = rec.t.back();
  out.complete = r.complete;
  out.t = rec.t;
  out.sim = rec.sim;
  out.sim_drift = rec.sim.back() - rec.sim.front();
  out.maneuvers = maneuverWindows(s, out.t_end);

  // The disturbances the simulation applied, for the informed prediction.
  std::unique_ptr<devices::DisturbanceModel> dist;
  if (s.devices.hasDisturbances()) {
    dist = std::make_unique<devices::DisturbanceModel>(s.testbed, s.devices, s.devices_ctx);
    out.disturbances = dist->active();
  }
  // The base actuators' recorded inputs, for every prediction but the thesis's shortcut.
  std::unique_ptr<RecordedActuators> act;
  if (s.testbed.base.actuators.any())
    act = std::make_unique<RecordedActuators>(s.testbed, r.state);
  std::vector<Predictor> preds;
  preds.emplace_back("analytic", s, model, traj, dof, opt, dyn::AttitudeMode::Propagated, nullptr,
                     act.get());
  preds.emplace_back("frozen", s, model, traj, dof, opt, dyn::AttitudeMode::Frozen, nullptr,
                     nullptr);
  if (out.disturbances)
    preds.emplace_back("informed", s, model, traj, dof, opt, dyn::AttitudeMode::Propagated,
                       dist.get(), act.get());

  // Row of each maneuver start: the frozen prediction re-freezes its attitude there.
  std::vector<int> starts;
  for (const Maneuver& m : out.maneuvers) starts.push_back(rec.row(m.t0));
  for (Predictor& p : preds) {
    out.tracks.push_back(wholeRun(p, rec, starts));
    for (std::size_t mi = 0; mi < out.maneuvers.size(); ++mi) {
      Maneuver& m = out.maneuvers[mi];
      m.predictions.push_back(oneManeuver(p, rec, starts[mi], rec.row(m.t1), m));
    }
  }
  compareCaptures(r, rec, out);
  return out;
}

}  // namespace fssim::compare
