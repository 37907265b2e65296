#include "fssim/dynamics/thruster_wrenches.hpp"

#include <Eigen/Geometry>

#include <stdexcept>

namespace fssim::dyn {

ThrusterWrenches::ThrusterWrenches(const ThrusterSet& ts) : F_(ts.units.size(), 0.0) {
  for (const Thruster& t : ts.units) {
    p_B_.push_back(t.position);
    d_B_.push_back(t.direction);
  }
}

void ThrusterWrenches::setThrust(std::span<const double> F) {
  if (F.size() != F_.size())
    throw std::invalid_argument("ThrusterWrenches: one thrust per thruster");
  for (std::size_t k = 0; k < F_.size(); ++k) F_[k] = F[k];
}

Vec6 ThrusterWrenches::baseWrench(const Eigen::Matrix3d& R_IB) const {
  Vec6 w = Vec6::Zero();
  for (std::size_t k = 0; k < F_.size(); ++k) {
    if (F_[k] == 0.0) continue;
    const Eigen::Vector3d f = F_[k] * (R_IB * d_B_[k]);
    w.head<3>() += (R_IB * p_B_[k]).cross(f);
    w.tail<3>() += f;
  }
  return w;
}

void ThrusterWrenches::wrenches(double, const Workspace& ws, std::span<Vec6> w_out) {
  for (Vec6& w : w_out) w.setZero();
  w_out[0] = baseWrench(ws.body[0].R_IL);
}

}  // namespace fssim::dyn
