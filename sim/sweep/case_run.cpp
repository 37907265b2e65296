#include "fssim/sweep/case_run.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/metrics.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::sweep {

namespace {

using Json = nlohmann::ordered_json;

Json valueJson(const Value& v) { return v.numeric ? Json(v.number) : Json(v.text); }

// The checksum of a record: over the compact JSON of every key but "checksum".
std::string checksumOf(Json j) {
  j.erase("checksum");
  return fmt::format("fnv1a64:{:016x}", fnv1a(j.dump()));
}

Value valueFrom(const Json& j) {
  if (j.is_number()) return {fmt::format("{}", j.get<double>()), j.get<double>(), true};
  return {j.get<std::string>(), 0.0, false};
}

}  // namespace

CaseRecord caseSkeleton(const SweepSpec& spec, const CaseBuilder& b, long i) {
  CaseRecord r;
  r.index = i;
  r.seed = b.caseSeed(i);
  const std::vector<int> idx = spec.valueIndices(i);
  for (std::size_t p = 0; p < spec.parameters.size(); ++p)
    r.values.push_back(spec.parameters[p].values[static_cast<std::size_t>(idx[p])]);
  r.metrics.assign(spec.metrics.size(), std::numeric_limits<double>::quiet_NaN());
  return r;
}

CaseRecord runCase(const SweepSpec& spec, const CaseBuilder& b, long i, CaseOutputs* keep) {
  CaseRecord rec = caseSkeleton(spec, b, i);
  CaseOutputs local;
  CaseOutputs& out = keep ? *keep : local;
  try {
    out.sim = std::make_unique<Simulation>(std::make_shared<const Scenario>(b.caseScenario(i)));
    out.run = runCaseSimulation(spec, *out.sim);
    const Scenario& s = out.sim->scenario();
    const RunResult& r = out.run;
    rec.t_end = r.t_end;
    rec.steps = r.steps;
    const MetricValues m = evaluateMetrics(spec, s, r, rec.values);
    rec.metrics = m.values;
    if (!r.complete) {
      rec.status = "diverged";
      rec.reason = r.error;
    } else if (!m.error.empty()) {
      rec.status = "failed";
      rec.reason = m.error;
    } else {
      rec.status = "ok";
    }
  } catch (const InputError& e) {
    rec.status = "failed";
    rec.reason = withoutLocation(e);
  } catch (const std::exception& e) {
    rec.status = "failed";
    rec.reason = e.what();
  }
  return rec;
}

std::string caseJson(const SweepSpec& spec, const CaseRecord& r) {
  Json j;
  j["sweep"] = spec.name;
  j["case"] = r.index;
  j["seed"] = r.seed;
  Json params = Json::object();
  for (std::size_t p = 0; p < spec.parameters.size(); ++p)
    params[spec.parameters[p].name] = valueJson(r.values[p]);
  j["parameters"] = params;
  Json paths = Json::object();  // what was written where
  for (std::size_t p = 0; p < spec.parameters.size(); ++p)
    for (const ParamPath& path : spec.parameters[p].paths)
      paths[path.text] = valueJson(r.values[p]);
  j["set"] = paths;
  j["status"] = r.status;
  j["reason"] = r.reason.empty() ? Json(nullptr) : Json(r.reason);
  Json metrics = Json::object();
  for (std::size_t k = 0; k < spec.metrics.size(); ++k)
    metrics[spec.metrics[k].name] =
        std::isfinite(r.metrics[k]) ? Json(r.metrics[k]) : Json(nullptr);
  j["metrics"] = metrics;
  j["t_end"] = r.t_end;
  j["steps"] = r.steps;
  j["provenance"] = provenanceJson();  // the fssim that ran this case (a sweep may mix builds)
  j["checksum"] = checksumOf(j);
  return j.dump(2) + "\n";
}

std::string recordProblem(const std::string& text) {
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) return "empty";
  const Json j = Json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return "not JSON (cut short?)";
  const auto c = j.find("checksum");
  if (c == j.end() || !c->is_string()) return "no checksum";
  if (c->get<std::string>() != checksumOf(j))
    return "its content does not match its checksum (edited?)";
  return "";
}

CaseRecord parseCaseJson(const SweepSpec& spec, const std::string& text, const std::string& file) {
  const auto bad = [&](const std::string& why) {
    throw std::runtime_error(fmt::format("{}: {}", file, why));
  };
  Json j;
  try {
    j = Json::parse(text);
  } catch (const std::exception& e) {
    bad(std::string("not a case record: ") + e.what());
  }
  CaseRecord r;
  try {
    r.index = j.at("case").get<long>();
    r.seed = j.at("seed").get<uint64_t>();
    const Json& params = j.at("parameters");
    if (params.size() != spec.parameters.size()) bad("its parameters are not this sweep's");
    for (const Parameter& p : spec.parameters) r.values.push_back(valueFrom(params.at(p.name)));
    r.status = j.at("status").get<std::string>();
    if (!j.at("reason").is_null()) r.reason = j.at("reason").get<std::string>();
    const Json& metrics = j.at("metrics");
    if (metrics.size() != spec.metrics.size()) bad("its metrics are not this sweep's");
    for (const MetricSpec& m : spec.metrics) {
      const Json& v = metrics.at(m.name);
      r.metrics.push_back(v.is_null() ? std::numeric_limits<double>::quiet_NaN() : v.get<double>());
    }
    r.t_end = j.at("t_end").get<double>();
    r.steps = j.at("steps").get<long>();
  } catch (const nlohmann::json::exception& e) {
    bad(std::string("not a case record of this sweep: ") + e.what());
  }
  return r;
}

bool sameCase(const std::string& a, const std::string& b) {
  Json ja = Json::parse(a, nullptr, false), jb = Json::parse(b, nullptr, false);
  if (ja.is_discarded() || jb.is_discarded() || !ja.is_object() || !jb.is_object()) return false;
  for (const char* k : {"provenance", "checksum"}) {
    ja.erase(k);
    jb.erase(k);
  }
  return ja == jb;
}

}  // namespace fssim::sweep
