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
/// after mj_forward; mj_step leaves the last RK4 stage's quantities instead). Constraints
/// (contacts, joint limits) take the shortened pass too: from the same forward pass the solver
/// gives the same result. What the shortened pass cannot reproduce is mj_step's position stage
/// renormalizing the free (and ball) joints' quaternions in qpos in place: where normalizing a
/// quaternion of qpos would change a bit (measured: about one step in six of a contact-bearing
/// run), and for the implicit integrator (MuJoCo 2.2 does not expose it on its own) and a bad
/// state (NaN or huge qpos/qvel, which mj_step's checks reset), it falls back to mj_step. Not
/// done: mj_step's forward/inverse comparison (mjENBL_FWDINV) and its step timer.

#include <mujoco/mujoco.h>

namespace fssim {

/// Integrates d by one step from its current forward pass with its current controls.
void stepAfterForward(const mjModel* m, mjData* d);

/// Whether stepAfterForward takes the shortened pass from d (else it calls mj_step): an explicit
/// integrator, a finite state, and every free or ball joint quaternion in qpos and every mocap
/// quaternion unit to the bit (mju_normalize4 leaves it unchanged).
bool shortenedPassApplies(const mjModel* m, const mjData* d);

}  // namespace fssim
