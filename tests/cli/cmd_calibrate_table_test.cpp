// `fssim calibrate table`: lab logs of synthetic coasting floats (the simulator and its VICON
// emulation, encoded by the streams' codecs into the lab log format) identified into a table map
// and a devices: snippet the scenario reads; bad input refused with exit 2 and nothing written.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../calibrate/coasting_floats.hpp"
#include "fssim/devices/telemetry.hpp"
#include "fssim/lab/lab_log.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "support/paths.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;
// [s] per float: shorter floats leave Izz and the damping so loose that LM does not converge
constexpr double kFloatS = 60.0;

// A lab log of one float: the base's Vicon frames (10 Hz here) and each link's telemetry at
// 10 Hz, on a host clock starting at 1.7e18 ns that runs 1 / speed of the float's (a twin at
// --speed K).
void writeFloatLog(const fs::path& dir, const Testbed& tb, const calib::CoastingRun& run,
                   double speed = 1.0) {
  lab::LabLog log;
  log.manifest.layout = lab::layoutOf(test::modelPath("fss_marsman_nominal.yaml").string());
  log.manifest.source = "fssim.lab client";
  const int64_t t0 = 1'700'000'000'000'000'000;
  for (std::size_t k = 0; k < run.t.size(); ++k) {
    const int64_t t = t0 + static_cast<int64_t>(std::llround(run.t[k] / speed * 1e9));
    twin::ViconObject o;
    o.setName("base");
    o.trans_mm = {run.marker[k].x() * 1e3, run.marker[k].y() * 1e3, 200.0};
    o.rot_rad = {0.0, 0.0, run.marker[k].z()};
    lab::Record v;
    v.t_ns = t;
    v.stream = lab::Stream::Vicon;
    v.payload.resize(twin::kViconMaxDatagram);
    v.payload.resize(static_cast<std::size_t>(
        twin::encodeViconDatagram(static_cast<uint32_t>(k), std::span(&o, 1), v.payload)));
    log.records.push_back(v);
    for (std::size_t i = 0; i < tb.links.size(); ++i) {
      const auto d = devices::encodeTelemetry(static_cast<float>(run.q[static_cast<Eigen::Index>(i)]),
                                              0.0f, 0.0f);
      lab::Record r;
      r.t_ns = t + 1000;
      r.link = static_cast<int>(i);
      r.payload.assign(d.begin(), d.end());
      log.records.push_back(r);
    }
  }
  lab::writeLabLog(dir, log);
}

TEST(CmdCalibrateTable, IdentifiesLogsIntoATableMapAndADevicesSnippet) {
  test::TempDir dir("cal_table");
  const Testbed tb = loadTestbed(test::modelPath("fss_marsman_nominal.yaml").string());
  std::mt19937_64 rng(5);
  const test::FloatTruth truth = test::drawTruth(rng, dir.path(), 1);
  std::string logs;
  for (int r = 0; r < 4; ++r) {
    const auto run = test::simulateFloat(dir.path(), tb, truth, test::drawRelease(rng, 4),
                                         kFloatS, 10.0, 40 + r);
    const fs::path d = dir.path() / ("float" + std::to_string(r));
    // Every other float from a twin at --speed 2: calibrate table reads it in the float's own
    // seconds (it read host time: a tilt speed^2 too large, a new user's finding).
    writeFloatLog(d, tb, run, r % 2 == 1 ? 2.0 : 1.0);
    logs += " '" + d.string() + "'";
  }
  const std::string anchor = fmt::format(" --anchor {} {} --attach {} {}", truth.p.tube.anchor.x(),
                                         truth.p.tube.anchor.y(), truth.p.tube.attach.x(),
                                         truth.p.tube.attach.y());
  const fs::path map = dir.path() / "granite.yaml";
  const auto r = test::runFssim("calibrate table" + logs +
                                " --testbed models/fss_marsman_nominal.yaml --max-degree 1 "
                                "--held-out 0" + anchor + " -o '" + map.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tilt"), std::string::npos) << r.output;
  // The map and the snippet load as a scenario's devices: do.
  const devices::TableField f = devices::loadTableMap(map.string());
  EXPECT_GE(f.degree(), 1);
  const fs::path snippet = dir.path() / "granite.devices.yaml";
  ASSERT_TRUE(fs::exists(snippet));
  const devices::DeviceConfig cfg = devices::parseDeviceConfig(
      YAML::LoadFile(snippet.string()), YamlCtx{snippet.string(), "devices"});
  EXPECT_TRUE(cfg.table.any());
  EXPECT_TRUE(cfg.tube.on());
  // The tilt of a plane truth is found within 1 urad.
  const Eigen::Vector2d g_true = truth.p.field.gradient(0, 0), g = f.gradient(0, 0);
  EXPECT_LT((g - g_true).norm(), 1e-6) << r.output;

  // Bad input: exit 2, nothing written.
  const fs::path out2 = dir.path() / "other.yaml";
  const std::pair<std::string, std::string> bads[] = {
      {"calibrate table '" + (dir.path() / "nowhere").string() +
           "' --testbed models/fss_marsman_nominal.yaml" + anchor + " -o '" + out2.string() + "'",
       "nowhere"},
      {"calibrate table" + logs + " --testbed models/fss_marsman_nominal.yaml" + anchor + " -o '" +
           (dir.path() / "map.txt").string() + "'",
       "-o"},
      {"calibrate table" + logs + " --testbed models/fss_marsman_nominal.yaml --max-degree 9" +
           anchor + " -o '" + out2.string() + "'",
       "--max-degree"},
      // Without the measured anchor the tube's pull would pass for a tilt: required.
      {"calibrate table" + logs + " --testbed models/fss_marsman_nominal.yaml -o '" +
           out2.string() + "'",
       "--anchor"}};
  for (const auto& [bad, named] : bads) {
    const auto b = test::runFssim(bad);
    EXPECT_EQ(b.exit_code, 2) << bad << "\n" << b.output;
    EXPECT_NE(b.output.find(named), std::string::npos) << bad << "\n" << b.output;
  }
  EXPECT_FALSE(fs::exists(out2));
  EXPECT_FALSE(fs::exists(dir.path() / "map.txt"));
}

}  // namespace
}  // namespace fssim
