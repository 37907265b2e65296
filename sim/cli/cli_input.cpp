// Command-line values checked before anything runs: numbers, output folders and files
// (command.hpp).
#include <fmt/format.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "cli/command.hpp"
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

void checkOutputFolder(const std::filesystem::path& dir, const std::string& flag) {
  std::error_code ec;
  if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec))
    flagError(flag, fmt::format("'{}' is an existing file, not a folder", dir.string()));
  // A parent that is a file: create_directories would fail after the run.
  for (auto p = dir.parent_path(); !p.empty() && p != p.parent_path(); p = p.parent_path())
    if (std::filesystem::exists(p, ec) && !std::filesystem::is_directory(p, ec))
      flagError(flag,
                fmt::format("'{}' is inside '{}', an existing file", dir.string(), p.string()));
}

void checkOutputFile(const std::filesystem::path& file, const std::string& flag) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    flagError(flag, fmt::format("'{}' is an existing folder, not a file", file.string()));
  checkOutputFolder(file.parent_path(), flag);
}

}  // namespace fssim::cli
