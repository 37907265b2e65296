// The calibration's parametric forward kinematics (planar_fk.hpp) against MuJoCo's: with the
// parameters read from a testbed, the predicted end-effector pose equals the pose of the
// generated model's `<leaf>_ee` site, for every arm and end effector of the shipped testbeds
// (faces +x and -x, branches), at random poses.
#include "fssim/calibrate/planar_fk.hpp"

#include <gtest/gtest.h>

#include <random>

#include "calibrate/campaign.hpp"
#include "fssim/calibrate/kinematic.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

constexpr double kFkTol = 1e-12;  // two exact kinematics of the same chain, ~1.6 m long [m, rad]

class EveryArm : public ::testing::TestWithParam<const char*> {};

TEST_P(EveryArm, PredictsTheEndEffectorSiteOfTheGeneratedModel) {
  test::MujocoWarningGuard guard;
  const Testbed tb = loadTestbed(test::modelPath(GetParam()));
  test::MujocoRig rig(tb);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  int checked = 0;
  for (const Arm& arm : tb.arms) {
    for (int leaf : arm.links) {
      if (!tb.links[static_cast<std::size_t>(leaf)].isLeaf()) continue;
      calib::KinematicOptions opt;
      opt.arm = arm.name;
      opt.ee = tb.links[static_cast<std::size_t>(leaf)].name;
      std::vector<int> chain;
      try {
        chain = calib::calibrationChain(tb, opt.arm, opt.ee);
      } catch (const InputError&) {
        continue;  // a chain through an 'attach' placement: not a calibration chain
      }
      Eigen::VectorXd x;
      std::vector<calib::Parameter> params;
      const calib::PlanarChain c = calib::kinematicChain(tb, opt, x, params);
      const int site = mj_name2id(rig.m.get(), mjOBJ_SITE, (opt.ee + "_ee").c_str());
      const int base = mj_name2id(rig.m.get(), mjOBJ_SITE, "base_marker");
      for (int k = 0; k < 20; ++k) {
        rig.setBase(u(rng), u(rng), 2 * u(rng));
        for (int i = 0; i < tb.numJoints(); ++i) rig.d->qpos[rig.qadr[static_cast<std::size_t>(i)]] = u(rng);
        mj_forward(rig.m.get(), rig.d.get());
        const mjtNum* pb = rig.d->site_xpos + 3 * base;
        const mjtNum* Rb = rig.d->site_xmat + 9 * base;
        const double b[3] = {pb[0], pb[1], std::atan2(Rb[3], Rb[0])};
        std::vector<double> q;
        for (int li : c.links) q.push_back(rig.d->qpos[rig.qadr[static_cast<std::size_t>(li)]]);
        double ee[3];
        calib::planarEndEffector(c, x.data(), b, q.data(), ee);
        const mjtNum* pe = rig.d->site_xpos + 3 * site;
        const mjtNum* Re = rig.d->site_xmat + 9 * site;
        EXPECT_NEAR(ee[0], pe[0], kFkTol);
        EXPECT_NEAR(ee[1], pe[1], kFkTol);
        EXPECT_NEAR(std::remainder(ee[2] - std::atan2(Re[3], Re[0]), 2 * M_PI), 0.0, kFkTol);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 0);
}

INSTANTIATE_TEST_SUITE_P(Shipped, EveryArm,
                         ::testing::Values("fss_marsman_nominal.yaml", "fss_marsman_calibrated.yaml",
                                           "fss_marsman_two_arm.yaml", "fss_marsman_branching.yaml"),
                         [](const auto& info) {
                           std::string s = info.param;
                           s = s.substr(0, s.find('.'));
                           for (char& ch : s)
                             if (ch == '-' || ch == '.') ch = '_';
                           return s;
                         });

}  // namespace
}  // namespace fssim
