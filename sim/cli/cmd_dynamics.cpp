// `fssim dynamics TESTBED.yaml [--q ...] [--qdot ...] [--base x,y,yaw | x,y,z,qw,qx,qy,qz]`:
// the analytic model's H0, H0m, Hm, C, the base twist from momentum conservation and the
// system CoM at one state, as JSON with its ordering and frames (docs/NOTATION.md).
#include <fmt/format.h>

#include <Eigen/Core>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli/command.hpp"
#include "fssim/dynamics/state_report.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::cli {
namespace {

using json = nlohmann::ordered_json;

struct DynamicsArgs {
  std::string testbed;
  std::string q, qdot, base, bearing, output;
};

std::function<int()> setupDynamics(CLI::App& app) {
  auto a = std::make_shared<DynamicsArgs>();
  app.add_option("testbed", a->testbed, "testbed description (models/*.yaml)")->required();
  app.add_option("--q", a->q, "joint positions, comma-separated [rad or m] (default: 0)");
  app.add_option("--qdot", a->qdot, "joint rates, comma-separated [rad/s or m/s] (default: 0)");
  app.add_option("--base", a->base,
                 "base pose: x,y,yaw (planar, CoM at the file's height) or x,y,z,qw,qx,qy,qz "
                 "(default: 0,0,0)");
  app.add_option("--bearing", a->bearing, "bearing model for gravity (default: the file's)")
      ->check(CLI::IsMember({"ideal", "contact", "free"}));
  app.add_option("-o,--output", a->output, "JSON file to write (default: stdout)");
  return [a] {
    if (!a->output.empty()) checkOutputFile(a->output, "-o");
    const Testbed tb = loadTestbed(a->testbed);
    dyn::StateQuery query;
    if (!a->bearing.empty()) query.bearing = parseBearingModel(a->bearing);
    if (!a->q.empty()) query.q = parseNumberList(a->q, "--q");
    if (!a->qdot.empty()) query.qdot = parseNumberList(a->qdot, "--qdot");
    if (!a->base.empty()) query.base = parseNumberList(a->base, "--base");
    dyn::StateReport report;
    try {
      report = dyn::evaluateState(tb, query);
    } catch (const InputError& e) {
      if (e.file() != query.source) throw;
      flagError(e.key(), e.message());  // "--q: expected 4 joint values, got 2"
    }
    const json out = dyn::stateReportJson(report);
    const std::string text = out.dump(2) + "\n";
    if (a->output.empty())
      std::fwrite(text.data(), 1, text.size(), stdout);
    else
      writeFileAtomic(a->output, text);
    return kOk;
  };
}

const Registrar reg({"dynamics", "analytic floating-base model at one state (JSON)", 30,
                     setupDynamics});

}  // namespace
}  // namespace fssim::cli
