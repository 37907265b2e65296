// `fssim compare` in regression mode end to end: writes a baseline, passes against it, refuses a
// malformed one (exit 2) and names the quantity that regressed (exit 1).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "fssim/util/atomic_file.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

const fs::path kSource(FSSIM_SOURCE_DIR);

struct CliRun {
  int code = -1;
  std::string out;
};

CliRun runFssim(const std::string& args) {
  const std::string cmd = std::string(FSSIM_BINARY) + " " + args + " 2>&1";
  CliRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  while (std::fgets(buf, sizeof buf, p) != nullptr) r.out += buf;
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

TEST(CompareCommand, RegressionModeExitsOneAndNamesTheQuantity) {
  const fs::path dir = fs::temp_directory_path() / ("fssim_cmp_cli_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path scen = dir / "short.yaml";
  writeFileAtomic(scen, std::string(R"(
name: cmp_cli
testbed: )") + (kSource / "models/fss_marsman_nominal.yaml").string() +
                            R"(
integrator: RK4
duration: 1.0
commands:
  - {type: move, link: B, to_deg: 20, duration: 0.6, profile: cosine, start: 0.1}
)");
  const fs::path base = dir / "base.json";
  const CliRun w2 = runFssim("compare " + scen.string() + " -o " + (dir / "out").string() +
                             " --no-plots --write-baseline " + base.string());
  ASSERT_EQ(w2.code, 0) << w2.out;
  EXPECT_NE(w2.out.find("analytic error"), std::string::npos) << w2.out;
  EXPECT_TRUE(fs::exists(dir / "out" / "compare.json"));
  const CliRun ok = runFssim("compare " + scen.string() + " -o " + (dir / "out").string() +
                             " --no-plots --baseline " + base.string());
  EXPECT_EQ(ok.code, 0) << ok.out;
  EXPECT_NE(ok.out.find("within tolerance"), std::string::npos) << ok.out;

  // Tamper with the baseline: the simulated drift of the maneuver "was" different.
  std::string text = readFile(base);
  const std::string key = "\"maneuver[0].sim_drift.x\": {\n      \"value\": ";
  const auto at = text.find(key);
  ASSERT_NE(at, std::string::npos) << text;
  text.insert(at + key.size(), "1.0e-3 + ");
  // Not valid JSON any more: that is bad input (exit 2), and nothing runs.
  writeFileAtomic(base, text);
  const CliRun bad = runFssim("compare " + scen.string() + " --no-plots -o " +
                              (dir / "out").string() + " --baseline " + base.string());
  EXPECT_EQ(bad.code, 2) << bad.out;
  // A valid but different value: exit 1, naming the quantity.
  text.replace(at + key.size(), std::string("1.0e-3 + ").size(), "1.0e-3");
  const auto end = text.find(',', at + key.size());
  text.erase(at + key.size() + std::string("1.0e-3").size(),
             end - (at + key.size() + std::string("1.0e-3").size()));
  writeFileAtomic(base, text);
  const CliRun reg = runFssim("compare " + scen.string() + " --no-plots -o " +
                              (dir / "out").string() + " --baseline " + base.string());
  EXPECT_EQ(reg.code, 1) << reg.out;
  EXPECT_NE(reg.out.find("REGRESSED maneuver[0].sim_drift.x"), std::string::npos) << reg.out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fssim::compare
