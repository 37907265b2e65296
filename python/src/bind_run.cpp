// fssim.RunResult (a finished run as numpy arrays: read-only views of what it recorded) and
// fssim.run (a whole scenario, optionally writing the files of `fssim run`).

#include <fmt/format.h>

#include <cstddef>

#include "cli/run_outputs.hpp"
#include "fssim/model/mujoco_messages.hpp"
#include "fssim/simulation/outputs.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/error.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

namespace fs = std::filesystem;

constexpr pyb::ssize_t kD = sizeof(double);

pyb::array stateView(pyb::object self) {
  const StateSamples& st = self.cast<const RunRef&>().r.state;
  return viewOf(st.values.data(), {st.rows(), st.cols()}, {kD * st.cols(), kD}, self);
}

pyb::array columnView(pyb::object self, int c) {
  const StateSamples& st = self.cast<const RunRef&>().r.state;
  return viewOf(st.values.data() + c, {st.rows()}, {kD * st.cols()}, self);
}

pyb::dict stateDict(pyb::object self) {
  const StateSamples& st = self.cast<const RunRef&>().r.state;
  pyb::dict d;
  for (int c = 0; c < st.cols(); ++c) d[pyb::str(st.columns[c])] = columnView(self, c);
  return d;
}

// Field `member` of every telemetry record, as a strided view of the records.
template <class T>
pyb::array recordField(pyb::object self, T TelemetryRecord::*member) {
  const auto& log = self.cast<const RunRef&>().r.telemetry;
  static const TelemetryRecord probe{};
  const auto offset =
      reinterpret_cast<const char*>(&(probe.*member)) - reinterpret_cast<const char*>(&probe);
  const char* base = log.empty() ? reinterpret_cast<const char*>(&probe)
                                 : reinterpret_cast<const char*>(log.data());
  return viewOf(reinterpret_cast<const T*>(base + offset), {static_cast<pyb::ssize_t>(log.size())},
                {static_cast<pyb::ssize_t>(sizeof(TelemetryRecord))}, self);
}

pyb::dict telemetryDict(pyb::object self) {
  pyb::dict d;
  d["t"] = recordField(self, &TelemetryRecord::t);
  d["link"] = recordField(self, &TelemetryRecord::link);
  d["position"] = recordField(self, &TelemetryRecord::position);
  d["velocity"] = recordField(self, &TelemetryRecord::velocity);
  d["torque"] = recordField(self, &TelemetryRecord::torque);
  d["checksum"] = recordField(self, &TelemetryRecord::checksum);
  d["accepted"] = recordField(self, &TelemetryRecord::accepted);
  d["t_received"] = recordField(self, &TelemetryRecord::t_received);
  return d;
}

// captures.csv's columns (outputs.hpp's layout), as new arrays (labels as a list).
pyb::dict capturesDict(const RunRef& run) {
  const auto& caps = run.r.captures;
  const auto n = static_cast<pyb::ssize_t>(caps.size());
  const std::vector<std::string> names = captureValueColumns(run.scenario->testbed);
  std::vector<Eigen::VectorXd> cols(names.size(), Eigen::VectorXd(n));
  Eigen::VectorXd t(n);
  std::vector<std::string> labels;
  pyb::array_t<bool> at_rest(n);
  std::vector<double> v;
  for (pyb::ssize_t i = 0; i < n; ++i) {
    const CaptureRecord& c = caps[static_cast<std::size_t>(i)];
    t[i] = c.t;
    labels.push_back(c.label);
    at_rest.mutable_data()[i] = c.at_rest;
    captureValues(c, v);
    for (std::size_t k = 0; k < names.size(); ++k) cols[k][i] = v[k];
  }
  pyb::dict d;
  d["t"] = copyVector(t);
  d["label"] = labels;
  d["at_rest"] = at_rest;
  for (std::size_t k = 0; k < names.size(); ++k) d[pyb::str(names[k])] = copyVector(cols[k]);
  return d;
}

// fssim.InputError naming `arg` when `dir` cannot become an output folder (`fssim run -o`'s
// check, made before a run).
void checkOutputArg(const fs::path& dir, const std::string& arg) {
  if (const std::string why = outputFolderProblem(dir); !why.empty())
    throw InputError("<python>", 0, arg, why);
}

std::vector<std::string> writeFiles(RunRef& run, const fs::path& dir, bool render, bool progress) {
  checkOutputArg(dir, "dir");
  {
    pyb::gil_scoped_release release;
    // The run's own compiled model renders its stills (a Simulation is not needed again).
    cli::writeRunAndRenders(*run.model, *run.scenario, run.r, dir,
                            render ? run.scenario->render : std::vector<RenderRequest>{}, progress);
  }
  std::vector<std::string> out;
  for (const auto& f : run.r.files) out.push_back(f.string());
  return out;
}

const char* kRunDoc =
    "A finished run (fssim.run, Simulation.run): what `fssim run` records, as numpy arrays.\n\n"
    "state: (rows, cols) float64, columns state_columns (the state CSV's); state_dict():\n"
    "column name -> (rows,) array; telemetry: dict of the telemetry CSV's columns (link as an\n"
    "index into link_names); captures: dict of the captures CSV's columns; summary: the dict\n"
    "of summary.json. The run is immutable, so state and telemetry arrays are read-only views\n"
    "of it (no copy); captures are small copies. write(dir) writes the files of `fssim run`.";

}  // namespace

std::shared_ptr<RunRef> runToEnd(Simulation& sim, double max_duration, int state_every,
                                 bool progress) {
  auto run = std::make_shared<RunRef>();
  run->scenario = sim.scenarioPtr();
  run->model = sim.modelPtr();
  RunOptions o;
  o.write_files = false;
  o.progress = progress;
  o.max_duration = max_duration;
  o.state_every = state_every;
  // MuJoCo's warnings go into the run's summary (its own count: MujocoWarningScope), as in the
  // CLI, not to the terminal. Idempotent.
  installMujocoHandlers();
  pyb::gil_scoped_release release;
  run->r = runSimulation(sim, o);
  return run;
}

void bindRun(pyb::module_& m) {
  m.def("_check_output_folder", &checkOutputArg, pyb::arg("dir"), pyb::arg("arg"),
        "fssim.InputError naming `arg` when `dir` cannot become an output folder.");
  pyb::class_<RunRef, std::shared_ptr<RunRef>>(m, "RunResult", kRunDoc)
      .def_property_readonly("scenario", [](const RunRef& r) { return ScenarioRef{r.scenario}; })
      .def_property_readonly(
          "complete", [](const RunRef& r) { return r.r.complete; },
          "the run reached its end (False: diverged, see error)")
      .def_property_readonly("error", [](const RunRef& r) { return r.r.error; })
      .def_property_readonly(
          "t_end", [](const RunRef& r) { return r.r.t_end; }, "[s]")
      .def_property_readonly("steps", [](const RunRef& r) { return r.r.steps; })
      .def_property_readonly(
          "wall_seconds", [](const RunRef& r) { return r.r.wall_seconds; },
          "simulation wall time (no files, no renders) [s]")
      .def_property_readonly("link_names",
                             [](const RunRef& r) {
                               std::vector<std::string> n;
                               for (const auto& L : r.scenario->testbed.links) n.push_back(L.name);
                               return n;
                             })
      .def_property_readonly("state", &stateView, "(rows, cols) float64, read-only view")
      .def_property_readonly("state_columns", [](const RunRef& r) { return r.r.state.columns; })
      .def(
          "column",
          [](pyb::object self, const std::string& name) {
            return columnView(self, self.cast<const RunRef&>().r.state.column(name));
          },
          pyb::arg("name"), "One state column (rows,), a read-only view (IndexError: no such).")
      .def("state_dict", &stateDict, "Every state column by name: (rows,) read-only views.")
      .def_property_readonly("telemetry", &telemetryDict,
                             "The telemetry CSV's columns (views): t, link (int32), position,\n"
                             "velocity, torque, checksum (float32, as sent), accepted (bool),\n"
                             "t_received (-1: never arrived)")
      .def_property_readonly(
          "captures", [](const RunRef& r) { return capturesDict(r); },
          "The captures CSV's columns (t, label, at_rest, base_*, <leaf>_*,\n"
          "q_<link> readings, qtrue_<link>)")
      .def_property_readonly(
          "summary", [](const RunRef& r) { return fromJsonText(summaryJson(*r.scenario, r.r)); },
          "summary.json as a dict")
      .def(
          "summary_json", [](const RunRef& r) { return summaryJson(*r.scenario, r.r); },
          "The bytes of summary.json.")
      .def(
          "state_csv", [](const RunRef& r) { return stateCsv(r.r.state); },
          "The bytes of state.csv.")
      .def(
          "telemetry_csv", [](const RunRef& r) { return telemetryCsv(*r.scenario, r.r); },
          "The bytes of telemetry.csv.")
      .def(
          "captures_csv", [](const RunRef& r) { return capturesCsv(*r.scenario, r.r); },
          "The bytes of captures.csv.")
      .def(
          "format_summary", [](const RunRef& r) { return formatSummary(*r.scenario, r.r); },
          "The stdout summary of `fssim run`.")
      .def("write", &writeFiles, pyb::arg("dir"), pyb::kw_only(), pyb::arg("render") = true,
           pyb::arg("progress") = false,
           "Writes the files of `fssim run` into `dir` (state.csv, telemetry.csv, captures.csv,\n"
           "summary.json; with render, the scenario's render requests); returns their paths.")
      .def_property_readonly(
          "files",
          [](const RunRef& r) {
            std::vector<std::string> out;
            for (const auto& f : r.r.files) out.push_back(f.string());
            return out;
          },
          "files written by write() / fssim.run(output=...)")
      .def_property_readonly(
          "notices", [](const RunRef& r) { return r.r.notices; },
          "what the last write() left out and why (e.g. stills past a shortened run's end)")
      .def("__repr__", [](const RunRef& r) {
        return fmt::format("<fssim.RunResult {} {} s, {} steps, {} state rows{}>", r.scenario->name,
                           r.r.t_end, r.r.steps, r.r.state.rows(),
                           r.r.complete ? "" : ", INCOMPLETE");
      });
}

}  // namespace fssim::py
