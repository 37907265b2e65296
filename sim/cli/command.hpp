#pragma once
// Subcommand registry of the fssim executable. Each sim/cli/cmd_*.cpp registers one subcommand
// with a static Registrar, so adding a command touches no other file.

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace fssim::cli {

/// Exit codes of every subcommand.
enum Exit : int { kOk = 0, kFailure = 1, kBadInput = 2 };

/// A subcommand: `setup` adds options to its CLI11 sub-app and returns the action to run.
struct Command {
  std::string name;
  std::string help;
  int order;  ///< position in --help
  std::function<std::function<int()>(CLI::App&)> setup;
};

std::vector<Command>& registry();

struct Registrar {
  explicit Registrar(Command c) { registry().push_back(std::move(c)); }
};

/// Runs `body`, mapping fssim::InputError to exit 2 and other exceptions to exit 1, each with a
/// one-line message on stderr prefixed "fssim <cmd>: error: ".
int guarded(const std::string& cmd, const std::function<int()>& body);

}  // namespace fssim::cli
