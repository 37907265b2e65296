// fssim.Simulation over the step API (fssim/simulation/simulation.hpp), and fssim.BaseState.
// Reads of the live state are copies (the next step overwrites it); a BaseState is a snapshot,
// so its arrays are views of it.

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "py_common.hpp"
#include "py_types.hpp"
#include "sim_values.hpp"

namespace fssim::py {

namespace {

namespace fs = std::filesystem;

// Wall time between two looks at Python's signal handlers during a long stepping call.
constexpr auto kSignalPeriod = std::chrono::milliseconds(50);
// Steps between two readings of the clock.
constexpr long kClockStride = 64;

// Runs up to n steps (fewer at the scenario's end) with the GIL released, taking it back every
// kSignalPeriod of wall time to run Python's signal handlers: Ctrl-C raises KeyboardInterrupt
// from the call (the steps done stay done). `asked`: the caller asked to move on, so a
// simulation that has already ended is an error rather than nothing done. RuntimeError when the
// simulation diverged (before or during the call). Returns the steps done.
long stepFor(Simulation& sim, long n, bool asked) {
  if (sim.diverged()) throw std::runtime_error("the simulation diverged: " + sim.error());
  if (asked && sim.finished())
    throw std::runtime_error(
        fmt::format("the scenario has ended (step {} of {}): reset() or end "
                    "here",
                    sim.stepIndex(), sim.totalSteps()));
  long done = 0;
  while (done < n && !sim.finished() && !sim.diverged()) {
    {
      pyb::gil_scoped_release release;
      const auto until = std::chrono::steady_clock::now() + kSignalPeriod;
      do {
        sim.step();
        ++done;
      } while (done < n && !sim.finished() && !sim.diverged() &&
               (done % kClockStride != 0 || std::chrono::steady_clock::now() < until));
    }
    if (PyErr_CheckSignals() != 0) throw pyb::error_already_set();
  }
  if (sim.diverged()) throw std::runtime_error(sim.error());
  return done;
}

// A finite argument `arg` [unit], else a ValueError naming it.
double finiteArg(double v, const char* call, const char* arg) {
  if (!std::isfinite(v))
    throw pyb::value_error(fmt::format("{}: {} = {} is not finite", call, arg, v));
  return v;
}

std::unique_ptr<SimRef> openScenario(const pyb::object& scenario, bool run_plan, int min_w,
                                     int min_h) {
  OpenOptions o;
  o.run_plan = run_plan;
  o.min_offwidth = min_w;
  o.min_offheight = min_h;
  std::shared_ptr<const Scenario> s = scenarioArg(scenario, "scenario");
  auto r = std::make_unique<SimRef>();
  pyb::gil_scoped_release release;
  r->sim = std::make_unique<Simulation>(std::move(s), o);
  return r;
}

std::unique_ptr<SimRef> openTestbed(const pyb::object& testbed, std::optional<std::string> bearing,
                                    const std::string& integrator, double timestep, uint64_t seed,
                                    const pyb::object& q_initial, const pyb::object& base_initial,
                                    double ground_rate_hz) {
  const Testbed tb = testbedArg(testbed, "testbed");
  TestbedOptions o;
  if (bearing) o.bearing = parseBearingModel(*bearing);
  o.integrator = parseIntegrator(integrator);
  o.timestep = timestep;
  o.seed = seed;
  o.q_initial = vectorArg(q_initial, "q_initial");
  const Eigen::VectorXd b = vectorArg(base_initial, "base_initial");
  if (b.size() != 0 && b.size() != 3)
    throw pyb::value_error("base_initial: expected x, y [m], yaw [rad]");
  if (b.size() == 3) o.base_initial = b;
  o.ground_rate_hz = ground_rate_hz;
  auto r = std::make_unique<SimRef>();
  pyb::gil_scoped_release release;
  r->sim = std::make_unique<Simulation>(tb, o);
  return r;
}

const char* kSimDoc =
    "One compiled simulation of the testbed, stepped from Python (the step API of `fssim run`).\n\n"
    "Open a scenario: Simulation('scenarios/default.yaml') runs its command plan (run_plan=False:\n"
    "the plan is not sent, only the velocity commands you send; the scenario's closed loops\n"
    "(control:) still run and own their links); Simulation.from_testbed(...) has no plan and no\n"
    "end.\n"
    "One step() = update_devices() (ground-station tick, firmware, servo loops, telemetry at t)\n"
    "+ integrate() (physics from t to t + dt). Reads (q, base, momentum, ...) are copies of the\n"
    "state at time; a later step does not change them. Deterministic: same scenario, seed and\n"
    "calls give the same numbers bit for bit.";

// Commands and stepping. Each call holds the simulation for its whole length (SimUse).
void addStepping(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def(
       "step",
       [](S& s) {
         const SimUse sim(s, "step");
         sim->step();
         if (sim->diverged()) throw std::runtime_error(sim->error());
       },
       "One physics step: update_devices() then integrate(). RuntimeError when the simulation\n"
       "diverges in it (or had diverged) or the scenario has ended.")
      .def(
          "step",
          [](S& s, long n) {
            if (n < 0) throw pyb::value_error(fmt::format("step: n = {} is negative", n));
            const SimUse sim(s, "step");
            return stepFor(*sim, n, n > 0);
          },
          pyb::arg("n"),
          "n steps (fewer at the scenario's end; GIL released, Ctrl-C stops it); returns the\n"
          "steps done. ValueError: n < 0; RuntimeError: diverged, or the scenario had ended.")
      .def(
          "advance_to",
          [](S& s, double t) {
            finiteArg(t, "advance_to", "t");
            const SimUse sim(s, "advance_to");
            return stepFor(*sim, sim->stepsTo(t), t > sim->time());
          },
          pyb::arg("t"),
          "Steps until time >= t [s] (never past the end; none when t is not ahead); returns\n"
          "the steps done. ValueError: t not finite; RuntimeError as step(n).")
      .def(
          "advance",
          [](S& s, double dt) {
            finiteArg(dt, "advance", "seconds");
            if (dt < 0)
              throw pyb::value_error(fmt::format("advance: seconds = {} is negative", dt));
            const SimUse sim(s, "advance");
            return stepFor(*sim, sim->stepsTo(sim->time() + dt), dt > 0);
          },
          pyb::arg("seconds"),
          "Steps for `seconds` of simulated time; returns the steps done. ValueError: seconds\n"
          "negative or not finite; RuntimeError as step(n).")
      .def(
          "update_devices", [](S& s) { SimUse(s, "update_devices")->updateDevices(); },
          "Stage 1 of a step.")
      .def(
          "integrate",
          [](S& s) {
            const SimUse sim(s, "integrate");
            sim->integrate();
            if (sim->diverged()) throw std::runtime_error(sim->error());
          },
          "Stage 2 of a step (RuntimeError when the simulation diverges in it).")
      .def(
          "reset", [](S& s) { SimUse(s, "reset")->reset(); },
          "Back to the initial state, devices fresh and seeded as at the start.");
}

// Reading the state and the motors.
void addStateReads(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def_property_readonly(
       "base",
       [](const S& s) {
         const SimUse sim(s, "base");
         return sim->base();
       },
       "fssim.BaseState now (a snapshot)")
      .def_property_readonly(
          "q",
          [](const S& s) {
            const SimUse sim(s, "q");
            Eigen::VectorXd q(sim->numLinks());
            for (int i = 0; i < sim->numLinks(); ++i) q[i] = sim->q(i);
            return copyVector(q);
          },
          "joint positions [rad] (n,), a copy")
      .def_property_readonly(
          "qdot",
          [](const S& s) {
            const SimUse sim(s, "qdot");
            Eigen::VectorXd v(sim->numLinks());
            for (int i = 0; i < sim->numLinks(); ++i) v[i] = sim->qdot(i);
            return copyVector(v);
          },
          "joint rates [rad/s] (n,), a copy")
      .def_property_readonly(
          "qpos",
          [](const S& s) {
            const SimUse sim(s, "qpos");
            return copyVector(Eigen::Map<const Eigen::VectorXd>(sim->data()->qpos, sim->mj()->nq));
          },
          "MuJoCo qpos (nq,), a copy")
      .def_property_readonly(
          "qvel",
          [](const S& s) {
            const SimUse sim(s, "qvel");
            return copyVector(Eigen::Map<const Eigen::VectorXd>(sim->data()->qvel, sim->mj()->nv));
          },
          "MuJoCo qvel (nv,), a copy")
      .def_property_readonly(
          "output_torques",
          [](const S& s) {
            const SimUse sim(s, "output_torques");
            return copyVector(sim->outputTorques());
          },
          "motor output torques decided at the last update_devices [N m] (n,)")
      .def_property_readonly(
          "torque_readings",
          [](const S& s) {
            const SimUse sim(s, "torque_readings");
            Eigen::VectorXd t(sim->numLinks());
            for (int i = 0; i < sim->numLinks(); ++i) t[i] = sim->torqueReading(i);
            return copyVector(t);
          },
          "the torque sensors' last readings through the HX711 chain [N m] (n,)");
}

// Reading the devices and the telemetry; running to the end.
void addReads(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def_property_readonly(
          "emitted_telemetry",
          [](const S& s) {
            const SimUse sim(s, "emitted_telemetry");
            return emitted(*sim);
          },
          "datagrams the firmwares sent at the last update_devices:\n"
          "list of (link, t_sent, 16 bytes)")
      .def_property_readonly(
          "received_telemetry",
          [](const S& s) {
            const SimUse sim(s, "received_telemetry");
            return received(*sim);
          },
          "what reached the ground station at the last update_devices: list\n"
          "of (link, t_sent, t_received, position, velocity, torque, checksum)")
      .def_property_readonly(
          "heard_positions",
          [](const S& s) {
            const SimUse sim(s, "heard_positions");
            return copyVector(sim->groundStation().heardPositions());
          },
          "newest joint position the ground station heard per link [rad] (n,)")
      .def(
          "capture_mocap",
          [](S& s) {
            const SimUse sim(s, "capture_mocap");
            return mocapDict(sim->captureMocap());
          },
          "A VICON capture of the current state with the scenario's noise: dict with t, base\n"
          "(x, y, theta) (3,), ee (k, 3), ee_names. Each call draws from the mocap's stream.")
      .def_property_readonly(
          "momentum",
          [](const S& s) {
            const SimUse sim(s, "momentum");
            return copyVector(sim->momentum());
          },
          "[P; L]: linear [kg m/s] and angular about the system CoM\n"
          "[kg m^2/s], in I (6,) (the state CSV's P_*, L_*)")
      .def_property_readonly(
          "center_of_mass",
          [](const S& s) {
            const SimUse sim(s, "center_of_mass");
            return copyVector(sim->centerOfMass());
          },
          "system CoM in I [m] (3,)")
      .def(
          "run",
          [](S& s, double max_duration, int state_every, bool progress) {
            if (!(finiteArg(max_duration, "run", "max_duration") >= 0))
              throw pyb::value_error(fmt::format(
                  "run: max_duration = {} is negative (0: to the scenario's end)", max_duration));
            if (state_every < 0)
              throw pyb::value_error(fmt::format(
                  "run: state_every = {} is negative (0: the scenario's)", state_every));
            const SimUse sim(s, "run");
            return runToEnd(*sim, max_duration, state_every, progress);
          },
          pyb::kw_only(), pyb::arg("max_duration") = 0.0, pyb::arg("state_every") = 0,
          pyb::arg("progress") = false,
          "Runs the scenario from the current state to its end with the recorders of\n"
          "`fssim run` (GIL released); returns an fssim.RunResult. Nothing is written.\n"
          "max_duration > 0 shortens it [s]; ValueError: negative or not finite.")
      .def("__repr__", [](const S& s) {
        const SimUse sim(s, "__repr__");
        return fmt::format("<fssim.Simulation {} t={} s, step {}/{}>", sim->scenario().name,
                           sim->time(), sim->stepIndex(), sim->totalSteps());
      });
}

// Time, the end and the commands.
void addTimeAndCommands(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def_property_readonly(
          "time",
          [](const S& s) {
            const SimUse sim(s, "time");
            return sim->time();
          },
          "k dt [s]")
      .def_property_readonly("step_index",
                             [](const S& s) {
                               const SimUse sim(s, "step_index");
                               return sim->stepIndex();
                             })
      .def_property_readonly(
          "timestep", [](const S& s) { return s.sim->timestep(); }, "[s]")
      .def_property_readonly(
          "total_steps",
          [](const S& s) {
            const SimUse sim(s, "total_steps");
            return sim->totalSteps();
          },
          "steps of the scenario; -1 without one")
      .def_property_readonly("finished",
                             [](const S& s) {
                               const SimUse sim(s, "finished");
                               return sim->finished();
                             })
      .def_property_readonly("diverged",
                             [](const S& s) {
                               const SimUse sim(s, "diverged");
                               return sim->diverged();
                             })
      .def_property_readonly(
          "error",
          [](const S& s) -> std::string {
            const SimUse sim(s, "error");
            return sim->error();
          },
          "why the simulation stopped ('' while it runs)")
      .def(
          "end_after",
          [](S& s, long steps) {
            const SimUse sim(s, "end_after");
            sim->endAfter(steps);
          },
          pyb::arg("steps"),
          "Ends the run after `steps` steps (a shortened run; at most the scenario's end).\n"
          "ValueError: steps before the current step.")
      .def(
          "send_velocity_command",
          [](S& s, const pyb::object& link, double w) {
            const SimUse sim(s, "send_velocity_command");
            const int i = linkArg(sim->model().testbed(), link, "link");
            if (sim->loopCommands(i))
              throw pyb::value_error(fmt::format(
                  "send_velocity_command: link '{}' is commanded by the scenario's closed loop "
                  "(control:); it takes no other command",
                  sim->model().testbed().links[static_cast<std::size_t>(i)].name));
            sim->sendVelocityCommand(i, w);
          },
          pyb::arg("link"), pyb::arg("rad_per_s"),
          "The ground station sends `rad_per_s` to `link` (name or index) now; the firmware\n"
          "takes it at its next 10 Hz tick (joint-limit rule, driver limits). ValueError for a\n"
          "link one of the scenario's closed loops commands.");
}

}  // namespace

void bindSimulation(pyb::module_& m) {
  bindBaseState(m);
  using S = SimRef;
  pyb::class_<S> c(m, "Simulation", kSimDoc);
  c.def(pyb::init(&openScenario), pyb::arg("scenario"), pyb::kw_only(), pyb::arg("run_plan") = true,
        pyb::arg("min_offwidth") = 0, pyb::arg("min_offheight") = 0,
        "Opens a scenario (a path, looked up in the data folders when not found, or an\n"
        "fssim.Scenario): compiles its model once and checks it (fssim.InputError at the\n"
        "scenario key). min_offwidth/min_offheight: the largest render() size you will ask.")
      .def_static("from_testbed", &openTestbed, pyb::arg("testbed"), pyb::kw_only(),
                  pyb::arg("bearing") = pyb::none(), pyb::arg("integrator") = "RK4",
                  pyb::arg("timestep") = 0.0, pyb::arg("seed") = 0,
                  pyb::arg("q_initial") = pyb::none(), pyb::arg("base_initial") = pyb::none(),
                  pyb::arg("ground_rate_hz") = 0.0,
                  "A testbed (path or fssim.Testbed) without a scenario: no plan, no end time,\n"
                  "default devices. bearing: default the file's; timestep [s] (0: the file's);\n"
                  "q_initial (n,) [rad]; base_initial x, y [m], yaw [rad].")
      .def_property_readonly("scenario",
                             [](const S& s) { return ScenarioRef{s.sim->scenarioPtr()}; })
      .def_property_readonly("testbed", [](const S& s) { return s.sim->model().testbed(); })
      .def_property_readonly("bearing",
                             [](const S& s) { return toString(s.sim->model().options().bearing); })
      .def_property_readonly("num_links", [](const S& s) { return s.sim->numLinks(); })
      .def_property_readonly("link_names",
                             [](const S& s) {
                               std::vector<std::string> n;
                               for (const auto& L : s.sim->model().testbed().links)
                                 n.push_back(L.name);
                               return n;
                             })
      .def_property_readonly("runs_plan", [](const S& s) { return s.sim->runsPlan(); });
  addTimeAndCommands(c);
  addStepping(c);
  addStateReads(c);
  addReads(c);
}

}  // namespace fssim::py
