#pragma once
// A lab log of a float of the twin, written by the C++ side: a Simulation of a testbed stepped
// as `fssim twin` steps it (twin_step.cpp: commands, updateDevices, telemetry, Vicon,
// integrate), its datagrams encoded by the twin's codecs and stamped on a host clock that runs
// at 1/speed of simulated time with a seeded latency and jitter per stream (the kernel receive
// timestamps of a recording). The truth of the float is the simulation's, so a replay of the
// same model must give residuals at round-off.

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "fssim/devices/telemetry.hpp"
#include "fssim/lab/lab_log.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "support/paths.hpp"

namespace fssim::test {

struct TwinLogSpec {
  std::string testbed = "models/fss_marsman_nominal.yaml";
  double duration = 3.0;          ///< simulated [s]
  double speed = 1.0;             ///< simulated s per host s (the twin's --speed)
  double latency_s = 2e-4;        ///< telemetry transit [host s]
  double vicon_latency_s = 2e-4;  ///< Vicon transit [host s]
  double vicon_latency_growth = 0.0;  ///< plus this x host time since t = 0 [host s per s]
  double jitter_s = 1e-4;         ///< plus uniform [0, jitter) [host s]
  double vicon_rate_hz = 100.0;
  uint64_t seed = 1;
  int64_t w0_ns = int64_t{1'700'000'000} * 1'000'000'000;  ///< host time of t = 0
  /// Link l's command at ground tick t [rad/s]; NaN: none sent.
  std::function<double(int, double)> command = [](int l, double t) {
    return l == 1 && t < 1.5 ? 0.3 * std::sin(3.0 * t) : l == 3 && t < 1.0 ? -0.2 : NAN;
  };
};

inline twin::Endpoint endpoint(const std::string& a, int port) {
  return {*twin::Ipv4::parse(a), port};
}
/// Link l's own endpoint, as the twin gives it (TWIN.md: 127.0.1.1 + l, port 4097).
inline twin::Endpoint linkEndpoint(int l) {
  return endpoint("127.0.1." + std::to_string(1 + l), 4097);
}

/// The log of a float of `spec` (records in host-time order).
inline lab::LabLog makeTwinLog(const TwinLogSpec& spec) {
  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const std::string path = (sourceDir() / spec.testbed).string();
  Simulation sim(loadTestbed(path), TestbedOptions{});
  twin::ViconObjects vicon(sim);
  lab::LabLog log;
  log.manifest.layout = lab::layoutOf(path);
  log.manifest.source = "test";
  const auto host = [&](double t, double lat) {
    const double h = t / spec.speed + lat + spec.jitter_s * u(rng);
    return spec.w0_ns + static_cast<int64_t>(std::llround(h * 1e9));
  };
  const double dt = sim.timestep();
  const long steps = std::lround(spec.duration / dt), spt = sim.scenario().steps_per_tick;
  long frame = 0;
  std::vector<uint8_t> buf(twin::kViconMaxDatagram);
  for (long k = 0; k <= steps; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (int l = 0; k % spt == 0 && k < steps && l < sim.numLinks(); ++l) {
      const double v = spec.command(l, t);
      if (std::isnan(v)) continue;
      // Sent between the ticks, as a ground station does: half a period before this one.
      const double t_sent = t - 0.5 * static_cast<double>(spt) * dt;
      sim.sendVelocityCommand(l, static_cast<double>(static_cast<float>(v)));
      const auto b = devices::encodeCommand(static_cast<float>(v));
      log.records.push_back({host(t_sent, 0.0),
                             lab::Stream::Command,
                             l,
                             endpoint("127.0.0.1", 40000),
                             linkEndpoint(l),
                             {b.begin(), b.end()}});
    }
    sim.updateDevices();
    for (const ReceivedTelemetry& rx : sim.receivedTelemetry()) {
      const auto b =
          devices::encodeTelemetry(rx.value.position, rx.value.velocity, rx.value.torque);
      log.records.push_back({host(rx.t_received, spec.latency_s),
                             lab::Stream::Telemetry,
                             rx.link,
                             linkEndpoint(rx.link),
                             endpoint("127.0.0.1", 25010 + 10 * rx.link),
                             {b.begin(), b.end()}});
    }
    if (t + 1e-9 >= static_cast<double>(frame) / spec.vicon_rate_hz) {
      vicon.capture(sim);
      const int n = twin::encodeViconDatagram(static_cast<uint32_t>(frame), vicon.objects(), buf);
      const double lat = spec.vicon_latency_s + spec.vicon_latency_growth * t / spec.speed;
      log.records.push_back({host(t, lat),
                             lab::Stream::Vicon,
                             -1,
                             endpoint("127.0.1.1", 50000),
                             endpoint("127.0.0.1", 51001),
                             {buf.begin(), buf.begin() + n}});
      ++frame;
    }
    if (k < steps) sim.integrate();
  }
  std::stable_sort(log.records.begin(), log.records.end(),
                   [](const lab::Record& a, const lab::Record& b) { return a.t_ns < b.t_ns; });
  return log;
}

}  // namespace fssim::test
