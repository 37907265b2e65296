#pragma once
/// @file run_model.hpp
/// @brief A run's model: the compiled model (fssim/model/compiled_model.hpp: immutable, shared
/// by the run, its recorders and renders, and other runs of the same scenario) and, only when
/// the run must change model fields between steps, the run's own mutable copy of its mjModel.
///
/// The copy is mj_copyModel of the compiled mjModel, made once at open: bit for bit the same
/// model, so a run on its copy gives the same numbers as one on the compiled model until a
/// field of the copy changes. get() is the model the run steps and reads (the copy when there
/// is one); restore() puts every field of the copy back to the compiled model's (a reset).
/// Which runs need a copy is decided in one place, runNeedsOwnModel.

#include <mujoco/mujoco.h>

#include "fssim/model/compiled_model.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/scenario/scenario.hpp"

namespace fssim {

class RunModel {
 public:
  RunModel() = default;
  /// Runs on `cm`; with `own_copy`, on a copy of cm->mj() made here. Throws
  /// std::runtime_error when MuJoCo cannot allocate the copy.
  RunModel(CompiledModelPtr cm, bool own_copy);

  /// The model this run steps and reads: its copy, else the compiled one.
  const mjModel* get() const { return copy_ ? copy_.get() : cm_->mj(); }
  /// The run's own copy, whose fields the run may change between steps; nullptr without one.
  mjModel* mutableCopy() { return copy_.get(); }
  bool owned() const { return copy_ != nullptr; }
  /// Every field of the copy back to the compiled model's (mj_copyModel into the copy's own
  /// buffer: no allocation); nothing to do without a copy.
  void restore();

 private:
  CompiledModelPtr cm_;
  MjModelPtr copy_;
};

/// Whether a run of `s` changes model fields between steps and so needs its own copy. Each
/// feature that does names its condition here: base thrusters (the base body's mass falls as
/// their gas is spent, devices::BaseActuatorSet::spendGas) and a `capture:` (its latch's weld).
bool runNeedsOwnModel(const Scenario& s);

}  // namespace fssim
