#include "fssim/simulation/physics_step.hpp"

#include <cstring>

namespace fssim {

namespace {
// MuJoCo's own test of a state value (mj_checkPos / mj_checkVel): NaN or beyond mjMAXVAL.
bool allFinite(const mjtNum* x, int n) {
  for (int i = 0; i < n; ++i)
    if (mju_isBad(x[i])) return false;
  return true;
}

// Whether mju_normalize4 would leave quaternion q unchanged, bit for bit.
bool isUnitToTheBit(const mjtNum* q) {
  mjtNum unit[4] = {q[0], q[1], q[2], q[3]};
  mju_normalize4(unit);
  return std::memcmp(unit, q, sizeof unit) == 0;
}

}  // namespace

bool shortenedPassApplies(const mjModel* m, const mjData* d) {
  if (m->opt.integrator != mjINT_EULER && m->opt.integrator != mjINT_RK4) return false;
  // A bad state makes mj_step's checks reset d: leave that to mj_step.
  if (!allFinite(d->qpos, m->nq) || !allFinite(d->qvel, m->nv)) return false;
  // mj_step's position stage renormalizes the free and ball joints' quaternions in qpos and the
  // mocap bodies' quaternions in place; when that changes a bit, every derived quantity of the
  // pass changes with it.
  for (int j = 0; j < m->njnt; ++j) {
    const int type = m->jnt_type[j];
    if (type != mjJNT_FREE && type != mjJNT_BALL) continue;
    if (!isUnitToTheBit(d->qpos + m->jnt_qposadr[j] + (type == mjJNT_FREE ? 3 : 0))) return false;
  }
  for (int b = 0; b < m->nmocap; ++b)
    if (!isUnitToTheBit(d->mocap_quat + 4 * b)) return false;
  return true;
}

void stepAfterForward(const mjModel* m, mjData* d) {
  if (!shortenedPassApplies(m, d)) {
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
