#include "fssim/dynamics/mujoco_map.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fssim::dyn {

namespace {

Eigen::Matrix3d quatToR(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

}  // namespace

void stateFromMujoco(const ModelIndex& ix, const mjData* d, BasePose& pose,
                     Eigen::Ref<Eigen::VectorXd> qm, Vec6& t0,
                     Eigen::Ref<Eigen::VectorXd> qmdot) {
  const mjtNum* qp = d->qpos + ix.base_qpos;
  const mjtNum* qv = d->qvel + ix.base_dof;
  if (ix.free_base) {
    pose.p_I_B = Eigen::Vector3d(qp[0], qp[1], qp[2]);
    pose.R_IB = quatToR(qp + 3);
    const Eigen::Vector3d omega_B(qv[3], qv[4], qv[5]);
    t0 << pose.R_IB * omega_B, Eigen::Vector3d(qv[0], qv[1], qv[2]);
  } else {
    pose = planarPose(ix.base_pos0.x() + qp[0], ix.base_pos0.y() + qp[1], qp[2],
                      ix.base_pos0.z());
    t0 << 0, 0, qv[2], qv[0], qv[1], 0;
  }
  for (std::size_t i = 0; i < ix.link_qpos.size(); ++i) {
    qm[static_cast<Eigen::Index>(i)] = d->qpos[ix.link_qpos[i]];
    qmdot[static_cast<Eigen::Index>(i)] = d->qvel[ix.link_dof[i]];
  }
}

void stateToMujoco(const ModelIndex& ix, const BasePose& pose,
                   const Eigen::Ref<const Eigen::VectorXd>& qm, const Vec6& t0,
                   const Eigen::Ref<const Eigen::VectorXd>& qmdot, mjData* d, double yaw_hint) {
  mjtNum* qp = d->qpos + ix.base_qpos;
  mjtNum* qv = d->qvel + ix.base_dof;
  if (ix.free_base) {
    Eigen::Quaterniond q(pose.R_IB);
    q.normalize();
    qp[0] = pose.p_I_B.x();
    qp[1] = pose.p_I_B.y();
    qp[2] = pose.p_I_B.z();
    qp[3] = q.w();
    qp[4] = q.x();
    qp[5] = q.y();
    qp[6] = q.z();
    const Eigen::Vector3d omega_B = pose.R_IB.transpose() * t0.head<3>();
    for (int k = 0; k < 3; ++k) {
      qv[k] = t0[3 + k];
      qv[3 + k] = omega_B[k];
    }
  } else {
    double yaw = std::atan2(pose.R_IB(1, 0), pose.R_IB(0, 0));
    yaw += 2 * M_PI * std::round((yaw_hint - yaw) / (2 * M_PI));
    qp[0] = pose.p_I_B.x() - ix.base_pos0.x();
    qp[1] = pose.p_I_B.y() - ix.base_pos0.y();
    qp[2] = yaw;
    qv[0] = t0[3];
    qv[1] = t0[4];
    qv[2] = t0[2];
  }
  for (std::size_t i = 0; i < ix.link_qpos.size(); ++i) {
    d->qpos[ix.link_qpos[i]] = qm[static_cast<Eigen::Index>(i)];
    d->qvel[ix.link_dof[i]] = qmdot[static_cast<Eigen::Index>(i)];
  }
}

void velocityMap(const ModelIndex& ix, const Model& model, const Eigen::Matrix3d& R_IB,
                 Eigen::Ref<Eigen::MatrixXd> A) {
  A.setZero();
  const int b = ix.base_dof;
  if (ix.free_base) {
    A.block<3, 3>(0, b + 3) = R_IB;                      // omega_0 = R_IB omega_B
    A.block<3, 3>(3, b).setIdentity();                   // rdot_0 = v of the base origin (CoM)
  } else {
    A(2, b + 2) = 1.0;  // omega_z = yawdot
    A(3, b) = 1.0;      // rdot_x = xdot
    A(4, b + 1) = 1.0;  // rdot_y = ydot
  }
  for (int i = 0; i < model.n; ++i) A(6 + i, ix.link_dof[static_cast<std::size_t>(i)]) = 1.0;
}

Eigen::MatrixXd massMatrixToMujoco(const ModelIndex& ix, const Model& model,
                                   const Eigen::Matrix3d& R_IB, const Eigen::MatrixXd& H) {
  Eigen::MatrixXd A(model.nv, ix.nv);
  velocityMap(ix, model, R_IB, A);
  return A.transpose() * H * A;
}

Eigen::VectorXd forceToMujoco(const ModelIndex& ix, const Model& model,
                              const Eigen::Matrix3d& R_IB, const Eigen::VectorXd& tau) {
  Eigen::MatrixXd A(model.nv, ix.nv);
  velocityMap(ix, model, R_IB, A);
  return A.transpose() * tau;
}

Eigen::VectorXd accelerationToMujoco(const ModelIndex& ix, const Model& model,
                                     const Eigen::Matrix3d& R_IB, const Eigen::VectorXd& udot) {
  Eigen::MatrixXd A(model.nv, ix.nv);
  velocityMap(ix, model, R_IB, A);
  // A has full column rank with orthonormal columns: A^T A = 1, so qacc = A^T udot.
  return A.transpose() * udot;
}

void wrenchesToMujoco(const ModelIndex& ix, const Wrenches& w, mjData* d) {
  for (Eigen::Index b = 0; b < w.cols(); ++b) {
    const int body = b == 0 ? ix.base_body : ix.link_body[static_cast<std::size_t>(b - 1)];
    for (int k = 0; k < 3; ++k) {
      d->xfrc_applied[6 * body + k] = w(3 + k, b);
      d->xfrc_applied[6 * body + 3 + k] = w(k, b);
    }
  }
}

}  // namespace fssim::dyn
