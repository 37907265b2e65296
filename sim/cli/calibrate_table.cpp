#include "cli/calibrate_table.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cli/command.hpp"
#include "fssim/devices/telemetry.hpp"
#include "fssim/lab/lab_log.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/util/error.hpp"

namespace fssim::cli {

namespace {
constexpr double kMinCoastS = 10.0;      // [s]
constexpr double kHeldJointRad = 2e-3;   // a joint that moves more is not held [rad]
constexpr double kNs = 1e-9;
constexpr double kUnitSpeedTol = 0.02;  // a log timed within 2 % of the firmware is at speed 1
}  // namespace

namespace {

// Simulated seconds per host second of `log`: the firmware's tick period over the median
// interval of link 0's telemetry arrivals (a twin at --speed K logs K; the lab 1, within the
// clocks' drift). fssim replay fits the same scale from every link's tick line (docs/REPLAY.md);
// here a median is enough to refuse or rescale a sped-up log.
double logSpeed(const lab::LabLog& log, const Testbed& tb, const std::string& where) {
  std::vector<int64_t> t;
  for (const lab::Record& r : log.records)
    if (r.stream == lab::Stream::Telemetry && r.link == 0) t.push_back(r.t_ns);
  if (t.size() < 3) throw InputError(where, 0, "link 0", "too little telemetry to time the log");
  std::vector<int64_t> dt;
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) dt.push_back(t[i] - t[i - 1]);
  if (dt.empty()) throw InputError(where, 0, "link 0", "telemetry with no time between datagrams");
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  const double median_s = static_cast<double>(dt[dt.size() / 2]) * kNs;
  return 1.0 / (tb.links.front().servo.firmware_rate_hz * median_s);
}

}  // namespace

calib::CoastingRun coastingRunOfLog(const std::filesystem::path& dir, const Testbed& tb,
                                    double rate_hz, double settle_s) {
  const lab::LabLog log = lab::readLabLog(dir);
  const std::string where = (dir / lab::kDatagramsFile).string();
  // Host time runs 1 / speed of the floated system's (a twin at --speed K): times, the settle
  // and the sampling are taken in the system's seconds. Within 2 % the log is the lab's own.
  double speed = logSpeed(log, tb, where);
  if (std::abs(speed - 1.0) < kUnitSpeedTol) speed = 1.0;
  settle_s /= speed;
  rate_hz *= speed;
  // The coast starts settle_s after the last command that was not zero.
  int64_t t_start = INT64_MIN;
  for (const lab::Record& r : log.records) {
    if (r.stream != lab::Stream::Command || r.payload.size() != 4) continue;
    std::array<uint8_t, 4> b{};
    std::copy(r.payload.begin(), r.payload.end(), b.begin());
    if (devices::decodeCommand(b) != 0.0f)
      t_start = std::max<int64_t>(t_start, r.t_ns + static_cast<int64_t>(settle_s / kNs));
  }
  calib::CoastingRun run;
  run.label = dir.filename().string();
  const int n = static_cast<int>(tb.links.size());
  std::vector<double> qsum(static_cast<std::size_t>(n), 0.0), qmin(qsum.size(), INFINITY),
      qmax(qsum.size(), -INFINITY);
  std::vector<int> qn(qsum.size(), 0);
  int64_t t0 = INT64_MIN, next = INT64_MIN;
  const int64_t every = static_cast<int64_t>(std::llround(1.0 / (rate_hz * kNs)));
  for (std::size_t i = 0; i < log.records.size(); ++i) {
    const lab::Record& r = log.records[i];
    if (r.t_ns < t_start) continue;
    if (r.stream == lab::Stream::Telemetry && r.link >= 0 && r.link < n &&
        r.payload.size() == 16) {
      devices::Datagram d{};
      std::copy(r.payload.begin(), r.payload.end(), d.begin());
      if (const auto t = devices::parseTelemetry(d)) {
        const auto k = static_cast<std::size_t>(r.link);
        qsum[k] += t->position;
        qmin[k] = std::min<double>(qmin[k], t->position);
        qmax[k] = std::max<double>(qmax[k], t->position);
        ++qn[k];
      }
    }
    if (r.stream != lab::Stream::Vicon || r.t_ns < next) continue;
    const auto v = twin::decodeViconDatagram(r.payload);
    if (!v) continue;
    for (const twin::ViconObject& o : v->objects) {
      if (o.nameView() != "base" || !std::isfinite(o.trans_mm[0]) || !std::isfinite(o.rot_rad[2]))
        continue;
      if (t0 == INT64_MIN) t0 = r.t_ns;
      run.t.push_back(static_cast<double>(r.t_ns - t0) * kNs * speed);
      run.marker.emplace_back(o.trans_mm[0] * 1e-3, o.trans_mm[1] * 1e-3, o.rot_rad[2]);
      next = r.t_ns + every;
    }
  }
  if (run.t.empty())
    throw InputError(where, 0, "vicon", "no Vicon frame of the base while coasting");
  if (run.t.back() < kMinCoastS)
    throw InputError(where, 0, "vicon",
                     fmt::format("coasts {:.1f} s, fewer than {} s", run.t.back(), kMinCoastS));
  run.q = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (qn[i] == 0)
      throw InputError(where, 0, fmt::format("link {}", k), "no telemetry while coasting");
    if (qmax[i] - qmin[i] > kHeldJointRad)
      throw InputError(where, 0, fmt::format("link {}", k),
                       fmt::format("moves by {:.2g} rad while coasting: not a held joint",
                                   qmax[i] - qmin[i]));
    run.q[k] = qsum[i] / qn[i];
  }
  return run;
}

namespace {

void printResult(const calib::TableIdentResult& r) {
  std::printf("table identification: degree %d (held-out RMS per degree:", r.degree);
  for (double e : r.held_out_rms) std::printf(" %.4g m", e);
  std::printf("), sigma0 %.3f, %s\n", r.sigma0, r.termination.c_str());
  std::printf("  tilt %.3f urad +- %.3f toward %.2f deg +- %.2f\n", r.tilt_angle * 1e6,
              std::sqrt(r.tilt_cov(0, 0)) * 1e6, r.tilt_direction * 180 / M_PI,
              std::sqrt(r.tilt_cov(1, 1)) * 180 / M_PI);
  for (std::size_t i = 0; i < r.names.size(); ++i)
    std::printf("  %-24s %12.6g +- %.3g\n", r.names[i].c_str(), r.x[static_cast<Eigen::Index>(i)],
                r.sigma[static_cast<Eigen::Index>(i)]);
  std::printf("  rank %d of %zu, condition %.3g\n", r.ident.rank, r.names.size(),
              r.ident.condition);
  for (const std::string& u : r.undetermined) std::printf("  %s\n", u.c_str());
}

}  // namespace

CLI::App* addTableCommand(CLI::App& app, TableArgs& t) {
  CLI::App* tab = app.add_subcommand(
      "table", "table field, pad drags, air tube and base Izz from coasting floats (lab logs)");
  tab->add_option("logs", t.logs, "lab log folders of coasting floats")->required();
  tab->add_option("--testbed", t.testbed, "testbed floated (models/*.yaml)")->required();
  tab->add_option("-o,--output", t.output, "table map to write (.yaml; snippet beside it)")
      ->required();
  tab->add_option("--max-degree", t.max_degree, "highest field degree tried");
  tab->add_option("--held-out", t.held_out, "last runs held out to choose the degree");
  // Required: with the anchor free (or silently 0, 0) the tube's constant pull k (anchor - p)
  // would pass for a tilt.
  tab->add_option("--anchor", t.anchor, "the air tube's anchor x y on the table [m] (measured)")
      ->expected(2)
      ->required();
  tab->add_option("--attach", t.attach, "the tube's attach point x y on the base [m]")
      ->expected(2)
      ->required();
  tab->add_option("--rate-hz", t.rate_hz, "Vicon samples used per second")
      ->check(positiveNumber());
  tab->add_option("--sigma-pos", t.sigma_position, "motion-capture position noise [m]")
      ->check(positiveNumber());
  tab->add_option("--sigma-angle-deg", t.sigma_angle_deg, "motion-capture angle noise [deg]")
      ->check(positiveNumber());
  return tab;
}

int runTable(const TableArgs& a) {
  const Testbed tb = loadTestbed(a.testbed);
  if (a.output.empty() || std::filesystem::path(a.output).extension() != ".yaml")
    flagError("-o", "the table map to write must be a .yaml file");
  if (a.max_degree < 1 || a.max_degree > devices::kMaxTableDegree)
    flagError("--max-degree", fmt::format("must lie in [1, {}]", devices::kMaxTableDegree));
  std::vector<calib::CoastingRun> runs;
  for (const std::string& l : a.logs) runs.push_back(coastingRunOfLog(l, tb, a.rate_hz, a.settle_s));
  calib::TableIdentOptions opt;
  opt.max_degree = a.max_degree;
  opt.sigma_position = a.sigma_position;
  opt.sigma_angle = a.sigma_angle_deg * M_PI / 180.0;
  const int held = a.held_out >= 0 ? a.held_out : static_cast<int>(runs.size()) / 3;
  if (held >= static_cast<int>(runs.size()))
    flagError("--held-out", "leaves no run to fit");
  for (int i = 0; i < held; ++i) opt.held_out.push_back(static_cast<int>(runs.size()) - 1 - i);
  calib::TableIdentParams start;
  start.base_izz = tb.base.inertia(2, 2);
  start.tube.attach = Eigen::Vector2d(a.attach[0], a.attach[1]);
  start.tube.anchor = Eigen::Vector2d(a.anchor[0], a.anchor[1]);
  start.tube.stiffness = 1e-3;
  start.tube.damping = 0.05;
  start.drag_base = 0.05;
  start.drag_link = 0.05;
  const calib::TableIdentResult r = calib::identifyTable(tb, runs, start, opt);
  printResult(r);
  if (!r.converged) {
    std::fprintf(stderr, "fssim calibrate table: not converged (%s): nothing written\n",
                 r.termination.c_str());
    return kFailure;
  }
  const std::filesystem::path map(a.output);
  std::filesystem::path snippet = map;
  snippet.replace_extension(".devices.yaml");
  const std::vector<std::string> header = {
      fmt::format("identified by fssim calibrate table from {} coasting floats", runs.size()),
      fmt::format("degree {} chosen by held-out error; sigma0 {:.3f}", r.degree, r.sigma0)};
  writeFileAtomic(map, devices::formatTableMap(r.estimate.field, header));
  writeFileAtomic(snippet, calib::devicesSnippet(tb, r.estimate, map.filename().string()));
  std::fprintf(stderr, "wrote %s and %s\n", map.c_str(), snippet.c_str());
  return kOk;
}

}  // namespace fssim::cli
