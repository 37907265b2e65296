// fssim.Scenario (a loaded scenario file), and where shipped files are found (data folders).

#include <fmt/format.h>

#include "fssim/sections/builtin_sections.hpp"
#include "fssim/util/data_paths.hpp"
#include "py_common.hpp"
#include "py_types.hpp"

namespace fssim::py {

namespace fs = std::filesystem;

fs::path inputPath(const fs::path& p) {
  std::error_code ec;
  if (p.is_absolute() || fs::exists(p, ec)) return p;
  const fs::path shipped = shippedFile(p);
  return fs::exists(shipped, ec) ? shipped : p;
}

namespace {

// A copy of `s` running `tb` instead (same link names, in the same order).
ScenarioRef withTestbed(const ScenarioRef& r, const Testbed& tb) {
  const Testbed& old = r.s->testbed;
  bool same = tb.numJoints() == old.numJoints();
  for (int i = 0; same && i < tb.numJoints(); ++i) same = tb.links[i].name == old.links[i].name;
  if (!same)
    throw pyb::value_error(fmt::format("testbed {} does not have the links of {}'s testbed {}",
                                       tb.name, r.s->name, old.name));
  auto s = std::make_shared<Scenario>(*r.s);
  s->testbed = tb;
  return {s};
}

ScenarioRef withSeed(const ScenarioRef& r, uint64_t seed) {
  auto s = std::make_shared<Scenario>(*r.s);
  s->seed = seed;
  return {s};
}

}  // namespace

void bindScenario(pyb::module_& m) {
  m.def(
      "data_dirs",
      [] {
        std::vector<std::string> out;
        for (const auto& d : dataDirs()) out.push_back(d.string());
        return out;
      },
      "The data folders shipped models and scenarios are looked up in, in order:\n"
      "$FSSIM_DATA_DIR, <prefix>/share/fssim, the trees above the executable, and the folders\n"
      "above this module holding models/ and scenarios/ (the installed package ships them).");
  m.def(
      "data_file", [](const fs::path& rel) { return inputPath(rel).string(); }, pyb::arg("path"),
      "`path` itself when it exists, else the shipped file of that relative name\n"
      "(e.g. 'scenarios/default.yaml') from the data folders.");
  m.def(
      "default_scenario", [] { return defaultScenarioPath().string(); },
      "The default scenario, scenarios/default.yaml of the data folders (`fssim run`).");

  pyb::class_<ScenarioRef>(m, "Scenario",
                           "A scenario file (scenarios/*.yaml) loaded and validated: testbed,\n"
                           "bearing model, integrator, commands, captures, outputs, renders.\n"
                           "Immutable; with_testbed() and with_seed() return edited copies.")
      .def(pyb::init([](const fs::path& path) {
             return ScenarioRef{std::make_shared<const Scenario>(loadScenario(inputPath(path)))};
           }),
           pyb::arg("path"),
           "Loads a scenario; a relative path not found from the current folder is looked up\n"
           "in the data folders. fssim.InputError names file, line and key.")
      .def_property_readonly("name", [](const ScenarioRef& r) { return r.s->name; })
      .def_property_readonly("file", [](const ScenarioRef& r) { return r.s->file; })
      .def_property_readonly("testbed_file", [](const ScenarioRef& r) { return r.s->testbed_file; })
      .def_property_readonly(
          "testbed", [](const ScenarioRef& r) { return r.s->testbed; },
          "the testbed it runs, overrides applied (a copy)")
      .def_property_readonly("bearing", [](const ScenarioRef& r) { return toString(r.s->bearing); })
      .def_property_readonly("integrator",
                             [](const ScenarioRef& r) { return toString(r.s->integrator); })
      .def_property_readonly(
          "timestep", [](const ScenarioRef& r) { return r.s->timestep; }, "[s]")
      .def_property_readonly(
          "duration", [](const ScenarioRef& r) { return r.s->duration; }, "[s]")
      .def_property_readonly("steps", [](const ScenarioRef& r) { return r.s->steps; })
      .def_property_readonly("seed", [](const ScenarioRef& r) { return r.s->seed; })
      .def_property_readonly(
          "output_dir", [](const ScenarioRef& r) { return r.s->outputs.dir.string(); },
          "where `fssim run` writes by default")
      .def_property_readonly(
          "has_reactionless",
          [](const ScenarioRef& r) { return r.s->sections.count("reactionless") > 0; })
      .def("with_testbed", &withTestbed, pyb::arg("testbed"),
           "A copy running `testbed` (e.g. Testbed.with_link(...)), which must have the same\n"
           "links in the same order. Everything else (commands, plan, devices) is kept as loaded.")
      .def("with_seed", &withSeed, pyb::arg("seed"), "A copy with another random seed.")
      .def("__repr__", [](const ScenarioRef& r) {
        return fmt::format("<fssim.Scenario {} ({} s, {} bearings) from {}>", r.s->name,
                           r.s->duration, toString(r.s->bearing), r.s->file);
      });
}

}  // namespace fssim::py
