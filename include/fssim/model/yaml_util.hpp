#pragma once
/// @file yaml_util.hpp
/// @brief Strict reading of YAML input files: every error names the file, the line and the key,
/// unknown keys get a "did you mean", and numbers must be finite. Used by the testbed and the
/// scenario loaders.

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <vector>

#include "fssim/util/error.hpp"  // InputError, which most of this file's users throw

namespace fssim {

/// Levenshtein distance, for "did you mean" suggestions.
int editDistance(const std::string& a, const std::string& b);
/// The one candidate that is `word` with a suffix ("direction_deg" for "direction"; "" when
/// several are), else the closest of `candidates` to `word` if it is close enough to be a
/// likely typo (edit distance at most max(2, |word|/3)), else the one candidate that starts with
/// `word` (at least 3 characters), else "".
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

/// A position in a YAML file: the file name and a key path for messages ("arms[0].links[2]").
struct YamlCtx {
  std::string file;
  std::string path;

  /// Context of a child key / element.
  YamlCtx operator/(const std::string& key) const;
  YamlCtx operator[](std::size_t i) const;
  /// 1-based line of `n` (0 when the node has no mark).
  static int line(const YAML::Node& n);
  [[noreturn]] void fail(const YAML::Node& at, const std::string& message) const;
};

/// Loads a YAML file; a parse error becomes InputError with the parser's line, and so does a key
/// that appears twice in one mapping at any depth (yaml-cpp keeps the first silently): the
/// message names the key path and both lines.
YAML::Node loadYamlFile(const std::string& path);

/// Requires `n` to be a map whose keys are all in `allowed` (unknown key: error with a
/// suggestion) and that contains every key in `required`.
void checkMap(const YAML::Node& n, const YamlCtx& ctx, const std::vector<std::string>& allowed,
              const std::vector<std::string>& required = {});

double readDouble(const YAML::Node& n, const YamlCtx& ctx);
double readPositive(const YAML::Node& n, const YamlCtx& ctx);
double readNonNegative(const YAML::Node& n, const YamlCtx& ctx);
int readInt(const YAML::Node& n, const YamlCtx& ctx);
bool readBool(const YAML::Node& n, const YamlCtx& ctx);
std::string readString(const YAML::Node& n, const YamlCtx& ctx);
/// A name of the testbed or scenario (the character set of fssim/model/names.hpp).
std::string readName(const YAML::Node& n, const YamlCtx& ctx);
/// The text of a map key `k` found in the map at `ctx`: a key that is a list or a map (e.g.
/// `[a, b]: 1`) or null is an error naming its line.
std::string readKey(const YAML::Node& k, const YamlCtx& ctx);
/// A fixed-size sequence of finite numbers.
Eigen::VectorXd readVector(const YAML::Node& n, const YamlCtx& ctx, int size);
Eigen::Vector3d readVector3(const YAML::Node& n, const YamlCtx& ctx);
/// Reads `key` of map `m` if present, else returns `fallback`.
double readDoubleOr(const YAML::Node& m, const std::string& key, const YamlCtx& ctx,
                    double fallback);
/// A value that must be one of `choices`.
std::string readChoice(const YAML::Node& n, const YamlCtx& ctx,
                       const std::vector<std::string>& choices);

}  // namespace fssim
