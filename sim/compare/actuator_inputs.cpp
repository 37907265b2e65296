#include "fssim/compare/actuator_inputs.hpp"

#include <Eigen/Geometry>

namespace fssim::compare {

RecordedActuators::RecordedActuators(const Testbed& tb, const StateSamples& st) {
  const BaseActuators& a = tb.base.actuators;
  const int rows = st.rows();
  if (a.thrusters.fitted()) {
    nt_ = a.thrusters.count();
    std::vector<int> col;
    for (const Thruster& t : a.thrusters.units) col.push_back(st.column("thrust_" + t.name));
    const int cu = st.column("propellant_used");
    thrust_.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(nt_));
    used_.resize(static_cast<std::size_t>(rows));
    for (int k = 0; k < rows; ++k) {
      for (int j = 0; j < nt_; ++j)
        thrust_[static_cast<std::size_t>(k * nt_ + j)] = st.at(k, col[static_cast<std::size_t>(j)]);
      used_[static_cast<std::size_t>(k)] = st.at(k, cu);
    }
  }
  if (a.wheel.fitted) {
    wheel_ = true;
    torque_ = st.series("wheel_torque");
    speed_ = st.series("wheel_speed");
  }
}

dyn::Model spinModel(const Testbed& tb, const Eigen::Vector3d& gravity_I) {
  dyn::Model m(tb, gravity_I);
  if (tb.base.actuators.wheel.fitted) m.base_inertia_B(2, 2) -= tb.base.actuators.wheel.inertia;
  return m;
}

void setBaseMass(dyn::Model& m, double mass) {
  m.total_mass += mass - m.base_mass;
  m.base_mass = mass;
}

dyn::Vec6 spendGas(const dyn::Vec6& h_O, double dm, const Eigen::Vector3d& r_0,
                   const Eigen::Vector3d& v_0) {
  dyn::Vec6 h = h_O;
  h.head<3>() -= dm * r_0.cross(v_0);
  h.tail<3>() -= dm * v_0;
  return h;
}

}  // namespace fssim::compare
