// `fssim groundstation SCENARIO --twin ADDR [...]`: the reference ground-station client
// (docs/TWIN.md): replays the scenario's command plan over UDP to a running `fssim twin`, checks
// the telemetry's checksums, decodes the motion capture, records what arrives and reports loss
// and timing. In lockstep it drives the twin's ticks.
#include <fmt/format.h>

#include <cerrno>
#include <cstdio>

#include "cli/command.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/twin/ground_client.hpp"

namespace fssim::cli {
namespace {

using twin::Ipv4;

struct GroundArgs {
  std::string scenario, twin, listen, out_dir, control_token;
  bool same_host = false, lockstep = false, repeat = false, stop_twin = false, no_vicon = false;
  double speed = 1.0, duration = 0.0, timeout = 5.0;
  int control_port = 0, vicon_port = 0;
  std::map<std::string, const CLI::Option*> opts;
  bool given(const std::string& f) const { return opts.at(f)->count() > 0; }
};

Ipv4 address(const std::string& s, const std::string& flag) {
  const auto a = Ipv4::parse(s);
  if (!a) throw InputError("command line", 0, flag, fmt::format("'{}' is not an IPv4 address", s));
  return *a;
}

int runGround(const GroundArgs& a) {
  const Scenario s = loadScenario(a.scenario);
  const twin::TwinConfig* section = twin::twinConfigOf(s);
  twin::GroundClientOptions o =
      twin::GroundClientOptions::from(section ? *section : twin::TwinConfig{});
  if (a.given("--twin")) o.twin = address(a.twin, "--twin");
  if (a.same_host) o.same_host = true;
  if (a.given("--listen")) o.listen = address(a.listen, "--listen");
  if (a.lockstep) o.lockstep = true;
  if (a.given("--speed")) o.speed = a.speed;
  if (a.given("--control-port")) o.control_port = a.control_port;
  if (a.given("--vicon-port")) o.vicon_port = a.vicon_port;
  if (a.no_vicon) o.vicon = false;
  if (a.given("--control-token")) o.control_token = a.control_token;
  if (const std::string why = twin::controlTokenProblem(o.control_token); !why.empty())
    throw InputError("command line", 0, "--control-token", why);
  o.duration = a.duration;
  o.repeat = a.repeat;
  o.stop_twin = a.stop_twin;
  o.reply_timeout = a.timeout;
  if (o.duration > s.duration + 1e-9 && !o.repeat)
    throw InputError("command line", 0, "--duration",
                     fmt::format("{} s is longer than the scenario's plan ({} s): add --repeat",
                                 o.duration, s.duration));
  const std::filesystem::path out =
      a.out_dir.empty() ? s.outputs.dir / "groundstation" : std::filesystem::path(a.out_dir);
  std::unique_ptr<twin::GroundClient> gc;
  try {
    gc = std::make_unique<twin::GroundClient>(s, o);
  } catch (const twin::SocketError& e) {
    if (e.code() != EADDRINUSE && e.code() != EADDRNOTAVAIL && e.code() != EACCES) throw;
    throw InputError("command line", 0, "--listen",
                     std::string(e.what()) + (e.code() == EADDRINUSE
                                                  ? " (another ground station running?)"
                                                  : " (not an address this machine can listen on)"));
  }
  {
    const twin::StopSignals signals(gc->stopEvent());
    gc->run();
  }
  const auto files = gc->write(out);
  std::fputs(gc->summary().c_str(), stdout);
  std::printf("  wrote %zu files to %s\n", files.size(), out.string().c_str());
  return kOk;
}

std::function<int()> setupGround(CLI::App& app) {
  auto a = std::make_shared<GroundArgs>();
  auto& o = a->opts;
  app.add_option("scenario", a->scenario, "scenario whose command plan is replayed")->required();
  o["--twin"] = app.add_option("--twin", a->twin,
                               "the twin's address: link 1's (and its control port's); link k "
                               "on the k-th next (default: the scenario's twin: section, else "
                               "127.0.1.1)");
  app.add_flag(
      "--same-host", a->same_host,
      "every link on the --twin address, link k on port 4097 + k (a twin run with --bind)");
  o["--listen"] = app.add_option("--listen", a->listen,
                                 "address receiving telemetry (ports 25010, 25020, ...) and motion "
                                 "capture (default 127.0.0.1)");
  app.add_flag("--lockstep", a->lockstep, "drive a twin run with --lockstep, tick by tick");
  o["--speed"] = app.add_option("--speed", a->speed, "real time: K times the ground-station rate")
                     ->check(positiveNumber());
  app.add_option("--duration", a->duration, "plan time to replay [s] (default: the scenario's)")
      ->check(positiveNumber());
  app.add_flag("--repeat", a->repeat, "replay the plan from its start every scenario duration");
  app.add_flag("--stop-twin", a->stop_twin, "real time: stop the twin at the end");
  o["--control-port"] =
      app.add_option("--control-port", a->control_port, "the twin's control port (default 4096)")
          ->check(CLI::Range(1, 65535));
  o["--vicon-port"] = app.add_option("--vicon-port", a->vicon_port,
                                     "motion-capture port to listen on (default 51001)")
                          ->check(CLI::Range(1, 65535));
  app.add_flag("--no-vicon", a->no_vicon, "do not listen for motion capture");
  o["--control-token"] =
      app.add_option("--control-token", a->control_token,
                     "the twin's control token (default: the scenario's twin.control_token)");
  app.add_option("--timeout", a->timeout, "seconds to wait for the twin's replies")
      ->check(positiveNumber());
  app.add_option("-o,--output", a->out_dir,
                 "folder for what was received (default: <scenario outputs>/groundstation)");
  return [a] { return runGround(*a); };
}

const Registrar reg({"groundstation",
                     "reference ground station: replay a scenario's plan to a running twin", 91,
                     setupGround});

}  // namespace
}  // namespace fssim::cli
