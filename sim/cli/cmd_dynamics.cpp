// `fssim dynamics TESTBED.yaml [--q ...] [--qdot ...] [--base x,y,yaw | x,y,z,qw,qx,qy,qz]`:
// the analytic model's H0, H0m, Hm, C, the base twist from momentum conservation and the
// system CoM at one state, as JSON with its ordering and frames (docs/NOTATION.md).
#include <fmt/format.h>

#include <Eigen/Core>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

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

// "a,b,c" -> numbers; InputError naming the option otherwise.
Eigen::VectorXd parseList(const std::string& text, const std::string& key) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (item.find_first_not_of(" \t", used) != std::string::npos)
        throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw InputError("command line", 0, key, fmt::format("'{}' is not a number", item));
    }
  }
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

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
    const Testbed tb = loadTestbed(a->testbed);
    dyn::StateQuery query;
    if (!a->bearing.empty()) query.bearing = parseBearingModel(a->bearing);
    if (!a->q.empty()) query.q = parseList(a->q, "--q");
    if (!a->qdot.empty()) query.qdot = parseList(a->qdot, "--qdot");
    if (!a->base.empty()) query.base = parseList(a->base, "--base");
    const json out = dyn::stateReportJson(dyn::evaluateState(tb, query));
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
