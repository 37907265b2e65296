#pragma once
/// @file model_options.hpp
/// @brief How a testbed becomes a MuJoCo model: the one options type from the scenario (or the
/// command line) through the MJCF generator (mjcf.hpp) to the compiled model
/// (compiled_model.hpp), and the one rule for its timestep.

#include "fssim/model/testbed.hpp"

namespace fssim {

/// Choices for one generated model.
struct ModelOptions {
  BearingModel bearing = BearingModel::Ideal;
  Integrator integrator = Integrator::RK4;
  double timestep = 0.0;  ///< [s]; 0 (or below): the testbed's (effectiveTimestep)
  int offwidth = 1280;    ///< offscreen framebuffer for renders of this model [px]
  int offheight = 720;
};

/// The timestep a model of `tb` runs at when asked for `timestep` [s]: that one when > 0, else
/// the testbed's. The one place "the scenario's timestep, else the testbed's" is decided.
double effectiveTimestep(const Testbed& tb, double timestep);

/// A testbed's own choices: its bearing model and timestep, the default integrator (RK4).
ModelOptions testbedModelOptions(const Testbed& tb);

}  // namespace fssim
