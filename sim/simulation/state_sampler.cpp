#include "fssim/simulation/state_sampler.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace fssim {

void systemMomentum(const mjModel* m, const mjData* d, Eigen::Vector3d& P, Eigen::Vector3d& L,
                    Eigen::Vector3d& c) {
  mjtNum vel[6];
  // System CoM, then momentum of every body about it.
  double M = 0.0;
  c.setZero();
  for (int k = 1; k < m->nbody; ++k) {
    M += m->body_mass[k];
    c += m->body_mass[k] * Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * k);
  }
  c /= M;
  P.setZero();
  L.setZero();
  for (int k = 1; k < m->nbody; ++k) {
    mj_objectVelocity(m, d, mjOBJ_BODY, k, vel, 0);
    const Eigen::Map<const Eigen::Vector3d> w(vel), v(vel + 3);
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R_k(d->ximat + 9 * k);
    const Eigen::Map<const Eigen::Vector3d> I_k(m->body_inertia + 3 * k);
    const Eigen::Vector3d x = Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * k) - c;
    const double mk = m->body_mass[k];
    P += mk * v;
    L += R_k * I_k.cwiseProduct(R_k.transpose() * w) + mk * x.cross(v);
  }
}

StateSampler::StateSampler(const CompiledModel& cm) : n_(cm.numLinks()) {
  const Testbed& tb = cm.testbed();
  const ModelIndex& ix = cm.index();
  base_body_ = ix.base_body;
  qadr_ = ix.link_qpos;
  dadr_ = ix.link_dof;
  columns_ = {"t",       "base_x",  "base_y",  "base_z",   "base_qw",
              "base_qx", "base_qy", "base_qz", "base_yaw", "base_wx",
              "base_wy", "base_wz", "base_vx", "base_vy",  "base_vz"};
  for (const char* prefix : {"q_", "qdot_", "tau_"})
    for (const auto& L : tb.links) columns_.push_back(prefix + L.name);
  for (const char* c : {"P_x", "P_y", "P_z", "L_x", "L_y", "L_z", "com_x", "com_y", "com_z"})
    columns_.emplace_back(c);
}

void StateSampler::sample(const mjModel* m, const mjData* d, double t, const double* tau,
                          double* row) {
  row[kT] = t;
  const int b = base_body_;
  for (int k = 0; k < 3; ++k) row[kBaseX + k] = d->xpos[3 * b + k];
  for (int k = 0; k < 4; ++k) row[kBaseQw + k] = d->xquat[4 * b + k];
  // Yaw of the base x axis about I z, continued across +-pi.
  const double* R = d->xmat + 9 * b;
  double yaw = std::atan2(R[3], R[0]);
  if (have_prev_) yaw = prev_yaw_ + std::remainder(yaw - prev_yaw_, 2.0 * M_PI);
  prev_yaw_ = yaw;
  have_prev_ = true;
  row[kBaseYaw] = yaw;
  mjtNum vel[6];
  mj_objectVelocity(m, d, mjOBJ_BODY, b, vel, 0);  // [omega; v] at the base CoM, in I
  for (int k = 0; k < 6; ++k) row[kBaseWx + k] = vel[k];
  for (int i = 0; i < n_; ++i) {
    row[colQ(i)] = d->qpos[qadr_[i]];
    row[colQdot(i)] = d->qvel[dadr_[i]];
    row[colTau(i)] = tau[i];
  }

  Eigen::Vector3d P, L, c;
  systemMomentum(m, d, P, L, c);
  for (int k = 0; k < 3; ++k) {
    row[colP() + k] = P[k];
    row[colL() + k] = L[k];
    row[colCom() + k] = c[k];
  }
}

}  // namespace fssim
