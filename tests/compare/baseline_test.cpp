// Baseline files: round trip, regressions named with their amount, missing and extra
// quantities, malformed files.
#include "fssim/compare/baseline.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "fssim/model/yaml_util.hpp"
#include "fssim/util/atomic_file.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

// A small comparison with made-up numbers (no simulation needed for the bookkeeping).
Comparison sample() {
  Comparison c;
  c.scenario = "unit";
  c.file = "unit.yaml";
  c.t_end = 2.0;
  c.timestep = 0.001;
  c.sim_drift = Eigen::Vector3d(0.01, -0.02, 0.3);
  for (const char* name : {"analytic", "frozen"}) {
    Track t;
    t.name = name;
    t.error.final_pos = name[0] == 'a' ? 2e-10 : 3e-3;
    t.error.final_yaw = name[0] == 'a' ? -1e-10 : 2e-3;
    t.error.max_pos = name[0] == 'a' ? 4e-10 : 5e-3;
    t.error.max_yaw = name[0] == 'a' ? 3e-10 : 4e-3;
    c.tracks.push_back(t);
  }
  Maneuver m;
  m.label = "move A to 30 deg";
  m.t0 = 0.2;
  m.t1 = 2.0;
  m.sim_drift = c.sim_drift;
  for (const Track& t : c.tracks)
    m.predictions.push_back({t.name, Eigen::Vector3d::Zero(), t.error});
  c.maneuvers.push_back(m);
  return c;
}

fs::path tmpFile(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("fssim_baseline_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

TEST(Baseline, RoundTripPasses) {
  const Comparison c = sample();
  const fs::path p = tmpFile("round.json");
  writeBaseline(c, p);
  const std::vector<Quantity> q = readBaseline(p).quantities;
  EXPECT_EQ(q.size(), quantities(c).size());
  EXPECT_EQ(readBaseline(p).max_duration, 0.0);
  writeBaseline(c, p, 30.0);
  EXPECT_EQ(readBaseline(p).max_duration, 30.0);
  EXPECT_EQ(readBaseline(p).scenario, "unit");
  const BaselineCheck chk = checkBaseline(c, q);
  EXPECT_TRUE(chk.ok());
  EXPECT_EQ(chk.checked, static_cast<int>(q.size()));
}

TEST(Baseline, GrownAnalyticErrorIsARegressionNamingQuantityAndAmount) {
  const Comparison c = sample();
  const std::vector<Quantity> q = quantities(c);
  Comparison worse = c;
  worse.tracks[0].error.final_pos = 5e-6;  // far beyond 2 x 2e-10 + 1e-9
  const BaselineCheck chk = checkBaseline(worse, q);
  ASSERT_EQ(chk.regressions.size(), 1u);
  EXPECT_EQ(chk.regressions[0].name, "analytic.final_pos");
  EXPECT_NEAR(chk.regressions[0].excess, 5e-6 - (2 * 2e-10 + 1e-9), 1e-15);
  EXPECT_NE(chk.regressions[0].message.find("analytic.final_pos"), std::string::npos);
  // A smaller error is no regression.
  Comparison better = c;
  better.tracks[0].error.final_pos = 0.0;
  EXPECT_TRUE(checkBaseline(better, q).ok());
}

TEST(Baseline, ChangedSimulatedDriftIsARegressionEitherWay) {
  const Comparison c = sample();
  const std::vector<Quantity> q = quantities(c);
  for (double d : {+1e-6, -1e-6}) {
    Comparison other = c;
    other.maneuvers[0].sim_drift.y() += d;
    const BaselineCheck chk = checkBaseline(other, q);
    ASSERT_EQ(chk.regressions.size(), 1u) << d;
    EXPECT_EQ(chk.regressions[0].name, "maneuver[0].sim_drift.y");
    EXPECT_GT(chk.regressions[0].excess, 0.0);
  }
  // Within the written tolerance (1e-6 relative + 1e-9): accepted.
  Comparison close = c;
  close.maneuvers[0].sim_drift.y() += 5e-10;
  EXPECT_TRUE(checkBaseline(close, q).ok());
}

TEST(Baseline, MissingAndExtraQuantitiesAreRegressions) {
  const Comparison c = sample();
  std::vector<Quantity> q = quantities(c);
  q.push_back({"maneuver[7].analytic.final_pos", 1e-10, Check::AtMost, 1e-9});
  Comparison fewer = c;
  fewer.maneuvers.clear();
  const BaselineCheck chk = checkBaseline(fewer, q);
  // Every maneuver[0] quantity and the made-up maneuver[7] one are missing now.
  int missing = 0;
  for (const auto& r : chk.regressions)
    if (r.message.find("not in this run") != std::string::npos) ++missing;
  EXPECT_EQ(missing, 1 + 3 + 2 * 4);
  const BaselineCheck extra = checkBaseline(c, quantities(fewer));
  EXPECT_EQ(extra.regressions.size(), 3u + 2 * 4);
}

TEST(Baseline, MalformedFilesAreInputErrors) {
  const fs::path p = tmpFile("bad.json");
  writeFileAtomic(p, "{not json");
  EXPECT_THROW(readBaseline(p), InputError);
  writeFileAtomic(p, R"({"quantities": {"a": {"value": 1, "check": "roughly", "tol": 0}}})");
  try {
    readBaseline(p);
    FAIL() << "accepted an unknown check";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "quantities.a.check");
  }
  writeFileAtomic(p, R"({"quantities": {"a": {"value": 1, "check": "equal", "tol": -1}}})");
  EXPECT_THROW(readBaseline(p), InputError);
  EXPECT_THROW(readBaseline(tmpFile("does_not_exist.json")), InputError);
}

}  // namespace
}  // namespace fssim::compare
