#pragma once
// Subcommand registry of the fssim executable. Each sim/cli/cmd_*.cpp registers one subcommand
// with a static Registrar, so adding a command touches no other file.

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <filesystem>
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

/// Bad input on the command line: an InputError whose message names the flag, e.g.
/// `--q: '1;2' is not a number` (file() is the flag, no line, no key).
[[noreturn]] void flagError(const std::string& flag, const std::string& message);

/// A finite number from the text of `flag` ("1e-3", not "nan", "inf", "1;2" or "").
double parseNumber(const std::string& text, const std::string& flag);
/// "a,b,c" -> finite numbers (parseNumber each).
Eigen::VectorXd parseNumberList(const std::string& text, const std::string& flag);

/// CLI11 checks with messages a user can read (CLI11's own print the range up to 1.8e308):
/// "'abc' is not a number", "0 must be greater than 0" / "-1 must be 0 or more".
CLI::Validator positiveNumber();
CLI::Validator nonNegativeNumber();

/// An output folder given with `flag`: refused (flagError) when it names an existing file.
void checkOutputFolder(const std::filesystem::path& dir, const std::string& flag);
/// An output file given with `flag`: refused when it names an existing folder.
void checkOutputFile(const std::filesystem::path& file, const std::string& flag);

}  // namespace fssim::cli
