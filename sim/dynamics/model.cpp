#include "fssim/dynamics/model.hpp"

#include <Eigen/Geometry>

#include "dynamics/spatial.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace fssim::dyn {

Model::Model(const Testbed& tb, const Eigen::Vector3d& gravity) {
  validateTestbed(tb);
  n = tb.numJoints();
  nv = 6 + n;
  base_mass = tb.base.mass;
  base_inertia_B = tb.base.inertia;
  base_com_height = tb.base.com_height;
  gravity_I = gravity;
  total_mass = tb.totalMass();
  links.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Link& L = tb.links[static_cast<std::size_t>(i)];
    LinkModel& lm = links[static_cast<std::size_t>(i)];
    lm.name = L.name;
    lm.parent = L.parent;
    lm.revolute = L.joint == JointType::Revolute;
    lm.axis_L = L.axis;
    lm.R_pJ = L.T_parent_joint.R;
    lm.p_pJ = L.T_parent_joint.p;
    // Rodrigues: R(theta) = 1 + sin(theta) K + (1 - cos(theta)) K^2, premultiplied by R_pJ.
    const Eigen::Matrix3d K = detail::skew(L.axis);
    lm.R_pJ_K = lm.R_pJ * K;
    lm.R_pJ_K2 = lm.R_pJ * K * K;
    lm.offset = L.offset;
    lm.mass = L.mass;
    lm.com_L = L.com;
    lm.inertia_L = L.inertia;
    lm.armature = L.armature;
    lm.length = L.length;
  }
}

int Model::linkIndex(const std::string& name) const {
  for (int i = 0; i < n; ++i)
    if (links[static_cast<std::size_t>(i)].name == name) return i;
  return -1;
}

Eigen::Vector3d gravityFor(const Testbed& tb, BearingModel bearing) {
  if (bearing == BearingModel::Free) return Eigen::Vector3d::Zero();
  return Eigen::Vector3d(0, 0, -tb.gravity);
}

BasePose planarPose(double x, double y, double yaw, double z) {
  BasePose p;
  p.R_IB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.p_I_B = Eigen::Vector3d(x, y, z);
  return p;
}

Mat63 planarSelection() {
  Mat63 S = Mat63::Zero();
  S(2, 2) = 1.0;  // omega_z = yawdot
  S(3, 0) = 1.0;  // rdot_x = xdot
  S(4, 1) = 1.0;  // rdot_y = ydot
  return S;
}

Workspace::Workspace(const Model& m)
    : body(static_cast<std::size_t>(m.n + 1)),
      H(Eigen::MatrixXd::Zero(m.nv, m.nv)),
      C(Eigen::MatrixXd::Zero(m.nv, m.nv)),
      qm(Eigen::VectorXd::Zero(m.n)),
      u(Eigen::VectorXd::Zero(m.nv)),
      rhs(Eigen::VectorXd::Zero(m.nv)),
      J(Eigen::MatrixXd::Zero(6, m.nv)),
      Jdot(Eigen::MatrixXd::Zero(6, m.nv)),
      X(Eigen::MatrixXd::Zero(6, m.nv)),
      llt(m.nv) {}

}  // namespace fssim::dyn
