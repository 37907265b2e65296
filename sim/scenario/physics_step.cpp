#include "fssim/scenario/physics_step.hpp"

namespace fssim {

void stepAfterForward(const mjModel* m, mjData* d) {
  // With constraints active MuJoCo's solver result depends on more than its inputs of this pass
  // (measured: 1e-13 differences to mj_step), so those steps go through mj_step.
  if ((m->opt.integrator != mjINT_EULER && m->opt.integrator != mjINT_RK4) || d->nefc > 0) {
    mj_step(m, d);
    return;
  }
  // mj_step's checks, and its forward pass from the actuation stage on (positions and velocities
  // are those of the last mj_forward), then the integrator.
  const int bad = d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number;
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  if (d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number != bad)
    mj_forward(m, d);  // the checks reset d: nothing of the last forward pass is valid
  else
    mj_forwardSkip(m, d, mjSTAGE_VEL, 0);
  mj_checkAcc(m, d);
  if (m->opt.integrator == mjINT_RK4)
    mj_RungeKutta(m, d, 4);
  else
    mj_Euler(m, d);
}

}  // namespace fssim
