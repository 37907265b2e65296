#include "fssim/dynamics/forward_dynamics.hpp"

#include "fssim/dynamics/inverse_dynamics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"

namespace fssim::dyn {

void forwardDynamics(const Model& m, Workspace& ws, const Eigen::Ref<const Eigen::VectorXd>& tau,
                     const Wrenches* w_ext, Eigen::Ref<Eigen::VectorXd> udot) {
  massMatrix(m, ws);
  biasForces(m, ws, w_ext, ws.rhs);
  udot = tau - ws.rhs;
  ws.llt.compute(ws.H);
  ws.llt.solveInPlace(udot);
}

}  // namespace fssim::dyn
