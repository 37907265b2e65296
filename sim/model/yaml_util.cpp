#include "fssim/model/yaml_util.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <yaml-cpp/eventhandler.h>

#include "fssim/model/names.hpp"

namespace fssim {

// "FILE:LINE: key 'KEY': MESSAGE"; a message without a line (0) leaves it out, never "FILE:0:".
int editDistance(const std::string& a, const std::string& b) {
  std::vector<int> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = static_cast<int>(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = static_cast<int>(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  // The key with its unit ("direction" for "direction_deg"), when only one candidate extends
  // it; several ("speed_deg_s", "speed_rad_s"; "table_tilt", "table_map"): none, rather than a
  // closer typo of another family ('tube' for 'table').
  std::string with_unit;
  int extending = 0;
  for (const auto& c : candidates)
    if (!word.empty() && c.size() > word.size() + 1 && c.rfind(word + "_", 0) == 0) {
      with_unit = c;
      ++extending;
    }
  if (extending == 1) return with_unit;
  if (extending > 1) return "";
  std::string best;
  int best_d = 1 << 30;
  for (const auto& c : candidates) {
    const int d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // A typo: at most a third of the word (and at least one edit) away.
  const int budget = std::max<int>(2, static_cast<int>(word.size()) / 3);
  if (best_d <= budget) return best;
  // Or the start of exactly one candidate ("table" for "table_tilt").
  std::string only;
  for (const auto& c : candidates) {
    if (word.size() < 3 || c.rfind(word, 0) != 0) continue;
    if (!only.empty()) return std::string();
    only = c;
  }
  return only;
}

YamlCtx YamlCtx::operator/(const std::string& key) const {
  return {file, path.empty() ? key : path + "." + key};
}

YamlCtx YamlCtx::operator[](std::size_t i) const { return {file, fmt::format("{}[{}]", path, i)}; }

int YamlCtx::line(const YAML::Node& n) {
  if (!n.IsDefined()) return 0;
  const YAML::Mark m = n.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

void YamlCtx::fail(const YAML::Node& at, const std::string& message) const {
  throw InputError(file, line(at), path, message);
}

namespace {

// Parser events -> InputError at the second occurrence of a key in one mapping, at any depth.
// yaml-cpp keeps both pairs and `node[key]` returns the first, so the check runs on the events
// (linear in the text; an alias is one event, never expanded again).
class DuplicateKeyCheck : public YAML::EventHandler {
 public:
  explicit DuplicateKeyCheck(std::string file) : file_(std::move(file)) {}
  void OnDocumentStart(const YAML::Mark&) override { stack_.clear(); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t) override { node(m, nullptr); }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t) override { node(m, nullptr); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    node(m, &value);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    stack_.push_back(Frame{false, true, node(m, nullptr), 0, {}, {}});
  }
  void OnSequenceEnd() override { stack_.pop_back(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    stack_.push_back(Frame{true, true, node(m, nullptr), 0, {}, {}});
  }
  void OnMapEnd() override { stack_.pop_back(); }

 private:
  struct Frame {
    bool map;
    bool want_key;            // a map's next node is a key
    std::string path;         // key path of this node, for messages
    std::size_t index;        // a sequence's next element
    std::string key;          // a map's last key
    std::unordered_map<std::string, int> lines;  // a map's keys -> 1-based line
  };

  // One node starts at `m` (`scalar` when it is a scalar): checks it when it is a key, returns
  // its key path.
  std::string node(const YAML::Mark& m, const std::string* scalar) {
    if (stack_.empty()) return "";
    Frame& f = stack_.back();
    const auto child = [&](const std::string& k) { return f.path.empty() ? k : f.path + "." + k; };
    if (!f.map) return fmt::format("{}[{}]", f.path, f.index++);
    if (!f.want_key) {
      f.want_key = true;
      return child(f.key);
    }
    f.want_key = false;
    f.key = scalar ? *scalar : std::string();
    if (scalar) {
      const int line = m.line + 1;
      const auto [it, fresh] = f.lines.emplace(*scalar, line);
      if (!fresh)
        throw InputError(file_, line, child(*scalar),
                         fmt::format("duplicate key: first on line {}, again on line {} (a key "
                                     "may appear once in a map)",
                                     it->second, line));
    }
    return child(f.key);
  }

  std::string file_;
  std::vector<Frame> stack_;
};

}  // namespace

YAML::Node loadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "", "cannot open file", ErrorKind::Io);
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    YAML::Node doc = YAML::Load(ss.str());
    std::istringstream events(ss.str());
    YAML::Parser parser(events);
    DuplicateKeyCheck check(path);
    while (parser.HandleNextDocument(check)) {
    }
    return doc;
  } catch (const YAML::Exception& e) {
    throw InputError(path, e.mark.line + 1, "", "YAML syntax error: " + e.msg);
  }
}

void checkMap(const YAML::Node& n, const YamlCtx& ctx, const std::vector<std::string>& allowed,
              const std::vector<std::string>& required) {
  if (!n.IsMap()) ctx.fail(n, "expected a map of keys");
  for (const auto& kv : n) {
    const std::string key = readKey(kv.first, ctx);
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::string hint = closestMatch(key, allowed);
      throw InputError(ctx.file, YamlCtx::line(kv.first), (ctx / key).path,
                       hint.empty() ? std::string("unknown key")
                                    : fmt::format("unknown key (did you mean '{}'?)", hint),
                       ErrorKind::UnknownKey);
    }
  }
  for (const auto& r : required) {
    if (!n[r]) ctx.fail(n, fmt::format("missing required key '{}'", r));
  }
}

double readDouble(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsScalar()) ctx.fail(n, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    ctx.fail(n, fmt::format("expected a number, got '{}'", n.Scalar()));
  }
  if (!std::isfinite(v)) ctx.fail(n, fmt::format("number must be finite, got '{}'", n.Scalar()));
  return v;
}

double readPositive(const YAML::Node& n, const YamlCtx& ctx) {
  const double v = readDouble(n, ctx);
  if (!(v > 0.0)) ctx.fail(n, fmt::format("must be positive, got {}", v));
  return v;
}

double readNonNegative(const YAML::Node& n, const YamlCtx& ctx) {
  const double v = readDouble(n, ctx);
  if (v < 0.0) ctx.fail(n, fmt::format("must not be negative, got {}", v));
  return v;
}

int readInt(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsScalar()) ctx.fail(n, "expected an integer");
  try {
    return n.as<int>();
  } catch (const YAML::Exception&) {
    ctx.fail(n, fmt::format("expected an integer, got '{}'", n.Scalar()));
  }
}

bool readBool(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsScalar()) ctx.fail(n, "expected true or false");
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    ctx.fail(n, fmt::format("expected true or false, got '{}'", n.Scalar()));
  }
}

std::string readString(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsScalar()) ctx.fail(n, "expected a string");
  return n.Scalar();
}

std::string readName(const YAML::Node& n, const YamlCtx& ctx) {
  if (!n.IsScalar()) ctx.fail(n, "expected a name");
  const std::string problem = nameProblem(n.Scalar());
  if (!problem.empty()) ctx.fail(n, problem);
  return n.Scalar();
}

std::string readKey(const YAML::Node& k, const YamlCtx& ctx) {
  if (k.IsScalar()) return k.Scalar();
  throw InputError(ctx.file, YamlCtx::line(k), ctx.path,
                   k.IsNull() ? std::string("a key must not be empty (null)")
                              : fmt::format("a key must be a plain word, not a {}",
                                            k.IsSequence() ? "list" : "map"));
}

Eigen::VectorXd readVector(const YAML::Node& n, const YamlCtx& ctx, int size) {
  if (!n.IsSequence() || static_cast<int>(n.size()) != size)
    ctx.fail(n, fmt::format("expected a list of {} numbers", size));
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v[i] = readDouble(n[i], ctx[static_cast<std::size_t>(i)]);
  return v;
}

Eigen::Vector3d readVector3(const YAML::Node& n, const YamlCtx& ctx) {
  return readVector(n, ctx, 3);
}

double readDoubleOr(const YAML::Node& m, const std::string& key, const YamlCtx& ctx,
                    double fallback) {
  const YAML::Node n = m[key];
  return n ? readDouble(n, ctx / key) : fallback;
}

std::string readChoice(const YAML::Node& n, const YamlCtx& ctx,
                       const std::vector<std::string>& choices) {
  const std::string s = readString(n, ctx);
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
  const std::string hint = closestMatch(s, choices);
  ctx.fail(n, fmt::format("'{}' is not one of {}{}", s, list,
                          hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
}

}  // namespace fssim
