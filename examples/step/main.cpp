// Opens a scenario (default: the installed default scenario), steps it from outside one
// second at a time, and prints the base pose.
//
//   fssim_step_example [SCENARIO.yaml]
#include <cstdio>
#include <exception>

#include "fssim/simulation/simulation.hpp"

int main(int argc, char** argv) {
  try {
    const auto sim = fssim::Simulation::open(argc > 1 ? argv[1] : fssim::defaultScenarioPath());
    std::printf("scenario %s: %d links, dt %g s, %ld steps\n", sim->scenario().name.c_str(),
                sim->numLinks(), sim->timestep(), sim->totalSteps());
    // The scenario's own command plan for its first 4 s, printed every second.
    for (double t = 1.0; t <= 4.0; t += 1.0) {
      sim->advanceTo(t);
      const fssim::BaseState b = sim->base();
      std::printf("t = %4.1f s  base x %+.6f m  y %+.6f m  yaw %+.6f rad\n", sim->time(),
                  b.p_I_B.x(), b.p_I_B.y(), b.yaw);
    }
    return sim->diverged() ? 1 : 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fssim_step_example: %s\n", e.what());
    return 2;
  }
}
