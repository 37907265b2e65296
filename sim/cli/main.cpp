// fssim: command-line entry. Subcommands live in sim/cli/cmd_*.cpp.
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "cli/command.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/mujoco_messages.hpp"
#include "fssim/model/yaml_util.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::cli {

std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}

int guarded(const std::string& cmd, const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "fssim %s: error: %s\n", cmd.c_str(), e.what());
    return kBadInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fssim %s: error: %s\n", cmd.c_str(), e.what());
    return kFailure;
  }
}

}  // namespace fssim::cli

int main(int argc, char** argv) {
  using namespace fssim::cli;
  CLI::App app{"fssim: digital twin of the NPS Floating Spacecraft Simulator with MARSMAN arms"};
  app.set_version_flag("--version", fssim::versionText(),
                       "fssim, git revision and MuJoCo versions");
  app.require_subcommand(1);
  // MuJoCo's warnings are collected (never printed on stdout or logged to MUJOCO_LOG.TXT), its
  // errors thrown as fssim::MujocoError.
  fssim::installMujocoHandlers();
  auto& cmds = registry();
  std::sort(cmds.begin(), cmds.end(),
            [](const Command& a, const Command& b) { return a.order < b.order; });
  std::function<int()> action;
  for (auto& c : cmds) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    auto run = c.setup(*sub);
    sub->callback(
        [&action, run, name = c.name] { action = [run, name] { return guarded(name, run); }; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kBadInput;
  }
  const int code = action ? action() : kBadInput;
  // FSSIM_STATS=1: how many times this command compiled a MuJoCo model (docs/SCENARIOS.md).
  if (const char* stats = std::getenv("FSSIM_STATS"); stats && *stats && *stats != '0')
    std::fprintf(stderr, "fssim: %ld model compilation(s)\n", fssim::mjcfCompileCount());
  if (const std::size_t n = fssim::mujocoWarningCount(); n > 0) {
    const std::vector<std::string> w = fssim::mujocoWarnings();
    std::fprintf(stderr, "fssim: MuJoCo warned %zu time%s%s%s\n", n, n == 1 ? "" : "s",
                 w.empty() ? "" : "; first: ", w.empty() ? "" : w.front().c_str());
  }
  return code;
}
