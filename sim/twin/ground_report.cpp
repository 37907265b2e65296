// The reference ground station's figures and files (ground_client.hpp).
#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fssim/twin/ground_client.hpp"
#include "fssim/util/atomic_file.hpp"
#include "twin/timing_json.hpp"

namespace fssim::twin {

namespace {

double secs(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

}  // namespace

GroundFigures GroundClient::figures() const {
  GroundFigures f;
  f.lockstep = o_.lockstep;
  f.ticks = ticks_;
  f.ticks_skipped = ticks_skipped_;
  f.commands_sent = static_cast<long>(sent_.size());
  f.twin_telemetry_sent = twin_tlm_;
  f.telemetry_received = static_cast<long>(rx_.size());
  f.vicon_datagrams = static_cast<long>(vicon_rx_.size());
  f.vicon_bad = vicon_bad_;
  f.wall_seconds = wall_seconds_;
  const int n = s_.testbed.numJoints();
  for (int k = 0; k < n; ++k) {
    LinkReception L;
    L.name = s_.testbed.links[static_cast<std::size_t>(k)].name;
    std::vector<double> period, jitter;
    bool have = false;
    Clock::time_point prev{};
    for (std::size_t i = 0; i < rx_.size(); ++i) {
      const TelemetryRow& r = rx_[i];
      if (r.link != k) continue;
      ++L.received;
      if (r.size != 16) ++L.bad_size;
      if (r.size == 16 && !r.ok) ++L.bad_checksum;
      if (have && !o_.lockstep) {
        const double d = secs(rx_at_[i] - prev);
        if (d > 1.5 * period_) {
          ++L.gaps;
        } else {
          period.push_back(d);
          jitter.push_back(std::fabs(d - period_));
        }
      }
      prev = rx_at_[i];
      have = true;
    }
    L.period = summarize(period);
    L.jitter = summarize(jitter);
    f.links.push_back(L);
  }
  // Motion capture: the period per frame between datagrams of increasing frame numbers.
  std::vector<double> per_frame;
  for (std::size_t i = 1; i < vicon_rx_.size(); ++i) {
    const uint32_t a = vicon_rx_[i - 1].frame, b = vicon_rx_[i].frame;
    if (b <= a) continue;
    f.vicon_frame_gaps += static_cast<long>(b - a - 1);
    per_frame.push_back(secs(vicon_at_[i] - vicon_at_[i - 1]) / static_cast<double>(b - a));
  }
  if (!o_.lockstep && !per_frame.empty()) {
    std::vector<double> sorted = per_frame;
    const double median = summarize(sorted).p50;
    std::vector<double> jit;
    for (double p : per_frame) jit.push_back(std::fabs(p - median));
    f.vicon_jitter = summarize(jit);
  }
  return f;
}

std::vector<std::filesystem::path> GroundClient::write(const std::filesystem::path& dir) const {
  std::vector<std::filesystem::path> files;
  const auto put = [&](const char* name, const std::string& text) {
    files.push_back(dir / name);
    writeFileAtomic(files.back(), text);
  };
  std::string t = "t,link,size,position,velocity,torque,checksum,ok\n";
  for (const TelemetryRow& r : rx_)
    fmt::format_to(std::back_inserter(t), "{},{},{},{},{},{},{},{}\n", r.t,
                   s_.testbed.links[static_cast<std::size_t>(r.link)].name, r.size,
                   r.fields.position, r.fields.velocity, r.fields.torque, r.fields.checksum,
                   r.ok ? 1 : 0);
  put("received_telemetry.csv", t);
  std::string c = "t,link,value\n";
  for (const SentCommand& s : sent_)
    fmt::format_to(std::back_inserter(c), "{},{},{}\n", s.t,
                   s_.testbed.links[static_cast<std::size_t>(s.link)].name, s.value);
  put("sent_commands.csv", c);
  std::string v = "t,frame,object,trans_x_mm,trans_y_mm,trans_z_mm,rot_x,rot_y,rot_z\n";
  for (std::size_t i = 0; i < vicon_rx_.size(); ++i)
    for (const ViconObject& o : vicon_rx_[i].objects)
      fmt::format_to(std::back_inserter(v), "{},{},{},{},{},{},{},{},{}\n", vicon_t_[i],
                     vicon_rx_[i].frame, o.nameView(), o.trans_mm[0], o.trans_mm[1], o.trans_mm[2],
                     o.rot_rad[0], o.rot_rad[1], o.rot_rad[2]);
  put("vicon.csv", v);

  const GroundFigures f = figures();
  using nlohmann::json;
  json links = json::array();
  for (const LinkReception& L : f.links)
    links.push_back({{"link", L.name},
                     {"received", L.received},
                     {"bad_size", L.bad_size},
                     {"bad_checksum", L.bad_checksum},
                     {"gaps", L.gaps},
                     {"period_ms", timingMs(L.period)},
                     {"jitter_ms", timingMs(L.jitter)}});
  json j;
  j["note"] = "timing figures are wall-clock measurements (kernel receive timestamps)";
  j["mode"] = f.lockstep ? "lockstep" : "real time";
  j["speed"] = o_.speed;
  j["ticks"] = f.ticks;
  j["ticks_skipped_late"] = f.ticks_skipped;
  j["commands_sent"] = f.commands_sent;
  j["telemetry_received"] = f.telemetry_received;
  if (f.lockstep) j["telemetry_sent_by_twin"] = f.twin_telemetry_sent;
  j["links"] = links;
  j["vicon"] = {{"datagrams", f.vicon_datagrams},
                {"bad", f.vicon_bad},
                {"frame_gaps", f.vicon_frame_gaps},
                {"jitter_ms", timingMs(f.vicon_jitter)}};
  j["wall_seconds"] = f.wall_seconds;
  put("groundstation.json", j.dump(2) + "\n");
  return files;
}

std::string GroundClient::summary() const {
  const GroundFigures f = figures();
  std::string s = fmt::format(
      "fssim groundstation: {} ticks, {} commands sent, {} telemetry datagrams received", f.ticks,
      f.commands_sent, f.telemetry_received);
  if (f.lockstep)
    s += fmt::format(" of {} sent ({} lost)", f.twin_telemetry_sent,
                     static_cast<long>(f.twin_telemetry_sent) - f.telemetry_received);
  else
    s += fmt::format("; {} ticks skipped (woken after the next was due)", f.ticks_skipped);
  s += "\n";
  for (const LinkReception& L : f.links) {
    s += fmt::format("  link {}: {} received, {} bad checksum, {} wrong size", L.name, L.received,
                     L.bad_checksum, L.bad_size);
    if (!f.lockstep)
      s += fmt::format("; period mean {:.3f} ms, jitter p99 {:.3f} ms, max {:.3f} ms; {} gaps",
                       1e3 * L.period.mean, 1e3 * L.jitter.p99, 1e3 * L.jitter.max, L.gaps);
    s += "\n";
  }
  s += fmt::format("  motion capture: {} datagrams, {} bad, {} frame gaps", f.vicon_datagrams,
                   f.vicon_bad, f.vicon_frame_gaps);
  if (!f.lockstep)
    s += fmt::format("; jitter p99 {:.3f} ms, max {:.3f} ms", 1e3 * f.vicon_jitter.p99,
                     1e3 * f.vicon_jitter.max);
  s += "\n";
  return s;
}

}  // namespace fssim::twin
