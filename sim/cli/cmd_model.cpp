// `fssim model TESTBED.yaml [-o OUT.xml] [--bearing ideal|contact|free]`: MJCF generation.
#include <fmt/format.h>

#include <cstdio>

#include "cli/command.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::cli {
namespace {

struct ModelArgs {
  std::string testbed;
  std::string output;
  std::string bearing;
  std::string integrator = "RK4";
  double timestep = 0.0;
  int offwidth = 1280;
  int offheight = 720;
};

std::function<int()> setupModel(CLI::App& app) {
  auto a = std::make_shared<ModelArgs>();
  app.add_option("testbed", a->testbed, "testbed description (models/*.yaml)")->required();
  app.add_option("-o,--output", a->output, "MJCF file to write (default: stdout)");
  app.add_option("--bearing", a->bearing, "bearing model (default: the file's)")
      ->check(CLI::IsMember({"ideal", "contact", "free"}));
  app.add_option("--integrator", a->integrator, "MuJoCo integrator")
      ->check(CLI::IsMember({"Euler", "RK4", "implicit"}));
  app.add_option("--timestep", a->timestep, "physics step [s] (default: the file's)")
      ->check(CLI::PositiveNumber);
  app.add_option("--offwidth", a->offwidth, "offscreen render width")->check(CLI::PositiveNumber);
  app.add_option("--offheight", a->offheight, "offscreen render height")
      ->check(CLI::PositiveNumber);
  return [a] {
    const Testbed tb = loadTestbed(a->testbed);
    MjcfOptions opt;
    opt.bearing = a->bearing.empty() ? tb.bearing : parseBearingModel(a->bearing);
    opt.integrator = a->integrator;
    opt.timestep = a->timestep;
    opt.offwidth = a->offwidth;
    opt.offheight = a->offheight;
    const std::string xml = generateMjcf(tb, opt);
    // Compile before writing: a model MuJoCo rejects (or warns about) is never written.
    const MjModelPtr m = compileMjcf(xml);
    if (a->output.empty()) {
      std::fwrite(xml.data(), 1, xml.size(), stdout);
    } else {
      writeFileAtomic(a->output, xml);
      std::fprintf(stderr, "%s\n",
                   fmt::format("wrote {} ({} bearings): {} bodies, {} joints, {} dof, mass {:.6g} kg",
                               a->output, toString(opt.bearing), m->nbody, m->njnt, m->nv,
                               tb.totalMass())
                       .c_str());
    }
    return kOk;
  };
}

const Registrar reg({"model", "generate the MuJoCo MJCF model of a testbed", 10, setupModel});

}  // namespace
}  // namespace fssim::cli
