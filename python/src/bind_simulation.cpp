// fssim.Simulation over the step API (fssim/simulation/simulation.hpp), and fssim.BaseState.
// Reads of the live state are copies (the next step overwrites it); a BaseState is a snapshot,
// so its arrays are views of it.

#include <fmt/format.h>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

namespace fs = std::filesystem;

int linkIndex(const Simulation& sim, const pyb::object& link) {
  const Testbed& tb = sim.model().testbed();
  if (pyb::isinstance<pyb::str>(link)) {
    const std::string name = link.cast<std::string>();
    const int i = tb.linkIndex(name);
    if (i < 0) throw pyb::key_error(fmt::format("no link '{}' in testbed {}", name, tb.name));
    return i;
  }
  return link.cast<int>();  // checked by the simulation
}

std::unique_ptr<SimRef> openScenario(const pyb::object& scenario, bool run_plan, int min_w,
                                     int min_h) {
  OpenOptions o;
  o.run_plan = run_plan;
  o.min_offwidth = min_w;
  o.min_offheight = min_h;
  std::shared_ptr<const Scenario> s;
  if (pyb::isinstance<ScenarioRef>(scenario)) {
    s = scenario.cast<const ScenarioRef&>().s;
  } else {
    const fs::path path = inputPath(scenario.cast<fs::path>());
    pyb::gil_scoped_release release;
    s = std::make_shared<const Scenario>(loadScenario(path));
  }
  auto r = std::make_unique<SimRef>();
  pyb::gil_scoped_release release;
  r->sim = std::make_unique<Simulation>(std::move(s), o);
  return r;
}

std::unique_ptr<SimRef> openTestbed(const pyb::object& testbed, std::optional<std::string> bearing,
                                    const std::string& integrator, double timestep, uint64_t seed,
                                    const pyb::object& q_initial, const pyb::object& base_initial,
                                    double ground_rate_hz) {
  const Testbed tb = pyb::isinstance<Testbed>(testbed)
                         ? testbed.cast<const Testbed&>()
                         : loadTestbed(inputPath(testbed.cast<fs::path>()).string());
  TestbedOptions o;
  if (bearing) o.bearing = parseBearingModel(*bearing);
  o.integrator = parseIntegrator(integrator);
  o.timestep = timestep;
  o.seed = seed;
  o.q_initial = vectorArg(q_initial);
  const Eigen::VectorXd b = vectorArg(base_initial);
  if (b.size() != 0 && b.size() != 3)
    throw pyb::value_error("base_initial: expected x, y [m], yaw [rad]");
  if (b.size() == 3) o.base_initial = b;
  o.ground_rate_hz = ground_rate_hz;
  auto r = std::make_unique<SimRef>();
  pyb::gil_scoped_release release;
  r->sim = std::make_unique<Simulation>(tb, o);
  return r;
}

pyb::dict mocapDict(const devices::MocapSample& s) {
  pyb::dict d;
  d["t"] = s.t;
  d["base"] = copyVector(Eigen::Vector3d(s.base.x, s.base.y, s.base.theta));
  Eigen::MatrixXd ee(static_cast<Eigen::Index>(s.ee.size()), 3);
  for (std::size_t k = 0; k < s.ee.size(); ++k)
    ee.row(static_cast<Eigen::Index>(k)) << s.ee[k].x, s.ee[k].y, s.ee[k].theta;
  d["ee"] = copyMatrix(ee);
  d["ee_names"] = s.ee_names;
  return d;
}

pyb::list emitted(const Simulation& sim) {
  pyb::list out;
  for (const EmittedTelemetry& e : sim.emittedTelemetry())
    out.append(
        pyb::make_tuple(e.link, e.t_sent,
                        pyb::bytes(reinterpret_cast<const char*>(e.bytes.data()), e.bytes.size())));
  return out;
}

pyb::list received(const Simulation& sim) {
  pyb::list out;
  for (const ReceivedTelemetry& r : sim.receivedTelemetry())
    out.append(pyb::make_tuple(r.link, r.t_sent, r.t_received, r.value.position, r.value.velocity,
                               r.value.torque, r.value.checksum));
  return out;
}

void bindBaseState(pyb::module_& m) {
  using B = BaseState;
  pyb::class_<B> c(m, "BaseState",
                   "The base at one instant (a snapshot: its arrays are read-only views).");
  viewProperty(
      c, "p_I_B", [](const B& b) -> auto& { return b.p_I_B; }, "base CoM position in I [m] (3,)");
  viewProperty(
      c, "quat_IB", [](const B& b) -> auto& { return b.quat_IB; }, "orientation, w, x, y, z (4,)");
  viewProperty(
      c, "omega_I", [](const B& b) -> auto& { return b.omega_I; },
      "angular velocity in I [rad/s] (3,)");
  viewProperty(
      c, "v_I", [](const B& b) -> auto& { return b.v_I; }, "CoM velocity in I [m/s] (3,)");
  c.def_readonly("yaw", &B::yaw, "rotation of the base x axis about I z [rad]")
      .def("__repr__", [](const B& b) {
        return fmt::format("<fssim.BaseState x={} y={} yaw={}>", b.p_I_B.x(), b.p_I_B.y(), b.yaw);
      });
}

const char* kSimDoc =
    "One compiled simulation of the testbed, stepped from Python (the step API of `fssim run`).\n\n"
    "Open a scenario: Simulation('scenarios/default.yaml') runs its command plan (run_plan=False:\n"
    "only the velocity commands you send); Simulation.from_testbed(...) has no plan and no end.\n"
    "One step() = update_devices() (ground-station tick, firmware, servo loops, telemetry at t)\n"
    "+ integrate() (physics from t to t + dt). Reads (q, base, momentum, ...) are copies of the\n"
    "state at time; a later step does not change them. Deterministic: same scenario, seed and\n"
    "calls give the same numbers bit for bit.";

// Commands and stepping.
void addStepping(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def(
       "step", [](S& s) { s.sim->step(); },
       "One physics step: update_devices() then integrate(). RuntimeError once diverged.")
      .def(
          "step",
          [](S& s, long n) {
            pyb::gil_scoped_release release;
            for (long i = 0; i < n && !s.sim->finished() && !s.sim->diverged(); ++i) s.sim->step();
          },
          pyb::arg("n"), "n steps (fewer at the scenario's end or on divergence; GIL released).")
      .def(
          "advance_to",
          [](S& s, double t) {
            pyb::gil_scoped_release release;
            return s.sim->advanceTo(t);
          },
          pyb::arg("t"), "Steps until time >= t [s] (never past the end); returns the steps done.")
      .def(
          "advance",
          [](S& s, double dt) {
            pyb::gil_scoped_release release;
            return s.sim->advanceTo(s.sim->time() + dt);
          },
          pyb::arg("seconds"), "Steps for `seconds` of simulated time; returns the steps done.")
      .def(
          "update_devices", [](S& s) { s.sim->updateDevices(); }, "Stage 1 of a step.")
      .def(
          "integrate", [](S& s) { s.sim->integrate(); }, "Stage 2 of a step.")
      .def(
          "reset", [](S& s) { s.sim->reset(); },
          "Back to the initial state, devices fresh and seeded as at the start.");
}

// A value per link, read by `f(i)`, as an (n,) copy.
template <typename F>
pyb::array_t<double> perLink(const SimRef& s, F f) {
  Eigen::VectorXd v(s.sim->numLinks());
  for (int i = 0; i < s.sim->numLinks(); ++i) v[i] = f(i);
  return copyVector(v);
}

// Reading the state and the motors.
void addStateReads(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def_property_readonly(
       "base", [](const S& s) { return s.sim->base(); }, "fssim.BaseState now (a snapshot)")
      .def_property_readonly(
          "q", [](const S& s) { return perLink(s, [&](int i) { return s.sim->q(i); }); },
          "joint positions [rad] (n,), a copy")
      .def_property_readonly(
          "qdot", [](const S& s) { return perLink(s, [&](int i) { return s.sim->qdot(i); }); },
          "joint rates [rad/s] (n,), a copy")
      .def_property_readonly(
          "qpos",
          [](const S& s) {
            return copyVector(
                Eigen::Map<const Eigen::VectorXd>(s.sim->data()->qpos, s.sim->mj()->nq));
          },
          "MuJoCo qpos (nq,), a copy")
      .def_property_readonly(
          "qvel",
          [](const S& s) {
            return copyVector(
                Eigen::Map<const Eigen::VectorXd>(s.sim->data()->qvel, s.sim->mj()->nv));
          },
          "MuJoCo qvel (nv,), a copy")
      .def_property_readonly(
          "output_torques", [](const S& s) { return copyVector(s.sim->outputTorques()); },
          "motor output torques decided at the last update_devices [N m] (n,)")
      .def_property_readonly(
          "torque_readings",
          [](const S& s) { return perLink(s, [&](int i) { return s.sim->torqueReading(i); }); },
          "the torque sensors' last readings through the HX711 chain [N m] (n,)");
}

// Reading the devices and the telemetry; running to the end.
void addReads(pyb::class_<SimRef>& c) {
  using S = SimRef;
  c.def_property_readonly(
          "emitted_telemetry", [](const S& s) { return emitted(*s.sim); },
          "datagrams the firmwares sent at the last update_devices:\n"
          "list of (link, t_sent, 16 bytes)")
      .def_property_readonly(
          "received_telemetry", [](const S& s) { return received(*s.sim); },
          "what reached the ground station at the last update_devices: list\n"
          "of (link, t_sent, t_received, position, velocity, torque, checksum)")
      .def_property_readonly(
          "heard_positions",
          [](const S& s) { return copyVector(s.sim->groundStation().heardPositions()); },
          "newest joint position the ground station heard per link [rad] (n,)")
      .def(
          "capture_mocap", [](S& s) { return mocapDict(s.sim->captureMocap()); },
          "A VICON capture of the current state with the scenario's noise: dict with t, base\n"
          "(x, y, theta) (3,), ee (k, 3), ee_names. Each call draws from the mocap's stream.")
      .def_property_readonly(
          "momentum", [](const S& s) { return copyVector(s.sim->momentum()); },
          "[P; L]: linear [kg m/s] and angular about the system CoM\n"
          "[kg m^2/s], in I (6,) (the state CSV's P_*, L_*)")
      .def_property_readonly(
          "center_of_mass", [](const S& s) { return copyVector(s.sim->centerOfMass()); },
          "system CoM in I [m] (3,)")
      .def(
          "run",
          [](S& s, double max_duration, int state_every, bool progress) {
            return runToEnd(*s.sim, max_duration, state_every, progress);
          },
          pyb::kw_only(), pyb::arg("max_duration") = 0.0, pyb::arg("state_every") = 0,
          pyb::arg("progress") = false,
          "Runs the scenario from the current state to its end with the recorders of\n"
          "`fssim run` (GIL released); returns an fssim.RunResult. Nothing is written.")
      .def("__repr__", [](const S& s) {
        return fmt::format("<fssim.Simulation {} t={} s, step {}/{}>", s.sim->scenario().name,
                           s.sim->time(), s.sim->stepIndex(), s.sim->totalSteps());
      });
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
      .def_property_readonly("runs_plan", [](const S& s) { return s.sim->runsPlan(); })
      .def_property_readonly(
          "time", [](const S& s) { return s.sim->time(); }, "k dt [s]")
      .def_property_readonly("step_index", [](const S& s) { return s.sim->stepIndex(); })
      .def_property_readonly(
          "timestep", [](const S& s) { return s.sim->timestep(); }, "[s]")
      .def_property_readonly(
          "total_steps", [](const S& s) { return s.sim->totalSteps(); },
          "steps of the scenario; -1 without one")
      .def_property_readonly("finished", [](const S& s) { return s.sim->finished(); })
      .def_property_readonly("diverged", [](const S& s) { return s.sim->diverged(); })
      .def_property_readonly(
          "error", [](const S& s) { return s.sim->error(); },
          "why the simulation stopped ('' while it runs)")
      .def(
          "end_after", [](S& s, long steps) { s.sim->endAfter(steps); }, pyb::arg("steps"),
          "Ends the run after `steps` steps (a shortened run).")
      .def(
          "send_velocity_command",
          [](S& s, const pyb::object& link, double w) {
            s.sim->sendVelocityCommand(linkIndex(*s.sim, link), w);
          },
          pyb::arg("link"), pyb::arg("rad_per_s"),
          "The ground station sends `rad_per_s` to `link` (name or index) now; the firmware\n"
          "takes it at its next 10 Hz tick (joint-limit rule, driver limits).");
  addStepping(c);
  addStateReads(c);
  addReads(c);
}

}  // namespace fssim::py
