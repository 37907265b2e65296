// Values of a Simulation as Python objects (sim_values.hpp).
#include "sim_values.hpp"

#include <fmt/format.h>

namespace fssim::py {

pyb::dict mocapDict(const devices::MocapSample& s) {
  pyb::dict d;
  d["t"] = s.t;
  d["base"] = copyVector(Eigen::Vector3d(s.base.x, s.base.y, s.base.theta));
  Eigen::MatrixXd ee(static_cast<Eigen::Index>(s.ee.size()), 3);
  for (std::size_t k = 0; k < s.ee.size(); ++k)
    ee.row(static_cast<Eigen::Index>(k)) << s.ee[k].x, s.ee[k].y, s.ee[k].theta;
  d["ee"] = copyMatrix(ee);
  d["ee_names"] = s.ee_names;
  return d;
}

pyb::list emitted(const Simulation& sim) {
  pyb::list out;
  for (const EmittedTelemetry& e : sim.emittedTelemetry())
    out.append(
        pyb::make_tuple(e.link, e.t_sent,
                        pyb::bytes(reinterpret_cast<const char*>(e.bytes.data()), e.bytes.size())));
  return out;
}

pyb::list received(const Simulation& sim) {
  pyb::list out;
  for (const ReceivedTelemetry& r : sim.receivedTelemetry())
    out.append(pyb::make_tuple(r.link, r.t_sent, r.t_received, r.value.position, r.value.velocity,
                               r.value.torque, r.value.checksum));
  return out;
}

void bindBaseState(pyb::module_& m) {
  using B = BaseState;
  pyb::class_<B> c(m, "BaseState",
                   "The base at one instant (a snapshot: its arrays are read-only views).");
  viewProperty(
      c, "p_I_B", [](const B& b) -> auto& { return b.p_I_B; }, "base CoM position in I [m] (3,)");
  viewProperty(
      c, "quat_IB", [](const B& b) -> auto& { return b.quat_IB; }, "orientation, w, x, y, z (4,)");
  viewProperty(
      c, "omega_I", [](const B& b) -> auto& { return b.omega_I; },
      "angular velocity in I [rad/s] (3,)");
  viewProperty(
      c, "v_I", [](const B& b) -> auto& { return b.v_I; }, "CoM velocity in I [m/s] (3,)");
  c.def_readonly("yaw", &B::yaw, "rotation of the base x axis about I z [rad]")
      .def("__repr__", [](const B& b) {
        return fmt::format("<fssim.BaseState x={} y={} yaw={}>", b.p_I_B.x(), b.p_I_B.y(), b.yaw);
      });
}

}  // namespace fssim::py
