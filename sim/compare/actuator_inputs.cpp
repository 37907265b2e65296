#include "fssim/compare/actuator_inputs.hpp"


namespace fssim::compare {

RecordedActuators::RecordedActuators(const Testbed& tb, const StateSamples& st) {
  const BaseActuators& a = tb.base.actuators;
  const int rows = st.rows();
  if (a.thrusters.fitted()) {
    nt_ = a.thrusters.count();
    std::vector<int> col;
    for (const Thruster& t : a.thrusters.units) col.push_back(st.column("thrust_" + t.name));
    thrust_.resize(static_cast<std::size_t>(rows) * static_cast<std::size_t>(nt_));
    for (int k = 0; k < rows; ++k) {
      for (int j = 0; j < nt_; ++j)
        thrust_[static_cast<std::size_t>(k * nt_ + j)] = st.at(k, col[static_cast<std::size_t>(j)]);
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

}  // namespace fssim::compare
