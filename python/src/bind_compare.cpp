// fssim.compare (analytic vs simulated base drift, `fssim compare`) and fssim.reactionless
// (`fssim reactionless`): the subcommands' library calls, their JSON reports as dicts, their
// files only when asked for.

#include <fmt/format.h>

#include "fssim/jobs/compare_job.hpp"
#include "fssim/jobs/reactionless_job.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/provenance.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace {

namespace fs = std::filesystem;
using OptPath = std::optional<fs::path>;

/// A finished comparison (immutable: its arrays are views).
struct ComparisonRef {
  compare::Comparison c;
  std::vector<std::string> files, notices;
};

pyb::array posesView(const std::vector<Eigen::Vector3d>& v, pyb::handle owner) {
  constexpr pyb::ssize_t kD = sizeof(double);
  static const double empty[3] = {0, 0, 0};
  return viewOf(v.empty() ? empty : v.front().data(), {static_cast<pyb::ssize_t>(v.size()), 3},
                {static_cast<pyb::ssize_t>(sizeof(Eigen::Vector3d)), kD}, owner);
}

std::unique_ptr<ComparisonRef> runCompare(const pyb::object& scenario, double max_duration,
                                          const OptPath& output, bool plots, bool progress) {
  jobs::CompareJob job;
  job.scenario = scenarioArg(scenario, "scenario");
  job.max_duration = max_duration;
  job.progress = progress;
  job.dir = output;
  job.plots = plots;
  auto out = std::make_unique<ComparisonRef>();
  pyb::gil_scoped_release release;
  jobs::CompareResult res = jobs::runCompare(job);
  out->c = std::move(res.comparison);
  for (const auto& f : res.written.files) out->files.push_back(f.string());
  out->notices = res.written.notices;
  return out;
}

pyb::object runReactionless(const pyb::object& scenario, bool naive, const OptPath& output,
                            bool render) {
  jobs::ReactionlessJob job;
  job.scenario = scenarioArg(scenario, "scenario");
  job.naive = naive;
  job.write_files = output.has_value();
  job.dir = output.value_or(fs::path());
  job.render = render;
  std::string json;
  {
    pyb::gil_scoped_release release;
    const jobs::ReactionlessResult res = jobs::runReactionless(job);
    if (const RunResult* r = res.stoppedRun())
      throw std::runtime_error(fmt::format("the run of {} stopped at {:.3f} s: {}",
                                           res.stoppedScenario().name, r->t_end, r->error));
    json = res.json();
    if (output) jobs::writeReactionlessReport(res);
  }
  return fromJsonText(json);
}

}  // namespace

void bindCompare(pyb::module_& m) {
  pyb::class_<ComparisonRef>(
      m, "Comparison",
      "Analytic vs simulated base drift of one run (fssim.compare).\n\n"
      "report: compare.json as a dict; t (N,), sim (N, 3) x, y, yaw and\n"
      "tracks {name: (N, 3)} (analytic, frozen[, informed]): read-only views.")
      .def_property_readonly(
          "report",
          [](const ComparisonRef& r) {
            nlohmann::ordered_json j = compare::reportJson(r.c);
            j["provenance"] = provenanceJson();  // as compare.json (writeComparison)
            return fromJson(j);
          },
          "compare.json as a dict")
      .def_property_readonly(
          "table", [](const ComparisonRef& r) { return compare::formatTable(r.c); },
          "the table `fssim compare` prints")
      .def_property_readonly("complete", [](const ComparisonRef& r) { return r.c.complete; })
      .def_property_readonly(
          "t",
          [](pyb::object self) {
            const auto& t = self.cast<const ComparisonRef&>().c.t;
            return viewOf(t.data(), {static_cast<pyb::ssize_t>(t.size())},
                          {static_cast<pyb::ssize_t>(sizeof(double))}, self);
          },
          "sample times [s] (N,)")
      .def_property_readonly(
          "sim",
          [](pyb::object self) { return posesView(self.cast<const ComparisonRef&>().c.sim, self); },
          "simulated base x, y [m], yaw [rad] (N, 3)")
      .def_property_readonly(
          "tracks",
          [](pyb::object self) {
            pyb::dict d;
            for (const auto& tr : self.cast<const ComparisonRef&>().c.tracks)
              d[pyb::str(tr.name)] = posesView(tr.pose, self);
            return d;
          },
          "predicted base x, y, yaw per prediction (N, 3)")
      .def_readonly("files", &ComparisonRef::files, "files written (output=...)")
      .def_readonly("notices", &ComparisonRef::notices, "e.g. gnuplot not found");
  m.def("compare", &runCompare, pyb::arg("scenario"), pyb::kw_only(),
        pyb::arg("max_duration") = 0.0, pyb::arg("output") = pyb::none(), pyb::arg("plots") = false,
        pyb::arg("progress") = false,
        "Runs `scenario` (path or fssim.Scenario) with a state row per step and compares the\n"
        "analytic base drift with the simulated one, as `fssim compare` (docs/COMPARE.md).\n"
        "Returns an fssim.Comparison; output: write compare.json, compare.csv (and with\n"
        "plots, the gnuplot PNGs) there. GIL released.");
}

void bindReactionless(pyb::module_& m) {
  m.def("reactionless", &runReactionless, pyb::arg("scenario"), pyb::kw_only(),
        pyb::arg("naive") = true, pyb::arg("output") = pyb::none(), pyb::arg("render") = false,
        "Plans the scenario's `reactionless:` goal, runs it through the devices and (naive=True)\n"
        "the naive move beside it, as `fssim reactionless` (docs/REACTIONLESS.md). Returns\n"
        "reactionless.json as a dict; output: write both runs' files and reactionless.json\n"
        "there (render: with their render requests). RuntimeError when a run diverges.");
}

}  // namespace fssim::py
