// Report outputs: the JSON carries every prediction and maneuver, the CSV one row per stride,
// gnuplot draws the three PNGs.
#include "fssim/compare/report.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "fssim/util/atomic_file.hpp"

namespace fssim::compare {
namespace {

namespace fs = std::filesystem;

Comparison sample() {
  Comparison c;
  c.scenario = "unit_report";
  c.bearing = "ideal";
  c.integrator = "RK4";
  c.timestep = 0.001;
  const int K = 101;
  for (int k = 0; k < K; ++k) {
    const double t = 0.001 * k;
    c.t.push_back(t);
    c.sim.emplace_back(0.01 * t, -0.02 * t, 0.3 * t);
  }
  c.t_end = c.t.back();
  c.sim_drift = c.sim.back() - c.sim.front();
  for (const char* name : {"analytic", "frozen"}) {
    Track tr;
    tr.name = name;
    for (int k = 0; k < K; ++k)
      tr.pose.push_back(c.sim[k] + Eigen::Vector3d(name[0] == 'a' ? 1e-9 : 1e-3, 0, 0));
    tr.error.final_pos = tr.error.max_pos = name[0] == 'a' ? 1e-9 : 1e-3;
    c.tracks.push_back(tr);
  }
  Maneuver m;
  m.label = "move A to 30 deg";
  m.t1 = 0.1;
  for (const Track& t : c.tracks)
    m.predictions.push_back({t.name, Eigen::Vector3d::Zero(), t.error});
  c.maneuvers.push_back(m);
  return c;
}

TEST(Report, JsonHoldsPredictionsManeuversAndMissedShares) {
  const nlohmann::ordered_json j = reportJson(sample());
  EXPECT_EQ(j["scenario"], "unit_report");
  EXPECT_DOUBLE_EQ(j["predictions"]["frozen"]["max_pos"].get<double>(), 1e-3);
  const double drift = std::hypot(0.001, 0.002);
  EXPECT_NEAR(j["predictions"]["analytic"]["missed_pos_share"].get<double>(), 1e-9 / drift, 1e-15);
  ASSERT_EQ(j["maneuvers"].size(), 1u);
  EXPECT_EQ(j["maneuvers"][0]["label"], "move A to 30 deg");
  EXPECT_TRUE(j["maneuvers"][0].contains("analytic"));
}

TEST(Report, CsvHasAHeaderAndOneRowPerStridePlusTheLast) {
  const Comparison c = sample();
  const std::string csv = trajectoryCsv(c, 30);
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "t,sim_x,sim_y,sim_yaw,analytic_x,analytic_y,analytic_yaw,frozen_x,frozen_y,frozen_yaw,"
            "analytic_err_pos,analytic_err_yaw,frozen_err_pos,frozen_err_yaw");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 5);  // samples 0, 30, 60, 90 and the last (100)
  EXPECT_EQ(csvStride(c), 10);
}

TEST(Report, TableNamesEveryPrediction) {
  const std::string t = formatTable(sample());
  EXPECT_NE(t.find("analytic error"), std::string::npos);
  EXPECT_NE(t.find("frozen error"), std::string::npos);
  EXPECT_NE(t.find("move A to 30 deg"), std::string::npos);
}

TEST(Report, GnuplotDrawsThreePngs) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) GTEST_SKIP() << "no gnuplot";
  const fs::path dir =
      fs::temp_directory_path() / ("fssim_report_test_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const WrittenOutputs w = writeComparison(sample(), dir, true);
  EXPECT_TRUE(w.notices.empty()) << (w.notices.empty() ? "" : w.notices[0]);
  for (const char* p : {"compare_drift.png", "compare_path.png", "compare_error.png"}) {
    ASSERT_TRUE(fs::exists(dir / p)) << p;
    const std::string bytes = readFile(dir / p);
    ASSERT_GT(bytes.size(), 8u);
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << p;
    EXPECT_FALSE(fs::exists(dir / (std::string(p) + ".tmp")));
  }
  EXPECT_TRUE(fs::exists(dir / "compare.json"));
  EXPECT_TRUE(fs::exists(dir / "compare.csv"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace fssim::compare
