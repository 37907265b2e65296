#include "fssim/dynamics/inverse_dynamics.hpp"

#include "dynamics/spatial.hpp"
#include "fssim/dynamics/kinematics.hpp"

namespace fssim::dyn {

namespace {

// Newton-Euler: after accelerations (or with zero body accelerations' own parts dropped when
// `with_acc` is false, i.e. udot = 0), each body's wrench about its CoM is
// [I alpha + omega x I omega; m (a - g)] - w_ext; moved to r_0 and summed over subtrees.
void rnea(const Model& m, Workspace& ws, const double* qmddot, const Wrenches* w_ext,
          Eigen::Ref<Eigen::VectorXd> tau) {
  const Eigen::Vector3d r0 = ws.body[0].r_I;
  for (int b = 0; b <= m.n; ++b) {
    BodyState& B = ws.body[static_cast<std::size_t>(b)];
    const double mass = b == 0 ? m.base_mass : m.links[static_cast<std::size_t>(b - 1)].mass;
    Eigen::Vector3d n = B.I_I * B.alpha + B.omega.cross(B.I_I * B.omega);
    Eigen::Vector3d f = mass * (B.a - m.gravity_I);
    if (w_ext) {
      n -= w_ext->block<3, 1>(0, b);
      f -= w_ext->block<3, 1>(3, b);
    }
    B.w0.head<3>() = n + (B.r_I - r0).cross(f);
    B.w0.tail<3>() = f;
  }
  for (int i = m.n - 1; i >= 0; --i) {
    const int p = m.links[static_cast<std::size_t>(i)].parent + 1;
    ws.body[static_cast<std::size_t>(p)].w0 += ws.body[static_cast<std::size_t>(i + 1)].w0;
  }
  tau.head<6>() = ws.body[0].w0;
  for (int i = 0; i < m.n; ++i) {
    const BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    tau[6 + i] = B.s0.dot(B.w0);
    if (qmddot) tau[6 + i] += m.links[static_cast<std::size_t>(i)].armature * qmddot[i];
  }
}

}  // namespace

void inverseDynamics(const Model& m, Workspace& ws, const Vec6& t0dot,
                     const Eigen::Ref<const Eigen::VectorXd>& qmddot, const Wrenches* w_ext,
                     Eigen::Ref<Eigen::VectorXd> tau) {
  accelerations(m, t0dot, qmddot, ws);
  rnea(m, ws, qmddot.data(), w_ext, tau);
}

void biasForces(const Model& m, Workspace& ws, const Wrenches* w_ext,
                Eigen::Ref<Eigen::VectorXd> c) {
  // Accelerations for udot = 0: only the velocity-product terms remain.
  BodyState& b0 = ws.body[0];
  b0.alpha.setZero();
  b0.a.setZero();
  for (int i = 0; i < m.n; ++i) {
    const LinkModel& lm = m.links[static_cast<std::size_t>(i)];
    const BodyState& P = ws.body[static_cast<std::size_t>(lm.parent + 1)];
    BodyState& B = ws.body[static_cast<std::size_t>(i + 1)];
    const double qd = ws.u[6 + i];
    const Eigen::Vector3d a_l =
        P.a + P.alpha.cross(B.l_I - P.r_I) + P.omega.cross(B.l_dot - P.v);
    if (lm.revolute) {
      B.alpha = P.alpha + qd * B.e_dot;
      B.a = a_l + B.alpha.cross(B.r_I - B.l_I) + B.omega.cross(B.v - B.l_dot);
    } else {
      B.alpha = P.alpha;
      B.a = a_l + P.alpha.cross(B.r_I - B.l_I) + P.omega.cross(B.v - B.l_dot) + qd * B.e_dot;
    }
  }
  rnea(m, ws, nullptr, w_ext, c);
}

void coriolisMatrix(const Model& m, Workspace& ws) {
  using detail::skew;
  Eigen::MatrixXd& C = ws.C;
  C.setZero();
  const BodyState& b0 = ws.body[0];
  for (int b = 0; b <= m.n; ++b) {
    const BodyState& B = ws.body[static_cast<std::size_t>(b)];
    const double mass = b == 0 ? m.base_mass : m.links[static_cast<std::size_t>(b - 1)].mass;
    ws.J.setZero();
    ws.Jdot.setZero();
    // Base columns: omega_0 -> [1; (r_0 - r_b)x], rdot_0 -> [0; 1]; d/dt of (r_0 - r_b)x is
    // (v_0 - v_b)x.
    ws.J.block<3, 3>(0, 0).setIdentity();
    ws.J.block<3, 3>(3, 0) = skew(b0.r_I - B.r_I);
    ws.J.block<3, 3>(3, 3).setIdentity();
    ws.Jdot.block<3, 3>(3, 0) = skew(b0.v - B.v);
    // Joint columns of the chain from body b to the base, and their time derivatives.
    for (int k = b - 1; k >= 0; k = m.links[static_cast<std::size_t>(k)].parent) {
      const BodyState& K = ws.body[static_cast<std::size_t>(k + 1)];
      if (m.links[static_cast<std::size_t>(k)].revolute) {
        ws.J.block<3, 1>(0, 6 + k) = K.e_I;
        ws.J.block<3, 1>(3, 6 + k) = K.e_I.cross(B.r_I - K.l_I);
        ws.Jdot.block<3, 1>(0, 6 + k) = K.e_dot;
        ws.Jdot.block<3, 1>(3, 6 + k) =
            K.e_dot.cross(B.r_I - K.l_I) + K.e_I.cross(B.v - K.l_dot);
      } else {
        ws.J.block<3, 1>(3, 6 + k) = K.e_I;
        ws.Jdot.block<3, 1>(3, 6 + k) = K.e_dot;
      }
    }
    // X = M_b Jdot_b + Omega_b M_b J_b; C += J_b^T X.
    const Eigen::Matrix3d WI = skew(B.omega) * B.I_I;
    ws.X.topRows<3>().noalias() = B.I_I * ws.Jdot.topRows<3>();
    ws.X.topRows<3>().noalias() += WI * ws.J.topRows<3>();
    ws.X.bottomRows<3>() = mass * ws.Jdot.bottomRows<3>();
    C.noalias() += ws.J.transpose() * ws.X;
  }
}

}  // namespace fssim::dyn
