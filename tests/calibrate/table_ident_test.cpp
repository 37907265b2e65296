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
// the tilt within 1 urad, the tube's stiffness within 20 %, each estimate within 4 reported
// sigmas.
constexpr double kTiltTol = 1e-6;           // [rad]
constexpr double kStiffnessRel = 0.2;
constexpr double kSigmas = 4.0;
// The campaign of the test: training floats (shorter under ASan, ~8x slower), 2 Hz samples.
constexpr int kTrainRuns = test::kAddressSanitizer ? 3 : 4;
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

TEST(TableIdent, RecoversARandomTruthAndPredictsHeldOutFloats) {
  test::MujocoWarningGuard guard;
  test::TempDir dir("table_ident");
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  std::mt19937_64 rng(20261222);
  const test::FloatTruth truth = test::drawTruth(rng, dir.path(), 2);
  std::vector<CoastingRun> runs;
  const auto t0 = std::chrono::steady_clock::now();
  for (int r = 0; r < kTrainRuns + 2; ++r) {
    const double T = r < kTrainRuns ? kTrainS : kHeldOutS;
    runs.push_back(test::simulateFloat(dir.path(), tb, truth, test::drawRelease(rng, 4), T,
                                       kRateHz, 100 + r));
  }
  const auto t1 = std::chrono::steady_clock::now();
  {
    const double s0[6] = {0, 0, 0, 0, 0, 0};
    const auto a = std::chrono::steady_clock::now();
    predictCoasting(tb, truth.p, runs.back(), s0);
    std::printf("simulated %.2f s; one 60-s prediction %.4f s\n",
                std::chrono::duration<double>(t1 - t0).count(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
    std::fflush(stdout);
  }
  TableIdentOptions opt;
  opt.max_degree = 2;
  opt.held_out = {kTrainRuns, kTrainRuns + 1};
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
  std::printf("simulated %.2f s, identified %.2f s; degree %d, sigma0 %.3f, condition %.3g, %s\n",
              std::chrono::duration<double>(t1 - t0).count(),
              std::chrono::duration<double>(t2 - t1).count(), res.degree, res.sigma0,
              res.ident.condition, res.termination.c_str());
  for (std::size_t i = 0; i < res.names.size(); ++i)
    std::printf("  %-24s %12.5g +- %10.3g\n", res.names[i].c_str(), res.x[i], res.sigma[i]);
  for (const std::string& u : res.undetermined) std::printf("  %s\n", u.c_str());
  EXPECT_TRUE(res.converged) << res.termination;
  EXPECT_EQ(res.degree, 2);
  // Tilt: the truth's degree-1 terms at the origin.
  const devices::TableField plane{"", {0, 0}, 2.0, {truth.p.field.terms[0], truth.p.field.terms[1]}};
  const Eigen::Vector2d g = plane.gradient(0, 0);
  EXPECT_NEAR(res.tilt_angle, std::asin(g.norm()), kTiltTol);
  EXPECT_NEAR(res.estimate.tube.stiffness, truth.p.tube.stiffness,
              kStiffnessRel * truth.p.tube.stiffness);
  // Every field term within kSigmas of the truth.
  for (std::size_t k = 0; k < truth.p.field.terms.size(); ++k)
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
    EXPECT_GT(miss_flat, kFlatTableMiss);
  }
}

}  // namespace
}  // namespace fssim::calib
