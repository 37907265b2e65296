// `fssim replay LOG`: a lab log run again beside the log (fssim/replay/replay.hpp).
#include "fssim/replay/replay.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "fssim/devices/mocap.hpp"
#include "fssim/model/servo_params.hpp"
#include "fssim/util/error.hpp"
#include "fssim/util/provenance.hpp"
#include "replay/alignment.hpp"
#include "replay/replay_setup.hpp"
#include "replay/residuals.hpp"
#include "replay/vicon_pass.hpp"

namespace fssim::replay {

namespace {

constexpr const char* kAxes[3] = {"x", "y", "yaw"};
// Firmware ticks of the trials that decide the commands sent just before t = 0.
constexpr long kPendingTrialTicks = 10;
// Smallest range of Vicon drifts searched (vicon_pass.hpp): 2000 ppm.
constexpr double kMinDrift = 2e-3;

// The replay, step by step: the log's streams with their replay steps, the simulation, the
// residual tables and statistics.
class Runner {
 public:
  /// `feed_pending[l]`: link l's commands sent within the period before t = 0 reach it.
  Runner(const LogStreams& s, const Alignment& a, Simulation& sim,
         const std::vector<std::string>& objects, const std::vector<std::string>& links,
         std::vector<uint8_t> feed_pending);
  /// Steps 0..last (the whole replay: totalSteps()), then the Vicon pass when whole.
  void run(long last);
  /// Sum of squared joint-angle residuals of link l [rad^2].
  double jointCost(std::size_t l) const;
  /// Per link, the commands sent within the period before t = 0.
  long pending(std::size_t l) const;
  ReplayResult& result() { return r_; }
  const ResidualStats& stats() const { return stats_; }
  const Segments& segments() const { return seg_; }
  long commandsBeforeOrigin() const { return before_origin_; }
  long commandsFed() const { return fed_; }
  long commandsOutOfRange() const { return out_of_range_; }
  long commandsSkipped() const { return skipped_; }
  long commandsTaken() const { return taken_; }
  long commandsRefused() const { return refused_; }
  /// Commands whose replay time is after the last step (never fed).
  long commandsAfterEnd() const;
  const ViconLag& viconLag() const { return lag_; }

 private:
  void feedCommands();
  bool maneuvering();
  void compareTelemetry(bool moving);

  const LogStreams& s_;
  const Alignment& a_;
  Simulation& sim_;
  ViconPass vicon_;
  ResidualStats stats_;
  Segments seg_;
  ReplayResult r_;
  std::vector<std::size_t> next_cmd_, next_tel_;
  std::vector<float> last_cmd_;
  std::vector<double> max_cmd_;
  std::vector<std::vector<double>> cmd_t_;  ///< per link, each command's replay time
  ViconLag lag_;
  std::size_t n_objects_, n_links_;
  std::vector<uint8_t> feed_pending_;
  double last_active_ = -1e300;  ///< the last time a command or a joint was active [s]
  long before_origin_ = 0, skipped_ = 0, fed_ = 0, out_of_range_ = 0, taken_ = 0, refused_ = 0;
  double fw_period_;
};

std::vector<std::string> quantities(const std::vector<std::string>& objects,
                                    const std::vector<std::string>& links) {
  std::vector<std::string> q;
  for (const auto& o : objects)
    for (const char* ax : kAxes) q.push_back(o + "_" + ax);
  for (const auto& l : links) {
    q.push_back("q_" + l);
    q.push_back("qdot_" + l);
  }
  return q;
}

Runner::Runner(const LogStreams& s, const Alignment& a, Simulation& sim,
               const std::vector<std::string>& objects, const std::vector<std::string>& links,
               std::vector<uint8_t> feed_pending)
    : s_(s),
      a_(a),
      sim_(sim),
      vicon_(sim, objects.size(), sim.totalSteps()),
      stats_(quantities(objects, links)),
      next_cmd_(links.size(), 0),
      next_tel_(links.size(), 0),
      last_cmd_(links.size(), 0.0f),
      n_objects_(objects.size()),
      n_links_(links.size()),
      feed_pending_(std::move(feed_pending)),
      fw_period_(a.period_ns / a.ns_per_s) {
  for (const auto& L : sim.model().testbed().links) max_cmd_.push_back(maxVelocityCommand(L.servo));
  for (std::size_t l = 0; l < n_links_; ++l) {
    cmd_t_.emplace_back();
    for (const CommandSample& c : s.commands[l]) cmd_t_.back().push_back(a.commandTime(l, c.t_ns));
  }
  r_.vicon_columns = {"t", "frame", "record", "maneuvering"};
  for (const auto& o : objects)
    for (const char* kind : {"log", "sim", "res"})
      for (const char* ax : kAxes) r_.vicon_columns.push_back(fmt::format("{}_{}_{}", o, ax, kind));
  r_.joint_columns = {"t",     "link",  "record",   "maneuvering", "q_log",
                      "q_sim", "q_res", "qdot_log", "qdot_sim",    "qdot_res"};
}

// Commands whose replay time is at or before step k enter their firmware now.
void Runner::feedCommands() {
  const double t = sim_.time();
  for (std::size_t l = 0; l < n_links_; ++l) {
    const auto& c = s_.commands[l];
    while (next_cmd_[l] < c.size() && cmd_t_[l][next_cmd_[l]] <= t + 1e-9) {
      const double tc = cmd_t_[l][next_cmd_[l]];
      const CommandSample& x = c[next_cmd_[l]++];
      if (std::abs(x.value) > max_cmd_[l]) {  // the link's decoder drops it (as the twin does)
        ++out_of_range_;
        continue;
      }
      // Before t = 0 a running firmware takes one per tick: what was sent a period or more
      // before is in the initial state; what was sent within the last period waits at tick 0.
      if (tc <= -fw_period_) {
        ++skipped_;
        continue;
      }
      if (tc < 0 && !feed_pending_[l]) {
        ++skipped_;
        continue;
      }
      if (tc < 0) ++before_origin_;
      sim_.sendVelocityCommand(static_cast<int>(l), static_cast<double>(x.value), x.record);
      last_cmd_[l] = x.value;
      ++fed_;
    }
  }
}

// Maneuvering while a link's latest command is not zero or a joint moves, and kSettleS after.
bool Runner::maneuvering() {
  for (std::size_t l = 0; l < n_links_; ++l)
    if (last_cmd_[l] != 0.0f || std::abs(sim_.qdot(static_cast<int>(l))) > kMovingRate) {
      last_active_ = sim_.time();
      return true;
    }
  return sim_.time() - last_active_ < kSettleS - 1e-9;
}

// Each datagram a firmware emitted now against the log's datagram of that link and tick.
void Runner::compareTelemetry(bool moving) {
  const double fw_period = a_.period_ns / a_.ns_per_s;
  for (const EmittedTelemetry& e : sim_.emittedTelemetry()) {
    const auto l = static_cast<std::size_t>(e.link);
    const long m = std::lround(e.t_sent / fw_period);
    const auto& tel = s_.telemetry[l];
    const auto& tick = a_.tel_tick[l];
    std::size_t& i = next_tel_[l];
    while (i < tel.size() && tick[i] < m) ++i;
    if (i == tel.size() || tick[i] != m) continue;  // lost on the way, or a second of a tick
    const auto sim = devices::parseTelemetry(e.bytes);
    if (!sim) continue;  // the replay's own firmware always closes its checksum
    const TelemetrySample& x = tel[i++];
    const double q = x.position, qs = sim->position, v = x.velocity, vs = sim->velocity;
    const double row[] = {e.t_sent,
                          static_cast<double>(l),
                          static_cast<double>(x.record),
                          moving ? 1.0 : 0.0,
                          q,
                          qs,
                          q - qs,
                          v,
                          vs,
                          v - vs};
    r_.joint_rows.insert(r_.joint_rows.end(), std::begin(row), std::end(row));
    stats_.add(3 * n_objects_ + 2 * l, q - qs, moving);
    stats_.add(3 * n_objects_ + 2 * l + 1, v - vs, moving);
  }
}

double Runner::jointCost(std::size_t l) const {
  const std::size_t w = r_.joint_columns.size();
  double c = 0.0;
  for (std::size_t i = 0; i + w <= r_.joint_rows.size(); i += w)
    if (r_.joint_rows[i + 1] == static_cast<double>(l))
      c += r_.joint_rows[i + 6] * r_.joint_rows[i + 6];
  return c;
}

long Runner::commandsAfterEnd() const {
  long n = 0;
  for (std::size_t l = 0; l < n_links_; ++l)
    n += static_cast<long>(s_.commands[l].size() - next_cmd_[l]);
  return n;
}

long Runner::pending(std::size_t l) const {
  return static_cast<long>(std::count_if(cmd_t_[l].begin(), cmd_t_[l].end(),
                                         [&](double t) { return t < 0 && t > -fw_period_; }));
}

void Runner::run(long last) {
  const long n = sim_.totalSteps();
  for (long k = 0; k <= last; ++k) {
    feedCommands();
    sim_.updateDevices();
    for (const devices::CommandEvent& e : sim_.commandEvents()) {
      taken_ += e.kind == devices::CommandEvent::Kind::Taken;
      refused_ += e.kind == devices::CommandEvent::Kind::Refused;
    }
    const bool moving = maneuvering();
    seg_.at(sim_.time(), moving);
    compareTelemetry(moving);
    vicon_.record(sim_, moving);
    if (k == n) break;
    sim_.integrate();
    if (sim_.diverged())
      throw Error(ErrorKind::Diverged, "", 0, "",
                  fmt::format("the replay diverged at t = {} s: {}", sim_.time(), sim_.error()));
  }
  r_.simulated_s = sim_.time();
  if (last < n) return;  // a trial
  // The Vicon frames at the lag their motion says, within a firmware period.
  const long max_shift = std::lround(a_.period_ns / a_.ns_per_s / a_.dt);
  // Drifts: up to 10 sigma of the rate the two host-clock lines give (the links' pooled), and
  // at least kMinDrift (a short log's lines are bent by the sender's own scheduling: a twin
  // catching up after its start).
  double links_var = 0.0;
  for (const ClockFit& f : a_.link) links_var += f.period_sigma_rel * f.period_sigma_rel;
  links_var /= static_cast<double>(a_.link.size() * a_.link.size());
  const double sigma = std::sqrt(links_var + a_.vicon.period_sigma_rel * a_.vicon.period_sigma_rel);
  lag_ = vicon_.estimateLag(s_, a_, max_shift, std::max(kMinDrift, 10.0 * sigma));
  vicon_.compare(s_, a_, lag_, r_, stats_);
}

// The replay's last step: the latest telemetry tick or Vicon frame it compares (within
// Alignment::end_s).
long lastStep(const Alignment& a, long steps_per_tick) {
  long last = 0;
  for (const auto& ticks : a.tel_tick)
    for (const int64_t m : ticks) last = std::max(last, static_cast<long>(m) * steps_per_tick);
  const long end = std::lround(a.end_s / a.dt);
  for (const long k : a.frame_step)
    if (k <= end) last = std::max(last, k);
  return last;
}

// Whether each link got the commands sent within the period before t = 0 (a link that was
// not yet up lost them; a running one holds them at tick 0): both trials over the first second,
// each link takes the one whose joint angles follow its telemetry better (the closer, ties: fed).
std::vector<uint8_t> choosePending(const LogStreams& s, const Alignment& a, Simulation& sim,
                                   const lab::LabLayout& layout, long spt,
                                   nlohmann::ordered_json& out) {
  const std::size_t nl = layout.links.size();
  std::vector<uint8_t> feed(nl, 1);
  const long last = std::min(sim.totalSteps(), kPendingTrialTicks * spt);
  Runner fed(s, a, sim, layout.vicon_objects, layout.links, feed);
  bool any = false;
  for (std::size_t l = 0; l < nl; ++l) any = any || fed.pending(l) > 0;
  out = nlohmann::ordered_json::array();
  if (!any) return feed;
  fed.run(last);
  sim.reset();
  Runner lost(s, a, sim, layout.vicon_objects, layout.links, std::vector<uint8_t>(nl, 0));
  lost.run(last);
  sim.reset();
  for (std::size_t l = 0; l < nl; ++l) {
    if (fed.pending(l) == 0) continue;
    feed[l] = fed.jointCost(l) <= lost.jointCost(l) ? 1 : 0;
    out.push_back({{"link", layout.links[l]},
                   {"commands", fed.pending(l)},
                   {"reached", feed[l] == 1},
                   {"cost_reached_rad2", fed.jointCost(l)},
                   {"cost_lost_rad2", lost.jointCost(l)}});
  }
  return feed;
}

}  // namespace

ReplayResult runReplay(const ReplayOptions& opt) {
  const lab::LabLog log = lab::readLabLog(opt.log_dir);
  ReplayedTestbed tb;
  const std::unique_ptr<Simulation> model = openModel(opt, log, tb);
  const LogStreams s = decodeStreams(log, opt.log_dir);
  const Scenario& sc = model->scenario();
  const double fw_period = 1.0 / sc.testbed.links.front().servo.firmware_rate_hz;
  const Alignment a = align(s, fw_period, sc.timestep);
  const long spt = std::lround(fw_period / sc.timestep);
  nlohmann::ordered_json initial;
  const std::unique_ptr<Simulation> sim =
      openAtInitialState(*model, s, a, lastStep(a, spt), initial);
  const auto& layout = log.manifest.layout;
  const std::vector<uint8_t> feed =
      choosePending(s, a, *sim, layout, spt, initial["pending_commands"]);
  Runner run(s, a, *sim, layout.vicon_objects, layout.links, feed);
  run.run(sim->totalSteps());
  ReplayResult r = std::move(run.result());
  r.objects = layout.vicon_objects;
  r.links = layout.links;
  nlohmann::ordered_json& j = r.summary;
  j["log"] = opt.log_dir.string();
  j["log_source"] = log.manifest.source;
  j["log_testbed"] = layout.testbed;
  j["log_testbed_hash"] = layout.testbed_hash;
  j["scenario"] = opt.scenario.string();
  j["testbed"] = tb.file;
  j["testbed_hash"] = tb.hash;
  j["timestep_s"] = sc.timestep;
  j["steps"] = sim->totalSteps();
  j["replayed_s"] = r.simulated_s;
  j["clocks"] = a.json;
  const ViconLag& lag = run.viconLag();
  // Vicon's latency beyond the links': its frames are compared -shift steps before arrival says.
  j["clocks"]["vicon"]["latency_vs_links_s"] = -lag.shift * a.dt;
  j["clocks"]["vicon"]["latency_vs_links_host_ms"] = -lag.shift * a.dt * a.ns_per_s * 1e-6;
  j["clocks"]["vicon"]["latency_determined"] = lag.determined;
  j["clocks"]["vicon"]["latency_at_search_edge"] = lag.at_edge;
  j["clocks"]["vicon"]["rate_hz_from_motion"] =
      j["clocks"]["vicon"]["rate_hz"].get<double>() / (1.0 + lag.drift);
  j["clocks"]["vicon"]["lag_cost_m2"] = {{"best", lag.cost_best},
                                         {"unshifted", lag.cost_unshifted}};
  j["initial"] = initial;
  j["commands"] = {{"fed", run.commandsFed()},
                   {"taken", run.commandsTaken()},
                   {"refused", run.commandsRefused()},
                   {"after_end", run.commandsAfterEnd()},
                   {"before_t0", run.commandsBeforeOrigin()},
                   {"skipped_before_t0", run.commandsSkipped()},
                   {"out_of_range", run.commandsOutOfRange()}};
  j["dropped"] = {{"command_bad", s.command_bad},
                  {"telemetry_bad", s.telemetry_bad},
                  {"vicon_malformed", s.vicon_malformed},
                  {"vicon_frame_again", s.vicon_frame_again},
                  {"duplicates", s.duplicates}};
  j["clocks"]["vicon"]["renumbered"] = s.vicon_renumbered;
  j["segments"] = run.segments().json(r.simulated_s);
  j["residuals"] = run.stats().json();
  j["provenance"] = provenanceJson();
  return r;
}

}  // namespace fssim::replay
