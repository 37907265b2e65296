#pragma once
// Simulated calibration campaigns for the tests, generated directly from MuJoCo (ideal
// bearings) and the devices' motion-capture model (fssim/devices/mocap.hpp):
// - kinematic: random joint poses within the firmware's limits, random base poses; each
//   capture is the VICON view of the base marker and the end effector plus the joint readings
//   (float32 as the telemetry sends them, or exact);
// - dynamic: single-joint maneuvers driven by a stiff joint-space PD on the motor actuators
//   (internal torques: momentum is conserved), each captured at rest before and after.

#include <mujoco/mujoco.h>

#include <cmath>
#include <random>
#include <vector>

#include "fssim/calibrate/captures.hpp"
#include "fssim/devices/mocap.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed.hpp"
#include "support/mujoco_guard.hpp"
#include "support/test_model.hpp"

namespace fssim::test {

constexpr double kDeg = M_PI / 180.0;
constexpr double kFirmwareLimit = 85.0 * kDeg;  // joint readings stay inside it

struct CampaignNoise {
  double position_sigma = 0.0;  // [m]
  double angle_sigma = 0.0;     // [rad]
  bool float_readings = false;  // joint readings rounded to float32 (telemetry)
};

inline CampaignNoise labNoise() { return {0.5e-3, 0.05 * kDeg, true}; }

struct MujocoRig {
  test::TestModel m;
  MjDataPtr d;
  std::vector<int> qadr, dadr, act;  // per link
  explicit MujocoRig(const Testbed& tb) {
    ModelOptions opt;
    opt.bearing = BearingModel::Ideal;
    m = test::compile(tb, opt);
    d.reset(mj_makeData(m.get()));
    const ModelIndex& ix = m.cm->index();
    qadr = ix.link_qpos;
    dadr = ix.link_dof;
    act = ix.link_actuator;
  }
  void setBase(double x, double y, double yaw) {
    d->qpos[0] = x;
    d->qpos[1] = y;
    d->qpos[2] = yaw;
  }
};

inline double reading(double q, const CampaignNoise& n) {
  return n.float_readings ? static_cast<double>(static_cast<float>(q)) : q;
}

// `count` captures of the end effector of leaf `ee` at random poses; `true_base` (optional)
// receives the noise-free base marker poses.
inline std::vector<calib::Capture> kinematicCampaign(
    const Testbed& truth, int ee, int count, const CampaignNoise& noise, unsigned seed,
    std::vector<calib::Pose2d>* true_base = nullptr) {
  MujocoRig rig(truth);
  devices::MocapConfig mc{noise.position_sigma, noise.angle_sigma};
  devices::Mocap mocap(*rig.m, mc, seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uq(-kFirmwareLimit, kFirmwareLimit);
  std::uniform_real_distribution<double> ub(-0.5, 0.5), uyaw(-M_PI, M_PI);
  int ee_slot = 0;
  for (int i = 0; i < ee; ++i) ee_slot += truth.links[static_cast<std::size_t>(i)].isLeaf();
  std::vector<calib::Capture> caps;
  for (int k = 0; k < count; ++k) {
    rig.setBase(ub(rng), ub(rng), uyaw(rng));
    calib::Capture c;
    c.line = k + 2;
    c.q.resize(truth.numJoints());
    for (int i = 0; i < truth.numJoints(); ++i) {
      const double q = uq(rng);
      rig.d->qpos[rig.qadr[static_cast<std::size_t>(i)]] = q;
      c.q[i] = reading(q, noise);
    }
    mj_forward(rig.m.get(), rig.d.get());
    const devices::MocapSample s = mocap.capture(rig.m.get(), rig.d.get());
    c.base = calib::Pose2d(s.base.x, s.base.y, s.base.theta);
    if (true_base) {
      const int site = mj_name2id(rig.m.get(), mjOBJ_SITE, "base_marker");
      const mjtNum* p = rig.d->site_xpos + 3 * site;
      const mjtNum* R = rig.d->site_xmat + 9 * site;
      true_base->emplace_back(p[0], p[1], std::atan2(R[3], R[0]));
    }
    const devices::Pose2& e = s.ee[static_cast<std::size_t>(ee_slot)];
    c.ee = calib::Pose2d(e.x, e.y, e.theta);
    caps.push_back(c);
  }
  return caps;
}

// Captures of the end effector of leaf `ee` at the given joint angles of the links `chain`
// (other joints at zero; e.g. a designed campaign), from random base poses.
inline std::vector<calib::Capture> kinematicCampaignAt(const Testbed& truth, int ee,
                                                       const std::vector<int>& chain,
                                                       const std::vector<Eigen::VectorXd>& poses,
                                                       const CampaignNoise& noise, unsigned seed) {
  MujocoRig rig(truth);
  devices::MocapConfig mc{noise.position_sigma, noise.angle_sigma};
  devices::Mocap mocap(*rig.m, mc, seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ub(-0.5, 0.5), uyaw(-M_PI, M_PI);
  int ee_slot = 0;
  for (int i = 0; i < ee; ++i) ee_slot += truth.links[static_cast<std::size_t>(i)].isLeaf();
  std::vector<calib::Capture> caps;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    rig.setBase(ub(rng), ub(rng), uyaw(rng));
    calib::Capture c;
    c.line = static_cast<int>(k) + 2;
    c.q = Eigen::VectorXd::Zero(truth.numJoints());
    for (std::size_t j = 0; j < chain.size(); ++j)
      c.q[chain[j]] = poses[k][static_cast<Eigen::Index>(j)];
    for (int i = 0; i < truth.numJoints(); ++i) {
      rig.d->qpos[rig.qadr[static_cast<std::size_t>(i)]] = c.q[i];
      c.q[i] = reading(c.q[i], noise);
    }
    mj_forward(rig.m.get(), rig.d.get());
    const devices::MocapSample s = mocap.capture(rig.m.get(), rig.d.get());
    c.base = calib::Pose2d(s.base.x, s.base.y, s.base.theta);
    const devices::Pose2& e = s.ee[static_cast<std::size_t>(ee_slot)];
    c.ee = calib::Pose2d(e.x, e.y, e.theta);
    caps.push_back(c);
  }
  expectNoMujocoWarnings(rig.d.get());
  return caps;
}

// Stiff PD on every joint toward q_ref(t); the moving joint follows a cosine blend.
struct ManeuverDrive {
  // The torque is held over each 1 ms step (zero-order hold): kd dt / I must stay well below 2
  // for the lightest effective joint inertia (~0.02 kg m^2 for the last link on the floating
  // base), or the held joints chatter.
  double kp = 200.0;                          // [N m / rad]
  double kd = 6.0;                            // [N m s / rad]
  double move_time = 5.0, settle_time = 2.0;  // [s]
};

// `count` single-joint maneuvers, joints in turn, from a random start; the base starts at rest
// at the origin. Checks that MuJoCo raised no warning.
inline std::vector<calib::Maneuver> dynamicCampaign(const Testbed& truth, int count,
                                                    const CampaignNoise& noise, unsigned seed,
                                                    const ManeuverDrive& drive = {}) {
  MujocoRig rig(truth);
  const mjModel* m = rig.m.get();
  mjData* d = rig.d.get();
  devices::MocapConfig mc{noise.position_sigma, noise.angle_sigma};
  devices::Mocap mocap(*rig.m, mc, seed);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uq(-80 * kDeg, 80 * kDeg);
  const int n = truth.numJoints();
  std::vector<double> q_hold(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    q_hold[static_cast<std::size_t>(i)] = uq(rng);
    d->qpos[rig.qadr[static_cast<std::size_t>(i)]] = q_hold[static_cast<std::size_t>(i)];
  }
  mj_forward(m, d);
  auto snapshot = [&](calib::Pose2d& base, Eigen::VectorXd& q) {
    mj_forward(m, d);
    const devices::MocapSample s = mocap.capture(m, d);
    base = calib::Pose2d(s.base.x, s.base.y, s.base.theta);
    q.resize(n);
    for (int i = 0; i < n; ++i)
      q[i] = reading(d->qpos[rig.qadr[static_cast<std::size_t>(i)]], noise);
  };
  std::vector<calib::Maneuver> out;
  long saturated = 0;
  for (int k = 0; k < count; ++k) {
    const int j = k % n;
    double target = uq(rng);
    while (std::abs(target - q_hold[static_cast<std::size_t>(j)]) < 40 * kDeg) target = uq(rng);
    calib::Maneuver man;
    man.line = k + 2;
    man.moved_link = j;
    snapshot(man.base_before, man.q_before);
    const double q_start = q_hold[static_cast<std::size_t>(j)];
    const double t0 = d->time;
    const double T = drive.move_time;
    const long steps = std::lround((drive.move_time + drive.settle_time) / m->opt.timestep);
    for (long s = 0; s < steps; ++s) {
      const double tau = std::min(1.0, (d->time - t0) / T);
      const double blend = 0.5 - 0.5 * std::cos(M_PI * tau);
      const double blend_dot = tau < 1.0 ? 0.5 * M_PI / T * std::sin(M_PI * tau) : 0.0;
      for (int i = 0; i < n; ++i) {
        const double qa = d->qpos[rig.qadr[static_cast<std::size_t>(i)]];
        const double va = d->qvel[rig.dadr[static_cast<std::size_t>(i)]];
        double ref = q_hold[static_cast<std::size_t>(i)], ref_dot = 0.0;
        if (i == j) {
          ref = q_start + (target - q_start) * blend;
          ref_dot = (target - q_start) * blend_dot;
        }
        const double tau_cmd = drive.kp * (ref - qa) + drive.kd * (ref_dot - va);
        // The campaign must stay within the motors' torque: a saturated hold lets the held
        // joints swing, and the maneuver would no longer be single-joint.
        if (std::abs(tau_cmd) > truth.links[static_cast<std::size_t>(i)].torque_limit) {
          if (saturated == 0)
            ADD_FAILURE() << "first saturation: maneuver " << k << " joint " << i << " t "
                          << d->time - t0 << " tau " << tau_cmd << " err " << ref - qa << " verr "
                          << ref_dot - va;
          ++saturated;
        }
        d->ctrl[rig.act[static_cast<std::size_t>(i)]] = tau_cmd;
      }
      mj_step(m, d);
    }
    q_hold[static_cast<std::size_t>(j)] = target;
    snapshot(man.base_after, man.q_after);
    out.push_back(man);
  }
  expectNoMujocoWarnings(d);
  EXPECT_EQ(saturated, 0) << "steps with a joint torque beyond its limit";
  return out;
}

}  // namespace fssim::test
