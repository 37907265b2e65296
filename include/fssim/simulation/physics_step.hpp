#pragma once
/// @file physics_step.hpp
/// @brief One physics step for a loop that already keeps d's forward pass current.
///
/// The scenario loop calls mj_forward after every step (devices, recording and captures read the
/// current derived quantities), then changes only the controls (d->ctrl, and possibly
/// qfrc_applied / xfrc_applied) before the next step. mj_step would then redo the position and
/// velocity stages of that same state. stepAfterForward() redoes only what the controls change
/// (actuation, acceleration, constraints, acceleration sensors) and integrates: the result is
/// bit for bit that of mj_step (tested), one position and velocity stage cheaper.
///
/// Precondition: d->qpos, qvel, act and the passive forces are those of d's last mj_forward (as
/// after mj_forward; mj_step leaves the last RK4 stage's quantities instead). Falls back to
/// mj_step for the implicit integrator (MuJoCo 2.2 does not expose it on its own) and whenever
/// constraints are active (d->nefc > 0: contacts, joint limits), where the constraint solver's
/// result is not reproduced bit for bit by the shortened pass (1e-13 apart, measured), and for a
/// bad state (NaN or huge qpos/qvel, which mj_step's checks reset). Not done: mj_step's
/// forward/inverse comparison (mjENBL_FWDINV) and its step timer.

#include <mujoco/mujoco.h>

namespace fssim {

/// Integrates d by one step from its current forward pass with its current controls.
void stepAfterForward(const mjModel* m, mjData* d);

}  // namespace fssim
