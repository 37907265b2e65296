// `fssim dynamics`: the JSON it prints equals the library's numbers; bad input exits 2.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "support/paths.hpp"

namespace fssim::dyn {
namespace {

// Runs the fssim binary; returns the exit code and stdout.
int run(const std::string& args, std::string& out) {
  const std::string cmd = std::string(FSSIM_BINARY) + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  std::array<char, 4096> buf{};
  out.clear();
  std::size_t k;
  while ((k = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), k);
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(DynamicsCommand, PrintsTheModelAtTheGivenState) {
  const std::string file = test::modelPath("fss_marsman_branching.yaml").string();
  std::string out;
  ASSERT_EQ(run("dynamics " + file + " --q 0.1,0.2,-0.3,0.4,0.5,-0.2,0.3 --qdot 0.5,0,0,0,0,0.1,0 "
                "--base 0.1,0.2,0.3",
                out),
            0);
  const auto j = nlohmann::json::parse(out);
  const Testbed tb = loadTestbed(file);
  const Model m(tb, gravityFor(tb, tb.bearing));
  Workspace ws(m);
  Eigen::VectorXd q(7), qd(7);
  q << 0.1, 0.2, -0.3, 0.4, 0.5, -0.2, 0.3;
  qd << 0.5, 0, 0, 0, 0, 0.1, 0;
  forwardKinematics(m, planarPose(0.1, 0.2, 0.3, tb.base.com_height), q, ws);
  massMatrix(m, ws);
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 7; ++c) EXPECT_DOUBLE_EQ(j["H0m"][r][c].get<double>(), ws.H(r, 6 + c));
  const Vec6 t0 = baseTwistFromMomentum(ws, qd, Vec6::Zero());
  for (int k = 0; k < 6; ++k)
    EXPECT_DOUBLE_EQ(j["base_twist_from_momentum"]["t0"][k].get<double>(), t0[k]);
  EXPECT_EQ(j["C"].size(), 13u);
  EXPECT_EQ(j["joints"][4], "E");
  // Same input, same bytes.
  std::string again;
  run("dynamics " + file + " --q 0.1,0.2,-0.3,0.4,0.5,-0.2,0.3 --qdot 0.5,0,0,0,0,0.1,0 "
      "--base 0.1,0.2,0.3",
      again);
  EXPECT_EQ(out, again);
}

TEST(DynamicsCommand, BadInputExitsTwo) {
  const std::string file = test::modelPath("fss_marsman_nominal.yaml").string();
  std::string out;
  EXPECT_EQ(run("dynamics " + file + " --q 1,2", out), 2);
  EXPECT_EQ(run("dynamics " + file + " --base 1,x,2", out), 2);
  EXPECT_EQ(run("dynamics " + file + " --base 1,2", out), 2);
  EXPECT_TRUE(out.empty());
}

}  // namespace
}  // namespace fssim::dyn
