#include "fssim/compare/disturbance_wrenches.hpp"

#include <stdexcept>

namespace fssim::compare {

DisturbanceWrenches::DisturbanceWrenches(const devices::DisturbanceModel& dist,
                                         const dyn::Model& model)
    : dist_(dist), kin_(static_cast<std::size_t>(model.n + 1)) {
  if (dist.numBodies() != model.n + 1)
    throw std::invalid_argument("DisturbanceWrenches: disturbance model and model bodies differ");
}

void DisturbanceWrenches::wrenches(double /*t*/, const dyn::Workspace& ws,
                                   std::span<dyn::Vec6> w_out) {
  if (!dist_.active()) {
    for (dyn::Vec6& w : w_out) w.setZero();
    return;
  }
  for (std::size_t b = 0; b < kin_.size(); ++b) {
    const dyn::BodyState& bs = ws.body[b];
    devices::BodyKinematics& k = kin_[b];
    k.R_IB = bs.R_IL;
    k.p_I = bs.o_I;
    k.p_I_com = bs.r_I;
    k.v_I_com = bs.v;
    k.omega_I = bs.omega;
  }
  dist_.wrenches(std::span<const devices::BodyKinematics>(kin_), w_out);
}

}  // namespace fssim::compare
