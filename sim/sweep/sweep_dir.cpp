#include "fssim/sweep/sweep_dir.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>

#include "fssim/model/yaml_util.hpp"
#include "fssim/sweep/case_run.hpp"
#include "fssim/sweep/param_space.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/provenance.hpp"

namespace fssim::sweep {

namespace fs = std::filesystem;

namespace {
// Records per subfolder of cases/.
constexpr long kPerFolder = 1000;
}  // namespace

namespace {

// Everything of the sweep file that shapes a case record, in a fixed form.
std::string caseSpaceText(const SweepSpec& spec) {
  std::string t = fmt::format("seed {} per_case {}\n", spec.seed, spec.per_case_seed);
  for (const auto& p : spec.parameters) {
    t += "parameter " + p.name;
    for (const auto& path : p.paths) t += " " + path.text;
    t += " =";
    for (const auto& v : p.values) t += " " + v.text;
    t += "\n";
  }
  // The order of cases: the combination tree.
  const std::function<void(const Combination&)> tree = [&](const Combination& c) {
    if (c.op == Combination::Op::Leaf) {
      t += fmt::format(" {}", c.parameter);
      return;
    }
    t += c.op == Combination::Op::Zip ? " zip(" : " product(";
    for (const auto& ch : c.children) tree(ch);
    t += " )";
  };
  tree(spec.combination);
  t += "\n";
  for (const auto& m : spec.metrics)
    t += fmt::format("metric {} {} {} {} {} {} {}\n", m.name, static_cast<int>(m.source), m.path,
                     m.maneuver, m.num, m.den, m.abs);
  return t;
}

}  // namespace

std::string fingerprint(const SweepSpec& spec, const CaseBuilder& b) {
  uint64_t h = fnv1a(caseSpaceText(spec));
  for (const auto& f : b.inputFiles()) {
    h = fnv1a(std::string(1, '\0'), h);  // boundary
    h = fnv1a(readFile(f), h);
  }
  return fmt::format("{:016x}", h);
}

SweepDir::SweepDir(fs::path root) : root_(std::move(root)) {}

fs::path SweepDir::caseFile(long i) const {
  return casesDir() / fmt::format("{:03d}", i / kPerFolder) / fmt::format("{:06d}.json", i);
}

bool SweepDir::hasRecord(long i) const { return fs::is_regular_file(caseFile(i)); }

bool SweepDir::finished(long i) const {
  if (!hasRecord(i)) return false;
  const std::string why = recordProblem(readFile(caseFile(i)));
  if (why.empty()) return true;
  setAside(i, why);
  return false;
}

void SweepDir::setAside(long i, const std::string& why) const {
  const fs::path f = caseFile(i);
  int k = 1;
  while (fs::exists(fs::path(f.string() + fmt::format(".set-aside-{}", k)))) ++k;
  const fs::path to = f.string() + fmt::format(".set-aside-{}", k);
  std::error_code ec;
  fs::rename(f, to, ec);
  if (ec) return;  // another process set it aside (or replaced it) first
  const std::string line =
      fmt::format("case {}: record {} {}: set aside as {}; the case runs again\n", i,
                  fs::relative(f, root_).string(), why, to.filename().string());
  std::fprintf(stderr, "fssim sweep: %s", line.c_str());
  fs::create_directories(logsDir());
  if (std::FILE* log = std::fopen(setAsideLog().c_str(), "a")) {
    std::fputs(line.c_str(), log);
    std::fclose(log);
  }
}

std::vector<long> SweepDir::pending(long n) const {
  std::vector<long> out;
  for (long i = 0; i < n; ++i)
    if (!finished(i)) out.push_back(i);
  return out;
}

long SweepDir::countFinished(const std::vector<long>& cases) const {
  long n = 0;
  for (long i : cases) n += hasRecord(i) ? 1 : 0;
  return n;
}

void SweepDir::claim(const SweepSpec& spec, const CaseBuilder& b) const {
  if (fs::exists(manifestFile())) {
    checkInputs(spec, b);
    return;
  }
  nlohmann::ordered_json j;
  j["sweep"] = spec.name;
  j["sweep_file"] = fs::absolute(spec.file).lexically_normal().string();
  j["scenario"] = spec.scenario.string();
  j["testbed"] = fs::absolute(b.base().testbed_file).lexically_normal().string();
  j["fingerprint"] = fingerprint(spec, b);
  j["cases"] = spec.cases();
  nlohmann::ordered_json params = nlohmann::ordered_json::array();
  for (const auto& p : spec.parameters) params.push_back(p.name);
  j["parameters"] = params;
  nlohmann::ordered_json metrics = nlohmann::ordered_json::array();
  for (const auto& m : spec.metrics) metrics.push_back(m.name);
  j["metrics"] = metrics;
  j["provenance"] = provenanceJson();
  writeFileAtomic(manifestFile(), j.dump(2) + "\n");
}

Manifest SweepDir::manifest() const {
  const fs::path f = manifestFile();
  if (!fs::is_regular_file(f))
    throw InputError(root_.string(), 0, "",
                     "not a sweep folder (no sweep.json): give the -o folder of `fssim sweep`");
  Manifest m;
  try {
    const auto j = nlohmann::json::parse(readFile(f));
    m.name = j.at("sweep").get<std::string>();
    m.sweep_file = j.at("sweep_file").get<std::string>();
    m.fingerprint = j.at("fingerprint").get<std::string>();
    m.cases = j.at("cases").get<long>();
  } catch (const std::exception& e) {
    throw InputError(f.string(), 0, "", std::string("not a sweep manifest: ") + e.what());
  }
  return m;
}

void SweepDir::checkInputs(const SweepSpec& spec, const CaseBuilder& b) const {
  const Manifest m = manifest();
  if (m.name != spec.name)
    throw InputError(root_.string(), 0, "",
                     fmt::format("this folder holds sweep '{}' ({}), not '{}': use another -o "
                                 "folder",
                                 m.name, m.sweep_file.string(), spec.name));
  const std::string fp = fingerprint(spec, b);
  if (m.fingerprint != fp)
    throw InputError(
        root_.string(), 0, "",
        fmt::format(
            "the sweep's parameters or metrics, its scenario or its testbed "
            "changed since this folder was started (fingerprint {} now {}): finished cases would "
            "not match new ones; use another -o folder or delete this one",
            m.fingerprint, fp));
  if (m.cases != spec.cases())
    throw InputError(root_.string(), 0, "",
                     fmt::format("the folder has {} cases, the sweep {}", m.cases, spec.cases()));
}

DirLock::DirLock(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path f = dir / ".lock";
  fd_ = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(dir.string(), 0, "", fmt::format("cannot create {}", f.string()));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(dir.string(), 0, "",
                     "another `fssim sweep` is running on this folder (it holds .lock)");
  }
}

DirLock::~DirLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace fssim::sweep
