// Identification of the table field, the pad drags, the air tube and the base Izz from coasting
// floats (issue 30 item 3): synthetic floats of a seeded random truth made with the simulator
// and its VICON emulation (coasting_floats.hpp); the truth recovered within the stated
// tolerances; held-out 60-s floats' drift predicted within 1 cm by the identified model, against
// more than 10 cm by a flat table.
#include "fssim/calibrate/table_ident.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cstdio>

#include "coasting_floats.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "support/sanitizer.hpp"

namespace fssim::calib {
namespace {

// The figures: a 60-s held-out float's drift predicted within 1 cm; a flat table
// misses it by more than 10 cm.
constexpr double kHeldOutDriftTol = 0.01;   // [m]
constexpr double kFlatTableMiss = 0.10;     // [m]
constexpr double kHeldOutS = 60.0;          // [s]
// Recovery tolerances on this campaign (stated in docs/CALIBRATION.md, "Table identification"):
// the tilt within 1 urad, the tube's stiffness within 20 %, each field term and pad drag within
// 4 reported sigmas.
constexpr double kTiltTol = 1e-6;           // [rad]
constexpr double kStiffnessRel = 0.2;
constexpr double kSigmas = 4.0;
// The campaign of the test: training floats (shorter under ASan, ~8x slower), 2 Hz samples.
constexpr int kTrainRuns = test::kAddressSanitizer ? 3 : 4;
constexpr int kHeldOutRuns = test::kAddressSanitizer ? 1 : 2;
constexpr double kTrainS = test::kAddressSanitizer ? 30.0 : 40.0;
constexpr double kRateHz = 1.0;

// How far the prediction of `p` lands from a float's last measured marker position. The float
// was released at rest: the initial state is the first VICON frame's pose, at rest (its noise is
// part of the miss).
double finalMiss(const Testbed& tb, const TableIdentParams& p, const CoastingRun& run) {
  const Eigen::Vector3d m0 = run.marker.front();
  const Eigen::Vector2d off = Eigen::Rotation2Dd(m0.z()) * tb.base.marker.head<2>();
  const double s[6] = {m0.x() - off.x(), m0.y() - off.y(), m0.z(), 0.0, 0.0, 0.0};
  const auto pred = predictCoasting(tb, p, run, s);
  return (pred.back() - run.marker.back()).head<2>().norm();
}

struct Campaign {
  int train_runs, held_out;
  double train_s;
  int truth_degree, max_degree;
  uint64_t seed;
  bool flat_misses = true;  // the truth makes the held-out floats drift beyond kFlatTableMiss
};

// Simulates a campaign of a seeded random truth, identifies it, and checks the claims; returns
// the identification's wall time [s].
double identifyCampaign(const Campaign& c) {
  test::MujocoWarningGuard guard;
  test::TempDir dir("table_ident");
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  std::mt19937_64 rng(c.seed);
  const test::FloatTruth truth = test::drawTruth(rng, dir.path(), c.truth_degree);
  std::vector<CoastingRun> runs;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < c.train_runs + c.held_out; ++r) {
    const double T = r < c.train_runs ? c.train_s : kHeldOutS;
    runs.push_back(test::simulateFloat(dir.path(), tb, truth, test::drawRelease(rng, 4), T,
                                       kRateHz, 100 + r));
  }
  const auto t1 = std::chrono::steady_clock::now();
  TableIdentOptions opt;
  opt.max_degree = c.max_degree;
  for (int h = 0; h < c.held_out; ++h) opt.held_out.push_back(c.train_runs + h);
  TableIdentParams start;
  start.base_izz = 0.22;
  start.tube.anchor = truth.p.tube.anchor;   // measured in the lab (where the tube hangs)
  start.tube.attach = truth.p.tube.attach;  // the attach point is known (where the tube is)
  start.tube.stiffness = 1e-3;
  start.tube.damping = 0.05;
  start.drag_base = 0.05;
  start.drag_link = 0.05;
  const TableIdentResult res = identifyTable(tb, runs, start, opt);
  const auto t2 = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(t2 - t1).count();
  std::printf("%d runs: simulated %.2f s, identified %.2f s; degree %d, sigma0 %.3f, "
              "condition %.3g, %s\n",
              c.train_runs + c.held_out, std::chrono::duration<double>(t1 - t0).count(), wall,
              res.degree, res.sigma0, res.ident.condition, res.termination.c_str());
  for (int it : res.iterations) std::printf("  fit: %d LM iterations\n", it);
  for (std::size_t i = 0; i < res.names.size(); ++i)
    std::printf("  %-24s %12.5g +- %10.3g\n", res.names[i].c_str(), res.x[static_cast<Eigen::Index>(i)],
                res.sigma[static_cast<Eigen::Index>(i)]);
  for (const std::string& u : res.undetermined) std::printf("  %s\n", u.c_str());
  std::printf("truth:");
  for (const devices::TableTerm& t : truth.p.field.terms) std::printf(" x%dy%d %.4g um", t.i, t.j, t.c * 1e6);
  std::printf("; drags %.4g %.4g; tube %.4g N/m %.4g N s/m; Izz %.4g\n", truth.p.drag_base,
              truth.p.drag_link, truth.p.tube.stiffness, truth.p.tube.damping, truth.p.base_izz);
  EXPECT_TRUE(res.converged) << res.termination;
  EXPECT_EQ(res.degree, c.truth_degree);
  // Tilt: the truth's degree-1 terms at the origin.
  const devices::TableField plane{"", {0, 0}, 2.0, {truth.p.field.terms[0], truth.p.field.terms[1]}};
  EXPECT_NEAR(res.tilt_angle, std::asin(plane.gradient(0, 0).norm()), kTiltTol);
  EXPECT_NEAR(res.estimate.tube.stiffness, truth.p.tube.stiffness,
              kStiffnessRel * truth.p.tube.stiffness);
  // Pad drags within kSigmas of the truth (they follow the field terms).
  const Eigen::Index nt = static_cast<Eigen::Index>(res.names.size()) - 5;
  EXPECT_NEAR(res.estimate.drag_base, truth.p.drag_base, kSigmas * res.sigma[nt]);
  EXPECT_NEAR(res.estimate.drag_link, truth.p.drag_link, kSigmas * res.sigma[nt + 1]);
  // Every field term within kSigmas of the truth (the terms come first, in the truth's order).
  for (std::size_t k = 0; k < truth.p.field.terms.size() && res.degree == c.truth_degree; ++k)
    EXPECT_NEAR(res.x[static_cast<Eigen::Index>(k)], truth.p.field.terms[k].c * 1e6,
                kSigmas * res.sigma[static_cast<Eigen::Index>(k)])
        << res.names[k];
  // Held-out floats: the drift over 60 s.
  TableIdentParams flat;
  flat.base_izz = 0.22;
  for (int h : opt.held_out) {
    const CoastingRun& run = runs[static_cast<std::size_t>(h)];
    const double drift = (run.marker.back() - run.marker.front()).head<2>().norm();
    const double miss = finalMiss(tb, res.estimate, run);
    const double miss_flat = finalMiss(tb, flat, run);
    std::printf("held-out %s: drift %.3f m, identified misses %.4f m, flat table %.3f m\n",
                run.label.c_str(), drift, miss, miss_flat);
    EXPECT_LT(miss, kHeldOutDriftTol);
    if (c.flat_misses) {
      EXPECT_GT(miss_flat, kFlatTableMiss);
    }
  }
  return wall;
}

TEST(TableIdent, RecoversARandomTruthAndPredictsHeldOutFloats) {
  identifyCampaign({kTrainRuns, kHeldOutRuns, kTrainS, 2, 2, 20261222});
}

// The speed figure: a 30-run campaign of 60-s floats (a cubic truth, degrees 1-3 tried)
// identified in under a minute. Minutes of simulation: run it by hand,
//   build/test_calibrate --gtest_also_run_disabled_tests --gtest_filter='*ThirtyRun*'
TEST(TableIdent, DISABLED_ThirtyRunCampaignInUnderAMinute) {
  // (Its cubic truth of seed 7 drifts the held-out floats by 1-8 cm only: no flat-table bound.)
  const double wall = identifyCampaign({26, 4, 60.0, 3, 3, 7, false});
  EXPECT_LT(wall, 60.0);
}

}  // namespace
}  // namespace fssim::calib
