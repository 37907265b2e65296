// Command-line values checked before anything runs: numbers, output folders and files
// (command.hpp).
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "cli/command.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/model/yaml_util.hpp"

namespace fssim::cli {

void flagError(const std::string& flag, const std::string& message) {
  throw InputError(flag, 0, "", message);
}

double parseNumber(const std::string& text, const std::string& flag) {
  double x = 0.0;
  std::size_t used = 0;
  try {
    x = std::stod(text, &used);
  } catch (const std::exception&) {
    flagError(flag, fmt::format("'{}' is not a number", text));
  }
  if (text.find_first_not_of(" \t", used) != std::string::npos)
    flagError(flag, fmt::format("'{}' is not a number", text));
  if (!std::isfinite(x)) flagError(flag, fmt::format("'{}' is not a finite number", text));
  return x;
}

Eigen::VectorXd parseNumberList(const std::string& text, const std::string& flag) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(parseNumber(item, flag));
  if (!text.empty() && text.back() == ',') flagError(flag, fmt::format("'{}' ends with ','", text));
  return Eigen::Map<Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
}

namespace {

// A CLI11 check: "" when `text` is a finite number v with v > 0 (or v >= 0 when `zero_ok`).
std::string numberProblem(const std::string& text, bool zero_ok) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v))
    return fmt::format("'{}' is not a number", text);
  if (zero_ok ? v < 0.0 : v <= 0.0)
    return fmt::format("{} must be {}", text, zero_ok ? "0 or more" : "greater than 0");
  return "";
}

}  // namespace

CLI::Validator positiveNumber() {
  return CLI::Validator([](std::string& s) { return numberProblem(s, false); }, "NUMBER > 0");
}

CLI::Validator nonNegativeNumber() {
  return CLI::Validator([](std::string& s) { return numberProblem(s, true); }, "NUMBER >= 0");
}

void checkOutputFolder(const std::filesystem::path& dir, const std::string& flag) {
  if (const std::string why = outputFolderProblem(dir); !why.empty()) flagError(flag, why);
}

void checkOutputFile(const std::filesystem::path& file, const std::string& flag) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    flagError(flag, fmt::format("'{}' is an existing folder, not a file", file.string()));
  checkOutputFolder(file.parent_path(), flag);
}

}  // namespace fssim::cli
