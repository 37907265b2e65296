#include "fssim/simulation/physics_step.hpp"

namespace fssim {

namespace {
// MuJoCo's own test of a state value (mj_checkPos / mj_checkVel): NaN or beyond mjMAXVAL.
bool allFinite(const mjtNum* x, int n) {
  for (int i = 0; i < n; ++i)
    if (mju_isBad(x[i])) return false;
  return true;
}
}  // namespace

void stepAfterForward(const mjModel* m, mjData* d) {
  // With constraints active MuJoCo's solver result depends on more than its inputs of this pass
  // (measured: 1e-13 differences to mj_step), so those steps go through mj_step.
  if ((m->opt.integrator != mjINT_EULER && m->opt.integrator != mjINT_RK4) || d->nefc > 0) {
    mj_step(m, d);
    return;
  }
  // A bad state makes mj_step's checks reset d: leave that to mj_step.
  if (!allFinite(d->qpos, m->nq) || !allFinite(d->qvel, m->nv)) {
    mj_step(m, d);
    return;
  }
  // mj_step's forward pass from the actuation stage on (positions and velocities are those of the
  // last mj_forward; its position and velocity checks pass, as tested above), then the integrator.
  mj_forwardSkip(m, d, mjSTAGE_VEL, 0);
  mj_checkAcc(m, d);
  if (m->opt.integrator == mjINT_RK4)
    mj_RungeKutta(m, d, 4);
  else
    mj_Euler(m, d);
}

}  // namespace fssim
