// The compiled extension `fssim._fssim`: the bindings of each part (bind_*.cpp), and the C++
// loop the Python benchmark times beside a Python loop (python/bench/step_overhead.py).
// The pure-Python package `fssim` (python/fssim/__init__.py) re-exports it with helpers.

#include "fssim/util/provenance.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

void bindBench(pyb::module_& m) {
  m.def(
      "_bench_cxx_steps",
      [](SimRef& s, long n) {
        const SimUse use(s, "_bench_cxx_steps");
        pyb::gil_scoped_release release;
        Simulation& sim = *use;
        for (long i = 0; i < n; ++i) sim.step();
      },
      pyb::arg("sim"), pyb::arg("n"),
      "Benchmark reference: n calls of the C++ Simulation::step() in a C++ loop (GIL released).");
}

}  // namespace fssim::py

PYBIND11_MODULE(_fssim, m) {
  using namespace fssim::py;
  m.doc() = "fssim's compiled core (see the `fssim` package for the documented API).";
  m.attr("__version__") = fssim::provenance().fssim_version;
  m.def(
      "provenance", [] { return fromJsonText(fssim::provenanceJson().dump()); },
      "What this module was built from and runs on (the \"provenance\" of summary.json and\n"
      "`fssim --version`): dict with fssim_version, git_revision, mujoco_version, mujoco_header.");
  bindErrors(m);
  bindModel(m);
  bindScenario(m);
  bindRun(m);
  bindSimulation(m);
  bindAnalysis(m);
  bindRender(m);
  bindBench(m);
  bindLab(m);
}
