#include "fssim/dynamics/kinematics.hpp"

#include <cmath>

#include "dynamics/spatial.hpp"

namespace fssim::dyn {

using detail::skew;

void forwardKinematics(const Model& m, const BasePose& pose,
                       const Eigen::Ref<const Eigen::VectorXd>& qm, Workspace& ws) {
  ws.pose = pose;
  ws.qm = qm;
  BodyState& b0 = ws.body[0];
  b0.R_IL = pose.R_IB;
  b0.o_I = pose.p_I_B;
  b0.r_I = pose.p_I_B;
  b0.I_I = detail::rotateSym(pose.R_IB, m.base_inertia_B);
  const Eigen::Vector3d& r0 = pose.p_I_B;
  for (int i = 0; i < m.n; ++i) {
    const LinkModel& lm = m.links[static_cast<std::size_t>(i)];
    const BodyState& P = ws.body[static_cast<std::size_t>(lm.parent + 1)];
    BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    const double theta = qm[i] + lm.offset;
    // Joint frame J_i in I and the joint axis e_i.
    B.l_I = P.o_I + P.R_IL * lm.p_pJ;
    B.e_I = P.R_IL * (lm.R_pJ * lm.axis_L);
    if (lm.revolute) {
      const double s = std::sin(theta), c = std::cos(theta);
      const Eigen::Matrix3d R_pL = lm.R_pJ + s * lm.R_pJ_K + (1.0 - c) * lm.R_pJ_K2;
      B.R_IL.noalias() = P.R_IL * R_pL;
      B.o_I = B.l_I;
      // Motion axis at the base CoM: [e; e x (r_0 - l)].
      B.s0 << B.e_I, B.e_I.cross(r0 - B.l_I);
    } else {
      B.R_IL.noalias() = P.R_IL * lm.R_pJ;
      B.o_I = B.l_I + theta * B.e_I;
      B.s0 << Eigen::Vector3d::Zero(), B.e_I;
    }
    B.r_I = B.o_I + B.R_IL * lm.com_L;
    B.I_I = detail::rotateSym(B.R_IL, lm.inertia_L);  // Eq. 22
  }
}

void twists(const Model& m, const Vec6& t0, const Eigen::Ref<const Eigen::VectorXd>& qmdot,
            Workspace& ws) {
  ws.u.head<6>() = t0;
  ws.u.tail(m.n) = qmdot;
  BodyState& b0 = ws.body[0];
  b0.omega = t0.head<3>();
  b0.v = t0.tail<3>();
  for (int i = 0; i < m.n; ++i) {
    const LinkModel& lm = m.links[static_cast<std::size_t>(i)];
    const BodyState& P = ws.body[static_cast<std::size_t>(lm.parent + 1)];
    BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    const double qd = qmdot[i];
    B.e_dot = P.omega.cross(B.e_I);
    B.l_dot = P.v + P.omega.cross(B.l_I - P.r_I);
    // t_i = B_ip t_p + p_i qdot_i (Eq. 15).
    if (lm.revolute) {
      B.omega = P.omega + qd * B.e_I;
      B.v = B.l_dot + B.omega.cross(B.r_I - B.l_I);
    } else {
      B.omega = P.omega;
      B.v = B.l_dot + P.omega.cross(B.r_I - B.l_I) + qd * B.e_I;
    }
  }
}

void accelerations(const Model& m, const Vec6& t0dot,
                   const Eigen::Ref<const Eigen::VectorXd>& qmddot, Workspace& ws) {
  BodyState& b0 = ws.body[0];
  b0.alpha = t0dot.head<3>();
  b0.a = t0dot.tail<3>();
  for (int i = 0; i < m.n; ++i) {
    const LinkModel& lm = m.links[static_cast<std::size_t>(i)];
    const BodyState& P = ws.body[static_cast<std::size_t>(lm.parent + 1)];
    BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    const double qd = ws.u[6 + i];
    const double qdd = qmddot[i];
    // Acceleration of the joint point l, fixed in the parent.
    const Eigen::Vector3d a_l =
        P.a + P.alpha.cross(B.l_I - P.r_I) + P.omega.cross(B.l_dot - P.v);
    if (lm.revolute) {
      B.alpha = P.alpha + qd * B.e_dot + qdd * B.e_I;
      B.a = a_l + B.alpha.cross(B.r_I - B.l_I) + B.omega.cross(B.v - B.l_dot);
    } else {
      B.alpha = P.alpha;
      B.a = a_l + P.alpha.cross(B.r_I - B.l_I) + P.omega.cross(B.v - B.l_dot) + qd * B.e_dot +
            qdd * B.e_I;
    }
  }
}

Mat6 twistPropagation(const Eigen::Vector3d& r_i, const Eigen::Vector3d& r_j) {
  Mat6 B = Mat6::Identity();
  B.block<3, 3>(3, 0) = skew(r_j - r_i);
  return B;
}

Mat6 baseTwistPropagation(const Workspace& ws, int body) {
  return twistPropagation(ws.body[static_cast<std::size_t>(body)].r_I, ws.body[0].r_I);
}

Mat6 velocityTransformation(const Workspace& ws) {
  Mat6 P0 = Mat6::Identity();
  P0.block<3, 3>(0, 0) = ws.body[0].R_IL;
  return P0;
}

Vec6 jointTwistVector(const Model& m, const Workspace& ws, int link) {
  const BodyState& B = ws.body[static_cast<std::size_t>(link + 1)];
  Vec6 p;
  if (m.links[static_cast<std::size_t>(link)].revolute)
    p << B.e_I, B.e_I.cross(B.r_I - B.l_I);
  else
    p << Eigen::Vector3d::Zero(), B.e_I;
  return p;
}

Vec6 bodyTwist(const Workspace& ws, int body) {
  const BodyState& B = ws.body[static_cast<std::size_t>(body)];
  Vec6 t;
  t << B.omega, B.v;
  return t;
}

Eigen::Vector3d pointPosition(const Workspace& ws, int body, const Eigen::Vector3d& p_L) {
  const BodyState& B = ws.body[static_cast<std::size_t>(body)];
  return B.o_I + B.R_IL * p_L;
}

void pointJacobian(const Model& m, const Workspace& ws, int body, const Eigen::Vector3d& p_L,
                   Eigen::Ref<Eigen::MatrixXd> J) {
  J.setZero();
  const Eigen::Vector3d p = pointPosition(ws, body, p_L);
  // Base columns: [1; (r_0 - p)x] for omega_0, [0; 1] for rdot_0.
  J.block<3, 3>(0, 0).setIdentity();
  J.block<3, 3>(3, 0) = skew(ws.body[0].r_I - p);
  J.block<3, 3>(3, 3).setIdentity();
  // Joint columns for the chain from the body to the base.
  for (int k = body - 1; k >= 0; k = m.links[static_cast<std::size_t>(k)].parent) {
    const BodyState& K = ws.body[static_cast<std::size_t>(k + 1)];
    if (m.links[static_cast<std::size_t>(k)].revolute) {
      J.block<3, 1>(0, 6 + k) = K.e_I;
      J.block<3, 1>(3, 6 + k) = K.e_I.cross(p - K.l_I);
    } else {
      J.block<3, 1>(3, 6 + k) = K.e_I;
    }
  }
}

Eigen::Vector3d systemCom(const Model& m, const Workspace& ws) {
  Eigen::Vector3d s = m.base_mass * ws.body[0].r_I;
  for (int i = 0; i < m.n; ++i)
    s += m.links[static_cast<std::size_t>(i)].mass * ws.body[static_cast<std::size_t>(i + 1)].r_I;
  return s / m.total_mass;
}

Vec6 momentumAbout(const Model& m, const Workspace& ws, const Eigen::Vector3d& point) {
  Vec6 h = Vec6::Zero();
  for (int b = 0; b <= m.n; ++b) {
    const BodyState& B = ws.body[static_cast<std::size_t>(b)];
    const double mass = b == 0 ? m.base_mass : m.links[static_cast<std::size_t>(b - 1)].mass;
    const Eigen::Vector3d P = mass * B.v;
    h.head<3>() += B.I_I * B.omega + (B.r_I - point).cross(P);
    h.tail<3>() += P;
  }
  return h;
}

double kineticEnergy(const Model& m, const Workspace& ws) {
  double T = 0.0;
  for (int b = 0; b <= m.n; ++b) {
    const BodyState& B = ws.body[static_cast<std::size_t>(b)];
    const double mass = b == 0 ? m.base_mass : m.links[static_cast<std::size_t>(b - 1)].mass;
    T += 0.5 * (B.omega.dot(B.I_I * B.omega) + mass * B.v.squaredNorm());
  }
  for (int i = 0; i < m.n; ++i) {
    const double qd = ws.u[6 + i];
    T += 0.5 * m.links[static_cast<std::size_t>(i)].armature * qd * qd;
  }
  return T;
}

double potentialEnergy(const Model& m, const Workspace& ws) {
  double V = -m.base_mass * m.gravity_I.dot(ws.body[0].r_I);
  for (int i = 0; i < m.n; ++i)
    V -= m.links[static_cast<std::size_t>(i)].mass *
         m.gravity_I.dot(ws.body[static_cast<std::size_t>(i + 1)].r_I);
  return V;
}

}  // namespace fssim::dyn
