#include "fssim/sections/builtin_sections.hpp"
#include "fssim/view/run_folder.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <system_error>

#include "fssim/model/yaml_util.hpp"
#include "fssim/scenario/scenario.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/data_paths.hpp"

namespace fssim::view {

namespace {

namespace fs = std::filesystem;

const char* kRunShape =
    "a run folder is what `fssim run` writes (summary.json, state.csv, telemetry.csv, "
    "captures.csv)";

std::string summaryString(const nlohmann::json& s, const fs::path& file, const char* key) {
  if (!s.contains(key) || !s[key].is_string())
    throw InputError(file.string(), 0, key,
                     fmt::format("not a run summary: no '{}' string ({})", key, kRunShape));
  return s[key].get<std::string>();
}

nlohmann::json readSummary(const fs::path& file) {
  nlohmann::json s;
  try {
    s = nlohmann::json::parse(readFile(file));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file.string(), 0, "", fmt::format("not valid JSON: {}", e.what()));
  }
  if (!s.is_object())
    throw InputError(file.string(), 0, "", fmt::format("not a run summary ({})", kRunShape));
  for (const char* key : {"scenario", "scenario_file", "testbed", "bearing"})
    summaryString(s, file, key);
  return s;
}

// Where the scenario named by the summary may be: near the run, in the working folder, in the
// data folders' scenarios/ (the shipped scenarios, wherever fssim is installed or built).
std::vector<fs::path> scenarioCandidates(const fs::path& dir, const std::string& name) {
  std::vector<fs::path> folders;
  const fs::path up = fs::absolute(dir).lexically_normal().parent_path();
  for (const fs::path& f :
       {fs::path(dir), up, fs::current_path(), fs::current_path() / "scenarios"})
    folders.push_back(f);
  for (const fs::path& d : dataDirs()) folders.push_back(d / "scenarios");
  std::vector<fs::path> c;
  for (const fs::path& f : folders) {
    const fs::path p = (f / name).lexically_normal();
    if (std::find(c.begin(), c.end(), p) == c.end()) c.push_back(p);
  }
  return c;
}

// Loads `file` when it is the run's scenario; returns false when it exists but is another
// scenario (or another testbed), with the reason in `why`.
bool tryScenario(const fs::path& file, const nlohmann::json& summary, RunFolder* run,
                 std::string* why) {
  const Scenario s = loadScenario(file);
  if (s.name != summary["scenario"].get<std::string>() ||
      s.testbed.name != summary["testbed"].get<std::string>()) {
    *why =
        fmt::format("{} is scenario '{}' on testbed '{}'", file.string(), s.name, s.testbed.name);
    return false;
  }
  run->scenario_file = file;
  run->testbed = s.testbed;
  run->model = modelOptions(s);
  return true;
}

void findScenario(const fs::path& summary_file, const RunFolderOptions& opt, RunFolder* run) {
  const std::string name = run->summary["scenario_file"].get<std::string>();
  std::string why;
  if (!opt.scenario.empty()) {
    if (!fs::is_regular_file(opt.scenario))
      throw InputError("command line", 0, "--scenario", opt.scenario.string() + ": no such file");
    if (tryScenario(opt.scenario, run->summary, run, &why)) return;
    throw InputError("command line", 0, "--scenario",
                     why + fmt::format(", the run is scenario '{}' on testbed '{}'",
                                       run->summary["scenario"].get<std::string>(),
                                       run->summary["testbed"].get<std::string>()));
  }
  std::string looked;
  for (const fs::path& c : scenarioCandidates(run->dir, name)) {
    std::error_code ec;
    looked += (looked.empty() ? "" : ", ") + c.string();
    if (fs::is_regular_file(c, ec) && tryScenario(c, run->summary, run, &why)) return;
  }
  throw InputError(summary_file.string(), 0, "scenario_file",
                   fmt::format("cannot find the run's scenario '{}' (looked at {}{}); give it "
                               "with --scenario",
                               name, looked, why.empty() ? "" : "; " + why));
}

void findCompare(RunFolder* run) {
  for (const fs::path& f : {run->dir / "compare" / "compare.csv", run->dir / "compare.csv"}) {
    if (!fs::is_regular_file(f)) continue;
    run->compare_file = f;
    run->compare_csv = readFile(f);
    const fs::path json = f.parent_path() / "compare.json";
    if (fs::is_regular_file(json)) {
      try {
        run->compare_json = nlohmann::json::parse(readFile(json));
      } catch (const nlohmann::json::exception&) {
        run->compare_json = nullptr;  // the CSV alone still gives the ghost
      }
    }
    return;
  }
}

}  // namespace

RunFolder loadRunFolder(const fs::path& dir, const RunFolderOptions& opt) {
  if (!fs::is_directory(dir))
    throw InputError(dir.string(), 0, "", fmt::format("not a folder ({})", kRunShape));
  // A recording still being written, or whose writer was killed (docs/TWIN.md, "The
  // recording"), has its INCOMPLETE marker (the summary's run-independent keys) instead.
  const fs::path summary =
      fs::is_regular_file(dir / "summary.json") || !fs::is_regular_file(dir / "INCOMPLETE")
          ? dir / "summary.json"
          : dir / "INCOMPLETE";
  for (const fs::path& f : {summary, dir / "state.csv"})
    if (!fs::is_regular_file(f))
      throw InputError(
          dir.string(), 0, "",
          fmt::format("not a run folder: no {} ({})", f.filename().string(), kRunShape));
  RunFolder run;
  run.dir = dir;
  run.summary = readSummary(summary);
  findScenario(summary, opt, &run);
  run.state_csv = readFile(dir / "state.csv");
  if (fs::is_regular_file(dir / "telemetry.csv"))
    run.telemetry_csv = readFile(dir / "telemetry.csv");
  findCompare(&run);
  return run;
}

CompiledModelPtr compileRunModel(const RunFolder& run) {
  return CompiledModel::build(run.testbed, run.model);
}

}  // namespace fssim::view
