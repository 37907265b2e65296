// `fssim model TESTBED.yaml [-o OUT] [--format mjcf|urdf] [--bearing ideal|contact|free]
// [--base root|fixed|floating|planar]`: MJCF generation (default) or URDF export.
#include <fmt/format.h>

#include <cstdio>

#include "cli/command.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/urdf.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::cli {
namespace {

struct ModelArgs {
  std::string testbed;
  std::string output;
  std::string format = "mjcf";
  std::string bearing;
  std::string integrator = "RK4";
  double timestep = 0.0;
  int offwidth = 1280;
  int offheight = 720;
  std::string base = "root";
  std::vector<const CLI::Option*> mjcf_only, urdf_only;
};

// A flag of the other format is bad input: exit 2 naming it, nothing written.
void checkFormatFlags(const ModelArgs& a) {
  const bool urdf = a.format == "urdf";
  for (const CLI::Option* o : urdf ? a.mjcf_only : a.urdf_only)
    if (o->count() > 0)
      flagError(o->get_name(), fmt::format("applies to --format {} only (the output format is {})",
                                           urdf ? "mjcf" : "urdf", a.format));
}

int writeModel(const ModelArgs& a, const std::string& text, const std::string& summary) {
  if (a.output.empty()) {
    std::fwrite(text.data(), 1, text.size(), stdout);
  } else {
    writeFileAtomic(a.output, text);
    std::fprintf(stderr, "%s\n", fmt::format("wrote {} {}", a.output, summary).c_str());
  }
  return kOk;
}

int runMjcf(const ModelArgs& a, const Testbed& tb) {
  ModelOptions opt;
  opt.bearing = a.bearing.empty() ? tb.bearing : parseBearingModel(a.bearing);
  opt.integrator = parseIntegrator(a.integrator);
  opt.timestep = a.timestep;
  opt.offwidth = a.offwidth;
  opt.offheight = a.offheight;
  const std::string xml = generateMjcf(tb, opt);
  // Compile before writing: a model MuJoCo rejects (or warns about) is never written.
  const MjModelPtr m = compileMjcf(xml);
  return writeModel(a, xml,
                    fmt::format("({} bearings): {} bodies, {} joints, {} dof, mass {:.6g} kg",
                                toString(opt.bearing), m->nbody, m->njnt, m->nv, tb.totalMass()));
}

int runUrdf(const ModelArgs& a, const Testbed& tb) {
  UrdfOptions opt;
  opt.base = parseUrdfBase(a.base);
  const std::string urdf = generateUrdf(tb, opt);
  // MuJoCo's own URDF loader must accept it (with no warning) before it is written.
  const MjModelPtr m = compileUrdf(urdf);
  return writeModel(
      a, urdf,
      fmt::format("(URDF, {} base): {} links, {} joints, mass {:.6g} kg", toString(opt.base),
                  tb.numJoints() + (opt.base == UrdfBase::Root ? 1 : 2),
                  tb.numJoints() + (opt.base == UrdfBase::Root ? 0 : 1), tb.totalMass()));
}

std::function<int()> setupModel(CLI::App& app) {
  auto a = std::make_shared<ModelArgs>();
  app.add_option("testbed", a->testbed, "testbed description (models/*.yaml)")->required();
  app.add_option("-o,--output", a->output, "model file to write (default: stdout)");
  app.add_option("--format", a->format,
                 "mjcf (MuJoCo model, the default) or urdf (SPART, Pinocchio, ROS, MuJoCo's URDF "
                 "loader; docs/URDF.md)")
      ->check(CLI::IsMember({"mjcf", "urdf"}));
  a->mjcf_only = {
      app.add_option("--bearing", a->bearing, "MJCF bearing model (default: the file's)")
          ->check(CLI::IsMember({"ideal", "contact", "free"})),
      app.add_option("--integrator", a->integrator, "MJCF: MuJoCo integrator")
          ->check(CLI::IsMember({"Euler", "RK4", "implicit"})),
      app.add_option("--timestep", a->timestep, "MJCF: physics step [s] (default: the file's)")
          ->check(positiveNumber()),
      app.add_option("--offwidth", a->offwidth, "MJCF: offscreen render width")
          ->check(positiveNumber()),
      app.add_option("--offheight", a->offheight, "MJCF: offscreen render height")
          ->check(positiveNumber())};
  a->urdf_only = {app.add_option("--base", a->base,
                                 "URDF base: root (the default: SPART, Pinocchio with a root "
                                 "joint, ROS), fixed, floating or planar (docs/URDF.md)")
                      ->check(CLI::IsMember({"root", "fixed", "floating", "planar"}))};
  return [a] {
    checkFormatFlags(*a);
    if (!a->output.empty()) checkOutputFile(a->output, "-o");
    const Testbed tb = loadTestbed(a->testbed);
    return a->format == "urdf" ? runUrdf(*a, tb) : runMjcf(*a, tb);
  };
}

const Registrar reg({"model", "generate the MuJoCo MJCF model of a testbed, or export it as URDF",
                     10, setupModel});

}  // namespace
}  // namespace fssim::cli
