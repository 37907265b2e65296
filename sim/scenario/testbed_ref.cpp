#include "scenario/testbed_ref.hpp"

#include <fmt/format.h>

#include <optional>

#include "fssim/model/testbed_loader.hpp"
#include "fssim/util/data_paths.hpp"
#include "scenario/scenario_readers.hpp"

namespace fssim::scenario_detail {

namespace {

// Maps merge key by key; anything else replaces what the file had.
void mergeInto(YAML::Node base, const YAML::Node& over) {
  for (const auto& kv : over) {
    const std::string k = kv.first.as<std::string>();
    if (base[k] && base[k].IsMap() && kv.second.IsMap()) {
      mergeInto(base[k], kv.second);
    } else {
      base[k] = YAML::Clone(kv.second);
    }
  }
}

// Splits "arms[0].links[2].mass" into keys and indices.
std::vector<std::string> splitKeyPath(const std::string& path) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!cur.empty()) out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

// The override node responsible for the testbed key path `path`, if the scenario set it.
std::optional<YAML::Node> overrideAt(const YAML::Node& overrides, const std::string& path) {
  YAML::Node n;
  n.reset(overrides);  // the scenario's own nodes, which carry its line numbers
  const std::vector<std::string> keys = splitKeyPath(path);
  if (keys.empty()) return std::nullopt;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!n.IsMap()) return n;  // a replaced scalar or list holds the offending value
    const YAML::Node next = n[keys[i]];
    if (!next) return std::nullopt;
    n.reset(next);  // rebind (operator= would overwrite the node's content)
  }
  return n;
}

}  // namespace

std::filesystem::path resolveTestbedFile(const std::string& name,
                                         const std::filesystem::path& scenario,
                                         const YAML::Node& at, const YamlCtx& ctx) {
  std::vector<std::filesystem::path> tried;
  if (auto p = findDataFile(name, scenario, &tried)) return *p;
  std::string list;
  for (const auto& t : tried) list += (list.empty() ? "" : ", ") + t.string();
  ctx.fail(at, fmt::format("testbed file '{}' not found (looked for {}; set FSSIM_DATA_DIR to "
                           "the folder that holds models/)",
                           name, list));
}

ResolvedTestbed readTestbed(const YAML::Node& n, const YamlCtx& ctx,
                            const std::filesystem::path& scenario) {
  YAML::Node file_node;
  file_node.reset(n);
  YAML::Node overrides;
  // A default-constructed YAML::Node counts as defined: keep whether the key was written.
  const bool has_overrides = n.IsMap() && n["overrides"];
  if (n.IsMap()) {
    checkMap(n, ctx, {"file", "overrides"}, {"file"});
    file_node.reset(n["file"]);  // rebind, not assign: operator= would overwrite `n`
    if (has_overrides) overrides.reset(n["overrides"]);  // a missing key's node cannot be bound
    if (has_overrides && !overrides.IsMap())
      (ctx / "overrides").fail(overrides, "expected a map of testbed keys");
  }
  const YamlCtx fctx = n.IsMap() ? ctx / "file" : ctx;
  const std::filesystem::path path =
      resolveTestbedFile(readString(file_node, fctx), scenario, file_node, fctx);
  // A fresh load of its own, merged in place: the file's nodes keep their line numbers (a clone
  // would drop them, and every testbed error would say line 1).
  YAML::Node doc = loadYamlFile(path.string());
  if (!doc.IsMap()) throw InputError(path.string(), 1, "", "a testbed file must be a map of keys");
  if (has_overrides) mergeInto(doc, overrides);
  try {
    return {parseTestbed(doc, path.string()), path.string()};
  } catch (const InputError& e) {
    if (has_overrides) {
      if (auto at = overrideAt(overrides, e.key())) {
        // The testbed's message; without a line, its whole text (the testbed file named).
        throw InputError(ctx.file, YamlCtx::line(*at), (ctx / "overrides" / e.key()).path,
                         e.line() > 0 ? e.message() : std::string(e.what()), e.kind());
      }
    }
    throw;
  }
}

}  // namespace fssim::scenario_detail
