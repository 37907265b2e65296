#pragma once
// Shared setup of the render tests: the nominal testbed's MuJoCo model at a small size, a
// synthetic recorded trajectory, and a scratch folder.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "fssim/model/mjcf.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/render/state_csv.hpp"
#include "support/test_model.hpp"

namespace fssim::test {

inline const Testbed& nominalTestbed() {
  static const Testbed tb = loadTestbed(FSSIM_SOURCE_DIR "/models/fss_marsman_nominal.yaml");
  return tb;
}

inline TestModel nominalModel(BearingModel bearing = BearingModel::Ideal, int off = 320) {
  ModelOptions mo;
  mo.bearing = bearing;
  mo.offwidth = off;
  mo.offheight = off;
  TestModel m = compile(nominalTestbed(), mo);
  // A small shadow map keeps the software-rendered tests fast; the look is not under test.
  // (Tests only: a CompiledModel is otherwise never changed after it is built.)
  const_cast<mjModel*>(m.get())->vis.quality.shadowsize = 512;
  return m;
}

/// A states CSV of `n` samples at `dt`: the base drifts along x and turns; the joints swing.
/// Columns deliberately out of the canonical order, with an extra column.
inline std::string syntheticStatesCsv(int n, double dt) {
  std::string s = "extra,q_B,t,base_x,base_y,base_z,base_qw,base_qx,base_qy,base_qz,q_A,q_C,q_D\n";
  for (int i = 0; i < n; ++i) {
    const double t = i * dt;
    const double yaw = 0.3 * std::sin(0.5 * t);
    char row[512];
    std::snprintf(row, sizeof(row), "%d,%.9f,%.9f,%.9f,%.9f,0.25,%.12f,0,0,%.12f,%.9f,%.9f,%.9f\n",
                  i, 0.8 * std::sin(0.7 * t), t, -0.2 + 0.1 * t, 0.15 * std::sin(0.4 * t),
                  std::cos(yaw / 2), std::sin(yaw / 2), 0.5 * std::sin(0.6 * t),
                  -0.6 * std::sin(0.8 * t), 0.9 * std::sin(1.1 * t));
    s += row;
  }
  return s;
}

/// A fresh scratch folder, removed on destruction.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag)
      : path_(std::filesystem::temp_directory_path() /
              ("fssim_render_" + tag + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Render-job options writing into `dir`, without a progress bar.
inline RenderJobOptions quietJob(const ScratchDir& dir) {
  RenderJobOptions opt;
  opt.out_dir = dir.path();
  opt.progress = false;
  return opt;
}

}  // namespace fssim::test
