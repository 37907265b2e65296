// Full chain joint state -> H0, H0m, Hm for the nominal 4-link testbed: the analytic model
// (forwardKinematics + massMatrix) beside MuJoCo's mj_kinematics + mj_comPos + mj_crb (and
// + mj_fullM) on the generated ideal model, in one binary. Prints the time ratio at the end.
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "fssim/dynamics/kinematics.hpp"
#include "fssim/dynamics/mass_matrix.hpp"
#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"

namespace {

using namespace fssim;

const Testbed& nominal() {
  static const Testbed tb =
      loadTestbed(std::string(FSSIM_SOURCE_DIR) + "/models/fss_marsman_nominal.yaml");
  return tb;
}

// A fixed set of joint states cycled through, so neither side sees a constant input.
constexpr int kStates = 64;
std::vector<Eigen::VectorXd> states(int n) {
  std::mt19937 g(1);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  std::vector<Eigen::VectorXd> v(kStates, Eigen::VectorXd(n + 3));
  for (auto& s : v)
    for (int k = 0; k < n + 3; ++k) s[k] = u(g);
  return v;
}

std::map<std::string, double>& perEval() {
  static std::map<std::string, double> m;
  return m;
}

void BM_Analytic(benchmark::State& st) {
  const Testbed& tb = nominal();
  const dyn::Model m(tb, dyn::gravityFor(tb, BearingModel::Ideal));
  dyn::Workspace ws(m);
  const auto S = states(m.n);
  int i = 0;
  for (auto _ : st) {
    const Eigen::VectorXd& s = S[static_cast<std::size_t>(i++ & (kStates - 1))];
    dyn::forwardKinematics(m, dyn::planarPose(s[0], s[1], s[2], 0.25), s.tail(m.n), ws);
    dyn::massMatrix(m, ws);
    benchmark::DoNotOptimize(ws.H.data());
    benchmark::ClobberMemory();
  }
}

void runMujoco(benchmark::State& st, bool fullM) {
  ModelOptions opt;
  opt.bearing = BearingModel::Ideal;
  MjModelPtr mj = buildMujocoModel(nominal(), opt);
  MjDataPtr d(mj_makeData(mj.get()));
  const auto S = states(mj->nv - 3);
  std::vector<mjtNum> dense(static_cast<std::size_t>(mj->nv * mj->nv));
  int i = 0;
  for (auto _ : st) {
    const Eigen::VectorXd& s = S[static_cast<std::size_t>(i++ & (kStates - 1))];
    for (int k = 0; k < mj->nq; ++k) d->qpos[k] = s[k];
    mj_kinematics(mj.get(), d.get());
    mj_comPos(mj.get(), d.get());
    mj_crb(mj.get(), d.get());
    if (fullM) mj_fullM(mj.get(), dense.data(), d->qM);
    benchmark::DoNotOptimize(d->qM);
    benchmark::ClobberMemory();
  }
}
void BM_Mujoco_Crb(benchmark::State& st) { runMujoco(st, false); }
void BM_Mujoco_CrbFullM(benchmark::State& st) { runMujoco(st, true); }

BENCHMARK(BM_Analytic);
BENCHMARK(BM_Mujoco_Crb);
BENCHMARK(BM_Mujoco_CrbFullM);

// Collects per-iteration real time of each benchmark for the ratio line.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && r.iterations > 0)
        perEval()[r.benchmark_name()] = r.GetAdjustedCPUTime();  // ns; CPU time, as the
                                                                 // 2-core machine is shared
    ConsoleReporter::ReportRuns(runs);
  }
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  RatioReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  const auto& t = perEval();
  if (t.count("BM_Analytic") && t.count("BM_Mujoco_Crb") && t.count("BM_Mujoco_CrbFullM")) {
    const double a = t.at("BM_Analytic");
    std::printf("CPU time per evaluation: analytic H0,H0m,Hm %.1f ns; MuJoCo kinematics+comPos+crb %.1f ns "
                "(ratio MuJoCo/analytic %.2f); with mj_fullM: %.1f ns (ratio %.2f)\n",
                a, t.at("BM_Mujoco_Crb"), t.at("BM_Mujoco_Crb") / a, t.at("BM_Mujoco_CrbFullM"),
                t.at("BM_Mujoco_CrbFullM") / a);
  }
  benchmark::Shutdown();
  return 0;
}
