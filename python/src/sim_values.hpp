#pragma once
// Values of a Simulation as Python objects (fssim.Simulation's reads): motion-capture samples,
// telemetry datagrams, and the fssim.BaseState class.

#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

/// {'t', 'base': (3,) x, y, theta, 'ee': (k, 3), 'ee_names'} of one motion-capture sample.
pyb::dict mocapDict(const devices::MocapSample& s);
/// [(link, t_sent, 16 bytes)] the links emitted in the last step.
pyb::list emitted(const Simulation& sim);
/// [(link, t_sent, t_received, p, v, tau, checksum)] the ground station received.
pyb::list received(const Simulation& sim);
/// fssim.BaseState: the base at one instant (arrays are read-only views of the snapshot).
void bindBaseState(pyb::module_& m);

}  // namespace fssim::py
