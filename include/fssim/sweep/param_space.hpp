#pragma once
/// @file param_space.hpp
/// @brief The values of one parameter and the combination of parameters into cases.
///
/// Values (one of, in a parameter's map):
/// - `values: [v0, v1, ...]`: listed scalars (numbers or text);
/// - `grid: {from: a, to: b, count: n[, scale: linear | log]}`: linear v_k = a + k (b - a)/(n - 1),
///   or logarithmic v_k = 10^(lg a + k (lg b - lg a)/(n - 1)) (a, b > 0), k = 0..n-1; both ends
///   exact (a decade grid lands on the powers of ten);
///   `grid: {from: a, to: b, step: h}` (linear): a, a + h, ... up to b (within 1e-9 h);
/// - `random: {distribution: uniform | normal | log_uniform, count: n, seed: s, ...}` with
///   `low`/`high` (uniform, log_uniform: exp of a uniform in [ln low, ln high)) or
///   `mean`/`sigma` (normal, Box-Muller). Draws come from std::mt19937_64 (fully specified by
///   the C++ standard) seeded with `seed`, or when absent with splitmix64(sweep seed ^ FNV-1a of
///   the parameter's name), so adding a parameter changes no other parameter's draws. A uniform
///   u in [0, 1) is the top 53 bits of a draw times 2^-53.
/// Numbers are written into the YAML shortest round trip, so the loader reads back the exact
/// double.

#include <cstdint>
#include <string>
#include <vector>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/spec.hpp"

namespace fssim::sweep {

/// A number as a parameter value (shortest round-trip text).
Value numberValue(double v);
/// A YAML scalar as a parameter value (numeric when it reads as a finite number).
Value scalarValue(const std::string& text);

/// The values of the parameter map `n` (values | grid | random). `sweep_seed` and `name` give
/// the default seed of random draws.
std::vector<Value> expandValues(const YAML::Node& n, const YamlCtx& ctx, uint64_t sweep_seed,
                                const std::string& name);

/// Splits "a.b[2].c" into keys and list indices; throws std::invalid_argument with the reason.
std::vector<PathStep> parseKeyPath(const std::string& text);
/// The first `n` steps written back as text ("a.b[2]").
std::string keyPathText(const std::vector<PathStep>& steps, std::size_t n);

/// Parses "testbed.base.inertia[2]" / "scenario.devices.servo". The root must be `testbed` or
/// `scenario` (did-you-mean otherwise); keys are non-empty, indices whole numbers.
ParamPath parseParamPath(const std::string& text, const YAML::Node& at, const YamlCtx& ctx);

/// Number of cases of a combination node (a zip's entries must agree; checked when parsed).
long combinationSize(const Combination& c, const std::vector<Parameter>& params);
/// Fills `out[p]` (value index of parameter p) for case `i` of node `c`.
void combinationIndices(const Combination& c, const std::vector<Parameter>& params, long i,
                        std::vector<int>& out);

/// splitmix64: a 64-bit mixing function (Steele, Lea, Flood 2014).
uint64_t splitmix64(uint64_t x);
/// FNV-1a 64-bit hash of a string.
uint64_t fnv1a(const std::string& s, uint64_t h = 14695981039346656037ull);

}  // namespace fssim::sweep
