#include "fssim/sections/builtin_sections.hpp"
#include "fssim/sweep/case_builder.hpp"

#include <fmt/format.h>

#include <optional>
#include <stdexcept>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::sweep {

namespace {

// Why a path cannot be written (turned into an InputError at the path's line).
struct PathProblem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const char* kindOf(const YAML::Node& n) {
  if (n.IsMap()) return "a map";
  if (n.IsSequence()) return "a list";
  if (n.IsScalar()) return "a value";
  return "empty";
}

bool startsWith(const std::string& s, const std::string& p) { return s.rfind(p, 0) == 0; }

// a and b name the same node, or one lies inside the other.
bool related(const std::string& a, const std::string& b) {
  const auto inside = [](const std::string& x, const std::string& y) {
    return startsWith(x, y + ".") || startsWith(x, y + "[");
  };
  return a == b || inside(a, b) || inside(b, a);
}

// The message of an InputError without "file:line: " (and without "key 'k': " when asked).
std::string bare(const InputError& e, bool drop_key) {
  return drop_key ? e.message() : withoutLocation(e);
}

// A walk down a path: the node reached in the document, the same place in the source while it
// has one (have_src), and the index of the first step the walk created (-1: none yet).
struct Walk {
  YAML::Node n, src;
  bool have_src = false;
  int created = -1;
};

// Writes the value at `child` (the path's last node), refused when it holds a map or a list.
void setScalar(YAML::Node child, const std::string& where, const std::string& text) {
  if (child.IsMap() || child.IsSequence())
    throw PathProblem(fmt::format("'{}' is {}: a parameter sets one value", where, kindOf(child)));
  child = text;
}

// Step i, a list index: true when it was the last (the value written).
bool indexStep(Walk& w, const std::vector<PathStep>& steps, std::size_t i,
               const std::string& text) {
  const PathStep& st = steps[i];
  const std::string here = keyPathText(steps, i);
  if (!w.n.IsSequence())
    throw PathProblem(fmt::format("'{}' is {}, not a list", here, kindOf(w.n)));
  const auto idx = static_cast<std::size_t>(st.index);
  if (idx >= w.n.size())
    throw PathProblem(fmt::format("'{}' has {} entries: there is no [{}]", here, w.n.size(), idx));
  YAML::Node child = w.n[idx];
  YAML::Node schild;
  const YAML::Node& csrc = w.src;
  if (w.have_src && csrc.IsSequence() && idx < csrc.size())
    schild.reset(csrc[idx]);
  else
    w.have_src = false;
  if (i + 1 == steps.size()) {
    setScalar(child, keyPathText(steps, i + 1), text);
    return true;
  }
  w.n.reset(child);
  w.src.reset(schild);
  return false;
}

// Step i, a map key missing from the document: taken from the source where it has the key
// (lists are copied, since overrides replace them whole; maps merge), else created. True when
// it was the last (the value written).
bool createStep(Walk& w, const std::vector<PathStep>& steps, std::size_t i,
                const std::string& text, const YAML::Node& schild) {
  const PathStep& st = steps[i];
  const bool last = i + 1 == steps.size();
  const std::string next = keyPathText(steps, i + 1);
  if (w.have_src) {
    if (last) {
      if (!schild.IsScalar())
        throw PathProblem(
            fmt::format("'{}' is {}: a parameter sets one value", next, kindOf(schild)));
      w.n[st.key] = text;
      return true;
    }
    if (schild.IsSequence()) {
      w.n[st.key] = YAML::Clone(schild);
    } else if (schild.IsMap()) {
      w.n[st.key] = YAML::Node(YAML::NodeType::Map);
    } else {
      throw PathProblem(fmt::format("'{}' is a value, not a map or a list", next));
    }
    return false;
  }
  if (w.created < 0) w.created = static_cast<int>(i);
  if (last) {
    w.n[st.key] = text;
    return true;
  }
  if (steps[i + 1].index >= 0)
    throw PathProblem(fmt::format("there is no list '{}' to index", next));
  w.n[st.key] = YAML::Node(YAML::NodeType::Map);
  return false;
}

// Step i, a map key: true when it was the last (the value written).
bool keyStep(Walk& w, const std::vector<PathStep>& steps, std::size_t i,
             const std::string& text) {
  const PathStep& st = steps[i];
  if (!w.n.IsMap())
    throw PathProblem(fmt::format("'{}' is {}, not a map", keyPathText(steps, i), kindOf(w.n)));
  YAML::Node schild;
  const YAML::Node& csrc = w.src;  // const lookups never add keys to the source
  if (w.have_src && csrc.IsMap() && csrc[st.key])
    schild.reset(csrc[st.key]);
  else
    w.have_src = false;
  if (!w.n[st.key]) {
    if (createStep(w, steps, i, text, schild)) return true;
  } else if (i + 1 == steps.size()) {
    setScalar(w.n[st.key], keyPathText(steps, i + 1), text);
    return true;
  }
  YAML::Node child = w.n[st.key];
  w.n.reset(child);
  w.src.reset(schild);
  return false;
}

// Writes `text` at `steps` of `root` (a map); `source` is where nodes missing from `root` are
// taken from (the testbed file under the overrides; undefined for the scenario). Returns the
// index of the first step the write created (-1: the path existed).
int writeAt(YAML::Node root, const std::vector<PathStep>& steps, const std::string& text,
            const YAML::Node& source) {
  Walk w;
  w.n.reset(root);
  w.src.reset(source);
  w.have_src = source.IsDefined() && !source.IsNull();
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const bool done = steps[i].index >= 0 ? indexStep(w, steps, i, text)
                                          : keyStep(w, steps, i, text);
    if (done) return w.created;
  }
  return w.created;
}

}  // namespace

std::string withoutLocation(const InputError& e) {
  return e.key().empty() ? e.message() : fmt::format("key '{}': {}", e.key(), e.message());
}

CaseBuilder::CaseBuilder(const SweepSpec& spec) : spec_(spec) {
  try {
    scenario_text_ = readFile(spec.scenario);
  } catch (const std::exception& e) {
    throw InputError(spec.scenario.string(), 0, "", e.what());
  }
  base_ = parseScenario(loadYamlFile(spec.scenario.string()), spec.scenario);
  testbed_doc_ = loadYamlFile(base_.testbed_file);
}

std::vector<std::filesystem::path> CaseBuilder::inputFiles() const {
  return {spec_.scenario, base_.testbed_file};
}

uint64_t CaseBuilder::caseSeed(long i) const {
  return spec_.per_case_seed ? perCaseSeed(spec_.seed, i) : base_.seed;
}

int CaseBuilder::apply(YAML::Node& doc, const ParamPath& path, const Value& v) const {
  if (path.root == ParamPath::Root::Scenario) return writeAt(doc, path.steps, v.text, YAML::Node());
  // The testbed: through `testbed: {file, overrides}`.
  YAML::Node tb = doc["testbed"];
  if (!tb.IsMap()) {
    const std::string file = tb.Scalar();
    YAML::Node m(YAML::NodeType::Map);
    m["file"] = file;
    doc["testbed"] = m;
    tb.reset(doc["testbed"]);
  }
  if (!tb["overrides"]) tb["overrides"] = YAML::Node(YAML::NodeType::Map);
  const PathStep& top = path.steps.front();
  if (top.key == "link_types" && path.steps.size() > 1 && path.steps[1].index < 0 &&
      !testbed_doc_["link_types"][path.steps[1].key]) {
    std::vector<std::string> types;
    for (const auto& kv : testbed_doc_["link_types"]) types.push_back(kv.first.as<std::string>());
    const std::string hint = closestMatch(path.steps[1].key, types);
    std::string list;
    for (const auto& t : types) list += (list.empty() ? "" : ", ") + t;
    throw PathProblem(fmt::format("testbed '{}' has no link type '{}' (types: {}){}",
                                  base_.testbed.name, path.steps[1].key, list,
                                  hint.empty() ? "" : fmt::format("; did you mean '{}'?", hint)));
  }
  YAML::Node over = tb["overrides"];
  return writeAt(over, path.steps, v.text, testbed_doc_);
}

namespace {

// The key path (relative to `path`'s root) an InputError of the loaders points at, when it is
// about a node `path` wrote (at it, inside it, or a map containing it); nullopt otherwise.
std::optional<std::string> errorAt(const InputError& e, const ParamPath& path,
                                   const std::filesystem::path& scenario,
                                   const std::string& testbed_file) {
  std::string key = e.key();
  if (path.root == ParamPath::Root::Testbed && e.file() == testbed_file) {
    // The loader quotes an override by its testbed key, in the testbed file.
  } else if (e.file() != scenario.string()) {
    return std::nullopt;  // not where paths write
  } else if (path.root == ParamPath::Root::Testbed) {
    const std::string over = "testbed.overrides.";
    if (!startsWith(key, over)) return std::nullopt;
    key = key.substr(over.size());
  }
  if (!related(key, path.relative())) return std::nullopt;
  return key;
}

}  // namespace

void CaseBuilder::checkPath(const ParamPath& path, const Value& first) const {
  const auto refuse = [&](const std::string& why) {
    throw InputError(spec_.file, path.line, path.key,
                     fmt::format("unknown parameter path '{}': {}", path.text, why));
  };
  // This path alone: an unknown key is the loaders' first complaint about its map.
  YAML::Node doc = YAML::Load(scenario_text_);
  int created = -1;
  try {
    created = apply(doc, path, first);
  } catch (const PathProblem& p) {
    refuse(p.what());
  }
  std::optional<std::string> key;
  std::string msg;
  bool unknown_key = false;
  try {
    (void)parseScenario(doc, spec_.scenario);
  } catch (const InputError& e) {
    key = errorAt(e, path, spec_.scenario, base_.testbed_file);
    msg = bare(e, true);
    unknown_key = e.kind() == ErrorKind::UnknownKey;
  }
  if (!key) return;
  // The key once: the path already names it when the complaint is about the path itself.
  if (unknown_key) refuse(*key == path.relative() ? msg : fmt::format("key '{}': {}", *key, msg));
  // A map the path created, refused as a whole (a required key missing beside it), even with
  // every other parameter written too (they may supply it).
  const std::string rel = path.relative();
  if (created < 0 || *key == rel || !startsWith(rel, *key) ||
      key->size() < keyPathText(path.steps, static_cast<std::size_t>(created) + 1).size())
    return;  // a known key whose first value the loader refuses: that case fails, not the path
  YAML::Node all = YAML::Load(scenario_text_);
  for (const Parameter& p : spec_.parameters)
    for (const ParamPath& q : p.paths) apply(all, q, p.values.front());
  try {
    (void)parseScenario(all, spec_.scenario);
  } catch (const InputError& e) {
    if (errorAt(e, path, spec_.scenario, base_.testbed_file) == key && bare(e, true) == msg)
      refuse(fmt::format("it creates '{}', which the loader refuses: {}", *key, msg));
  }
}

void CaseBuilder::validatePaths() const {
  // Paths first (the structural problems of any path come before what the loaders say).
  for (const Parameter& p : spec_.parameters)
    for (const ParamPath& path : p.paths) {
      YAML::Node doc = YAML::Load(scenario_text_);
      try {
        apply(doc, path, p.values.front());
      } catch (const PathProblem& e) {
        throw InputError(spec_.file, path.line, path.key,
                         fmt::format("unknown parameter path '{}': {}", path.text, e.what()));
      }
    }
  for (const Parameter& p : spec_.parameters)
    for (const ParamPath& path : p.paths) checkPath(path, p.values.front());
}

YAML::Node CaseBuilder::caseDocument(long i) const {
  YAML::Node doc = YAML::Load(scenario_text_);
  if (spec_.per_case_seed) doc["seed"] = fmt::format("{}", caseSeed(i));
  const std::vector<int> idx = spec_.valueIndices(i);
  for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
    const Parameter& par = spec_.parameters[p];
    for (const ParamPath& path : par.paths) {
      try {
        apply(doc, path, par.values[static_cast<std::size_t>(idx[p])]);
      } catch (const PathProblem& e) {  // validatePaths() found none: a logic error
        throw std::logic_error(e.what());
      }
    }
  }
  return doc;
}

Scenario CaseBuilder::caseScenario(long i) const {
  const YAML::Node doc = caseDocument(i);
  try {
    return parseScenario(doc, spec_.scenario);
  } catch (const InputError& e) {
    // Name the parameter whose value the loader refused.
    std::string key = e.key();
    const std::vector<int> idx = spec_.valueIndices(i);
    for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
      const Parameter& par = spec_.parameters[p];
      for (const ParamPath& path : par.paths) {
        const std::string k = path.root == ParamPath::Root::Testbed
                                  ? fmt::format("testbed.overrides.{}", path.relative())
                                  : path.relative();
        const bool here = (e.file() == spec_.scenario.string() && related(key, k)) ||
                          (path.root == ParamPath::Root::Testbed &&
                           e.file() == base_.testbed_file && related(key, path.relative()));
        if (here)
          throw InputError(spec_.file, par.line, "",
                           fmt::format("{} = {} ({}): {}", par.name,
                                       par.values[static_cast<std::size_t>(idx[p])].text, path.text,
                                       bare(e, true)));
      }
    }
    throw;
  }
}

}  // namespace fssim::sweep
