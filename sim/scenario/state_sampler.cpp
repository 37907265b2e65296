#include "fssim/scenario/state_sampler.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace fssim {

int StateSamples::column(const std::string& name) const {
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return static_cast<int>(i);
  throw std::out_of_range("no state column '" + name + "'");
}

std::vector<double> StateSamples::series(const std::string& name) const {
  const int c = column(name);
  std::vector<double> out(rows());
  for (int r = 0; r < rows(); ++r) out[r] = at(r, c);
  return out;
}

StateSampler::StateSampler(const Testbed& tb, const mjModel* m) : n_(tb.numJoints()) {
  base_body_ = mj_name2id(m, mjOBJ_BODY, "base");
  if (base_body_ < 0) throw std::runtime_error("model has no body 'base'");
  columns_ = {"t",       "base_x",  "base_y",  "base_z",   "base_qw",
              "base_qx", "base_qy", "base_qz", "base_yaw", "base_wx",
              "base_wy", "base_wz", "base_vx", "base_vy",  "base_vz"};
  for (const auto& L : tb.links) {
    const int j = mj_name2id(m, mjOBJ_JOINT, L.name.c_str());
    if (j < 0) throw std::runtime_error("model has no joint '" + L.name + "'");
    qadr_.push_back(m->jnt_qposadr[j]);
    dadr_.push_back(m->jnt_dofadr[j]);
  }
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

  // System CoM, then momentum of every body about it.
  double M = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int k = 1; k < m->nbody; ++k) {
    M += m->body_mass[k];
    c += m->body_mass[k] * Eigen::Map<const Eigen::Vector3d>(d->xipos + 3 * k);
  }
  c /= M;
  Eigen::Vector3d P = Eigen::Vector3d::Zero(), L = Eigen::Vector3d::Zero();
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
  for (int k = 0; k < 3; ++k) {
    row[colP() + k] = P[k];
    row[colL() + k] = L[k];
    row[colCom() + k] = c[k];
  }
}

}  // namespace fssim
