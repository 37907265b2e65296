#include "fssim/model/model_options.hpp"

namespace fssim {

double effectiveTimestep(const Testbed& tb, double timestep) {
  return timestep > 0 ? timestep : tb.timestep;
}

ModelOptions testbedModelOptions(const Testbed& tb) {
  ModelOptions o;
  o.bearing = tb.bearing;
  o.timestep = tb.timestep;
  return o;
}

}  // namespace fssim
