#include "fssim/sweep/param_space.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace fssim::sweep {

namespace {

const std::vector<std::string> kValueKinds = {"values", "grid", "random"};
const std::vector<std::string> kDistributions = {"uniform", "normal", "log_uniform"};
// Slack on "the last step lands on `to`", relative to the step.
constexpr double kStepSlack = 1e-9;
// Most values one parameter may have (a typo in a count should not fill the memory).
constexpr long kMaxValues = 10'000'000;

long readCount(const YAML::Node& m, const YamlCtx& ctx) {
  if (!m["count"]) ctx.fail(m, "missing required key 'count'");
  const int n = readInt(m["count"], ctx / "count");
  if (n < 1 || n > kMaxValues)
    (ctx / "count")
        .fail(m["count"], fmt::format("must be between 1 and {}, got {}", kMaxValues, n));
  return n;
}

std::vector<Value> readList(const YAML::Node& l, const YamlCtx& ctx) {
  if (!l.IsSequence() || l.size() == 0) ctx.fail(l, "expected a non-empty list of values");
  std::vector<Value> out;
  for (std::size_t i = 0; i < l.size(); ++i) {
    if (!l[i].IsScalar()) ctx[i].fail(l[i], "expected a scalar value (a number or a word)");
    out.push_back(scalarValue(l[i].Scalar()));
  }
  return out;
}

std::vector<Value> readGrid(const YAML::Node& g, const YamlCtx& ctx) {
  checkMap(g, ctx, {"from", "to", "count", "step", "scale"}, {"from", "to"});
  const double a = readDouble(g["from"], ctx / "from");
  const double b = readDouble(g["to"], ctx / "to");
  const std::string scale =
      g["scale"] ? readChoice(g["scale"], ctx / "scale", {"linear", "log"}) : "linear";
  if (g["count"] && g["step"]) (ctx / "step").fail(g["step"], "give either 'count' or 'step'");
  std::vector<Value> out;
  if (g["step"]) {
    if (scale == "log") (ctx / "step").fail(g["step"], "a log grid takes 'count', not 'step'");
    const double h = readPositive(g["step"], ctx / "step");
    if (b < a) (ctx / "to").fail(g["to"], fmt::format("'to' {} is below 'from' {}", b, a));
    const double steps = (b - a) / h;
    if (steps + 1 > kMaxValues) ctx.fail(g, fmt::format("more than {} values", kMaxValues));
    const long n = static_cast<long>(std::floor(steps + kStepSlack)) + 1;
    for (long k = 0; k < n; ++k) out.push_back(numberValue(a + static_cast<double>(k) * h));
    return out;
  }
  const long n = readCount(g, ctx);
  if (scale == "log" && !(a > 0 && b > 0))
    ctx.fail(g, fmt::format("a log grid needs positive ends, got {} and {}", a, b));
  // k (b - a) / (n - 1) rather than k/(n - 1) (b - a): whole multiples stay exact, and a log
  // grid over decades lands on the powers of ten.
  const double la = scale == "log" ? std::log10(a) : a, lb = scale == "log" ? std::log10(b) : b;
  for (long k = 0; k < n; ++k) {
    const double e =
        n == 1 ? la : la + static_cast<double>(k) * (lb - la) / static_cast<double>(n - 1);
    double v = scale == "log" ? std::pow(10.0, e) : e;
    if (k == 0) v = a;  // both ends exactly as written
    if (k == n - 1 && n > 1) v = b;
    out.push_back(numberValue(v));
  }
  return out;
}

// Uniform in [0, 1) from the top 53 bits of one draw.
double unit(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

std::vector<Value> readRandom(const YAML::Node& r, const YamlCtx& ctx, uint64_t sweep_seed,
                              const std::string& name) {
  checkMap(r, ctx, {"distribution", "count", "seed", "low", "high", "mean", "sigma"},
           {"distribution", "count"});
  const std::string dist = readChoice(r["distribution"], ctx / "distribution", kDistributions);
  const long n = readCount(r, ctx);
  uint64_t seed = splitmix64(sweep_seed ^ fnv1a(name));
  if (r["seed"]) {
    try {
      seed = r["seed"].as<uint64_t>();
    } catch (const YAML::Exception&) {
      (ctx / "seed").fail(r["seed"], "expected a non-negative integer");
    }
  }
  const auto need = [&](const char* key) {
    if (!r[key]) ctx.fail(r, fmt::format("a {} distribution needs '{}'", dist, key));
    return readDouble(r[key], ctx / key);
  };
  const auto refuse = [&](const char* key) {
    if (r[key]) (ctx / key).fail(r[key], fmt::format("not a parameter of a {} distribution", dist));
  };
  std::mt19937_64 g(seed);
  std::vector<Value> out;
  if (dist == "normal") {
    refuse("low");
    refuse("high");
    const double mean = need("mean");
    const double sigma = need("sigma");
    if (!(sigma >= 0)) (ctx / "sigma").fail(r["sigma"], "must not be negative");
    for (long k = 0; k < n; ++k) {
      const double u1 = 1.0 - unit(g);  // (0, 1]: the log is finite
      const double u2 = unit(g);
      out.push_back(
          numberValue(mean + sigma * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2)));
    }
    return out;
  }
  refuse("mean");
  refuse("sigma");
  const double lo = need("low");
  const double hi = need("high");
  if (!(hi > lo)) (ctx / "high").fail(r["high"], fmt::format("must be above 'low' {}", lo));
  if (dist == "log_uniform" && !(lo > 0))
    (ctx / "low").fail(r["low"], "a log_uniform distribution needs 'low' > 0");
  const double l0 = dist == "log_uniform" ? std::log(lo) : lo;
  const double l1 = dist == "log_uniform" ? std::log(hi) : hi;
  for (long k = 0; k < n; ++k) {
    const double u = l0 + unit(g) * (l1 - l0);
    out.push_back(numberValue(dist == "log_uniform" ? std::exp(u) : u));
  }
  return out;
}

}  // namespace

Value numberValue(double v) { return {fmt::format("{}", v), v, true}; }

Value scalarValue(const std::string& text) {
  Value v{text, 0.0, false};
  try {
    std::size_t used = 0;
    const double d = std::stod(text, &used);
    if (used == text.size() && std::isfinite(d)) {
      v.number = d;
      v.numeric = true;
    }
  } catch (const std::exception&) {
    // not a number: a word
  }
  return v;
}

std::vector<Value> expandValues(const YAML::Node& n, const YamlCtx& ctx, uint64_t sweep_seed,
                                const std::string& name) {
  int kinds = 0;
  for (const auto& k : kValueKinds) kinds += n[k] ? 1 : 0;
  if (kinds != 1)
    ctx.fail(n, "give exactly one of 'values', 'grid' or 'random' for the parameter's values");
  if (n["values"]) return readList(n["values"], ctx / "values");
  if (n["grid"]) return readGrid(n["grid"], ctx / "grid");
  return readRandom(n["random"], ctx / "random", sweep_seed, name);
}

std::vector<PathStep> parseKeyPath(const std::string& text) {
  const auto bad = [&](const std::string& why) { throw std::invalid_argument(why); };
  std::vector<PathStep> steps;
  std::size_t i = 0;
  while (i < text.size()) {
    if (text[i] == '[') {
      const std::size_t close = text.find(']', i);
      if (close == std::string::npos) bad("unclosed '['");
      const std::string num = text.substr(i + 1, close - i - 1);
      if (num.empty() || num.find_first_not_of("0123456789") != std::string::npos || num.size() > 6)
        bad(fmt::format("'[{}]' is not a list index", num));
      if (steps.empty()) bad("an index needs a key before it");
      steps.push_back({"", std::stoi(num)});
      i = close + 1;
      if (i < text.size() && text[i] != '.' && text[i] != '[') bad("expected '.' or '[' after ']'");
      if (i < text.size() && text[i] == '.') ++i;
      continue;
    }
    std::size_t j = i;
    while (j < text.size() && text[j] != '.' && text[j] != '[' && text[j] != ']') ++j;
    if (j < text.size() && text[j] == ']') bad("']' without '['");
    if (j == i) bad("empty key");
    steps.push_back({text.substr(i, j - i), -1});
    i = j;
    if (i < text.size() && text[i] == '.') {
      ++i;
      if (i == text.size()) bad("ends with '.'");
    }
  }
  if (steps.empty()) bad("empty");
  return steps;
}

std::string keyPathText(const std::vector<PathStep>& steps, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < std::min(n, steps.size()); ++i) {
    if (steps[i].index >= 0) {
      out += fmt::format("[{}]", steps[i].index);
    } else {
      if (!out.empty()) out += '.';
      out += steps[i].key;
    }
  }
  return out;
}

std::string ParamPath::relative() const { return keyPathText(steps, steps.size()); }

ParamPath parseParamPath(const std::string& text, const YAML::Node& at, const YamlCtx& ctx) {
  const auto bad = [&](const std::string& why) {
    ctx.fail(at, fmt::format("parameter path '{}': {}", text, why));
  };
  std::vector<PathStep> steps;
  try {
    steps = parseKeyPath(text);
  } catch (const std::invalid_argument& e) {
    bad(e.what());
  }
  const std::string root = steps.front().key;
  if (root != "testbed" && root != "scenario") {
    const std::string hint = closestMatch(root, {"testbed", "scenario"});
    bad(fmt::format("must start with 'testbed.' or 'scenario.'{}",
                    hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
  }
  if (steps.size() < 2 || steps[1].index >= 0) bad(fmt::format("names no key of the {}", root));
  ParamPath p;
  p.text = text;
  p.line = YamlCtx::line(at);
  p.key = ctx.path;
  p.root = root == "testbed" ? ParamPath::Root::Testbed : ParamPath::Root::Scenario;
  p.steps.assign(steps.begin() + 1, steps.end());
  return p;
}

long combinationSize(const Combination& c, const std::vector<Parameter>& params) {
  switch (c.op) {
    case Combination::Op::Leaf:
      return static_cast<long>(params[c.parameter].values.size());
    case Combination::Op::Zip:
      return c.children.empty() ? 0 : combinationSize(c.children.front(), params);
    case Combination::Op::Product: {
      long n = 1;
      for (const auto& ch : c.children) n *= combinationSize(ch, params);
      return n;
    }
  }
  return 0;
}

void combinationIndices(const Combination& c, const std::vector<Parameter>& params, long i,
                        std::vector<int>& out) {
  switch (c.op) {
    case Combination::Op::Leaf:
      out[c.parameter] = static_cast<int>(i);
      return;
    case Combination::Op::Zip:
      for (const auto& ch : c.children) combinationIndices(ch, params, i, out);
      return;
    case Combination::Op::Product:
      // Nested loops: the last entry varies fastest.
      for (auto it = c.children.rbegin(); it != c.children.rend(); ++it) {
        const long n = combinationSize(*it, params);
        combinationIndices(*it, params, i % n, out);
        i /= n;
      }
      return;
  }
}

uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

uint64_t fnv1a(const std::string& s, uint64_t h) {
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

}  // namespace fssim::sweep
