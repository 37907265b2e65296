// `fssim twin SCENARIO_OR_TESTBED [...]`: the live digital twin (docs/TWIN.md). Each link a UDP
// host on its own loopback address, telemetry to the ground station's ports, the Vicon Tracker
// UDP Object Stream, emulated network faults; paced to the wall clock or in lockstep. Stops at
// the end, on SIGINT/SIGTERM/SIGHUP or a `stop` on the control port; its recording is streamed
// into -o as it runs and completed at the stop.
#include <fmt/format.h>

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "cli/command.hpp"
#include "fssim/model/testbed_loader.hpp"
#include "fssim/sections/builtin_sections.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/twin/twin.hpp"
#include "fssim/util/progress.hpp"
#include "fssim/view/live_server.hpp"

namespace fssim::cli {
namespace {

using twin::Ipv4;
using twin::TwinConfig;

struct TwinArgs {
  std::string input;
  double speed = 1.0;
  bool lockstep = false, no_plan = false, no_vicon = false;
  std::string bind, links_base, ground, control_token;
  int vicon_port = 0, control_port = 0, state_every = 0, rt_priority = 0, view_port = 0;
  std::string view_address = "127.0.0.1";
  double vicon_rate = 0.0, duration = 0.0;
  uint64_t seed = 0;
  std::string out_dir;
  std::vector<std::string> faults;
  std::map<std::string, const CLI::Option*> opts;

  bool given(const std::string& flag) const { return opts.at(flag)->count() > 0; }
};

Ipv4 address(const std::string& s, const std::string& flag) {
  const auto a = Ipv4::parse(s);
  if (!a) throw InputError("command line", 0, flag, fmt::format("'{}' is not an IPv4 address", s));
  return *a;
}

// The scenario's `twin:` settings (or the defaults), then the flags given.
TwinConfig configure(const TwinArgs& a, const TwinConfig& base, const Testbed& tb) {
  TwinConfig c = base;
  if (a.given("--speed")) c.speed = a.speed;
  if (a.lockstep) c.lockstep = true;
  if (a.no_plan) c.plan = false;
  if (a.given("--bind")) c.bind = address(a.bind, "--bind");
  if (a.given("--links-base")) c.links_base = address(a.links_base, "--links-base");
  if (a.given("--ground")) c.ground = address(a.ground, "--ground");
  if (a.given("--vicon-port")) c.vicon.port = a.vicon_port;
  if (a.given("--vicon-rate")) c.vicon.rate_hz = a.vicon_rate;
  if (a.no_vicon) c.vicon.enabled = false;
  if (a.given("--control-port")) c.control_port = a.control_port;
  if (a.given("--control-token")) c.control_token = a.control_token;
  if (a.given("--duration")) c.duration = a.duration;
  for (const std::string& f : a.faults) twin::applyFaultFlag(f, tb, c.faults);
  if (const auto bad = twin::checkTwinConfig(c, tb.numJoints()))
    throw InputError("command line", 0, bad->key, bad->message);
  return c;
}

// Which flag moves a socket that could not be bound, by the role it was bound for.
std::string flagFor(const std::string& role) {
  if (role == twin::kControlSocketRole) return "--control-port";
  if (role == twin::kViconSocketRole) return "--bind";
  return "--links-base";
}

void printEndpoints(const twin::Twin& t, const TwinConfig& c, const Testbed& tb) {
  std::string s = "fssim twin: links";
  for (int k = 0; k < tb.numJoints(); ++k)
    s += fmt::format(" {} {}", tb.links[static_cast<std::size_t>(k)].name, t.linkEndpoint(k).str());
  s += fmt::format("; telemetry to {}:{}+{}k; control {}; motion capture {}; {}\n", c.ground.str(),
                   c.telemetry_port, TwinConfig::kTelemetryPortStep, t.controlEndpoint().str(),
                   c.vicon.enabled ? fmt::format("to {}:{} at {} Hz", c.viconAddress().str(),
                                                 c.vicon.port, c.vicon.rate_hz)
                                   : std::string("off"),
                   c.lockstep ? "lockstep" : fmt::format("real time x{}", c.speed));
  std::fputs(s.c_str(), stdout);
  std::fflush(stdout);
}

// `--view PORT`: the viewer's live feed (docs/VIEWER.md, "Live"): every recorded state row (the
// recorder's columns: thrust_<name> too, the page's plumes), every datagram the emulated ground
// station accepted and the 85 deg rule's events go to the browsers as they happen. The
// publishing never blocks or allocates on the twin's thread (a full queue drops and counts).
std::unique_ptr<view::LiveServer> attachLiveView(const TwinArgs& a, twin::Twin& t,
                                                 const Simulation& sim, bool is_scenario) {
  view::LiveOptions lo;
  lo.address = a.view_address;
  lo.port = a.view_port;
  lo.summary = nlohmann::json{{"mode", "live twin"}, {"input", a.input}};
  if (is_scenario) lo.summary["scenario"] = sim.scenario().name;
  auto live = std::make_unique<view::LiveServer>(sim.modelPtr(), t.recorder().columns(), lo);
  const std::string warn = view::exposureWarning(lo.address, "fssim twin", "--view-address");
  if (!warn.empty()) std::fprintf(stderr, "%s\n", warn.c_str());
  view::LiveServer* feed = live.get();
  t.setRowHook([feed](std::span<const double> row) { feed->publishRow(row); });
  t.setStepObserver([feed](const Simulation& s) {
    feed->publishTelemetry(s.receivedTelemetry());
    feed->publishRuleEvents(s.commandEvents());  // the 85 deg rule's: the page marks them
  });
  return live;
}

// The recording's folder, checked before the first tick: created (as the write would) and a
// probe file made and removed there, so an unwritable -o is refused up front (exit 2) and not
// after the whole run.
void checkWritable(const std::filesystem::path& out) {
  checkOutputFolder(out, "-o");
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) flagError("-o", fmt::format("cannot create '{}': {}", out.string(), ec.message()));
  const std::filesystem::path probe = out / fmt::format(".fssim-twin-probe.{}", ::getpid());
  FILE* f = std::fopen(probe.c_str(), "wb");
  if (f == nullptr)
    flagError("-o", fmt::format("cannot write into '{}': {}", out.string(), std::strerror(errno)));
  std::fclose(f);
  std::filesystem::remove(probe, ec);
}

int runTwin(const TwinArgs& a) {
  const YAML::Node doc = loadYamlFile(a.input);
  const bool is_scenario = doc.IsMap() && doc["testbed"];
  std::unique_ptr<Simulation> sim;
  twin::TwinOptions opt;
  std::filesystem::path out = a.out_dir;
  if (is_scenario) {
    auto s = std::make_shared<const Scenario>(parseScenario(doc, a.input));
    const TwinConfig* section = twin::twinConfigOf(*s);
    opt.config = configure(a, section ? *section : TwinConfig{}, s->testbed);
    if (a.given("--seed"))
      throw InputError("command line", 0, "--seed", "the scenario sets its seed ('seed:')");
    OpenOptions oo;
    oo.run_plan = opt.config.plan;
    sim = std::make_unique<Simulation>(s, oo);
    if (out.empty()) out = s->outputs.dir / "twin";
  } else {
    const Testbed tb = parseTestbed(doc, a.input);
    opt.config = configure(a, TwinConfig{}, tb);
    TestbedOptions to;
    to.seed = a.seed;
    sim = std::make_unique<Simulation>(tb, to);
    opt.state_every = 10;  // 100 Hz rows at the default 1 ms step: a long run stays small
    if (out.empty()) out = std::filesystem::path("out") / ("twin_" + tb.name);
  }
  if (a.state_every > 0) opt.state_every = a.state_every;
  opt.rt_priority = a.rt_priority;
  opt.status_line = stderrIsTerminal();
  opt.record_dir = out;  // streamed as the run goes (docs/TWIN.md, "The recording")
  // The live server outlives the twin whose hooks point at it.
  std::unique_ptr<view::LiveServer> live;
  std::unique_ptr<twin::Twin> t;
  try {
    t = std::make_unique<twin::Twin>(*sim, opt);
  } catch (const twin::SocketError& e) {
    // The configuration's address or port: in use, not this machine's, or privileged.
    if (e.code() == EADDRINUSE)
      throw InputError("command line", 0, flagFor(e.role()),
                       std::string(e.what()) + " (another twin or ground station running?)");
    if (e.code() == EADDRNOTAVAIL || e.code() == EACCES)
      throw InputError("command line", 0, flagFor(e.role()),
                       std::string(e.what()) + (e.code() == EADDRNOTAVAIL
                                                    ? " (not an address of this machine)"
                                                    : " (a port below 1024 needs privileges)"));
    throw;
  }
  checkWritable(out);
  if (a.given("--view")) live = attachLiveView(a, *t, *sim, is_scenario);
  printEndpoints(*t, opt.config, sim->model().testbed());
  if (live) {
    std::printf("fssim twin: live view on %s\n", live->url().c_str());
    std::fflush(stdout);
  }
  // The handlers stay through the final write: a second Ctrl-C (or SIGTERM, SIGHUP) then
  // does nothing, and no temporary file is left behind.
  const twin::StopSignals signals(t->stopEvent());
  t->run();
  if (live) live->stop();  // the browsers get the last rows and `end`
  const auto files = t->write(out);
  std::fputs(t->summary().c_str(), stdout);
  std::printf("  wrote %zu files to %s\n", files.size(), out.string().c_str());
  // A stop on error, or a write error (the final write's included): exit 1, marker kept.
  const std::string& why = t->error().empty() ? t->recordingError() : t->error();
  if (!why.empty()) {
    std::fprintf(stderr, "fssim twin: error: %s (recording kept, marked incomplete)\n",
                 why.c_str());
    return kFailure;
  }
  return kOk;
}

std::function<int()> setupTwin(CLI::App& app) {
  auto a = std::make_shared<TwinArgs>();
  auto& o = a->opts;
  app.add_option("input", a->input, "scenario (scenarios/*.yaml) or testbed (models/*.yaml)")
      ->required();
  o["--speed"] = app.add_option("--speed", a->speed, "K times real time (default 1)")
                     ->check(positiveNumber());
  app.add_flag("--lockstep", a->lockstep,
               "one ground-station tick per 'tick' datagram on the control port (docs/TWIN.md)");
  app.add_flag("--no-plan", a->no_plan, "a scenario's own command plan does not run");
  o["--bind"] = app.add_option("--bind", a->bind,
                               "one address for every link (link k on port 4097 + k), e.g. the "
                               "lab network's");
  o["--links-base"] = app.add_option("--links-base", a->links_base,
                                     "address of link 1; link k on the k-th next (default "
                                     "127.0.1.1), port 4097");
  o["--ground"] = app.add_option("--ground", a->ground,
                                 "ground station address: telemetry to its ports 25010, 25020, ... "
                                 "(default 127.0.0.1)");
  o["--vicon-port"] = app.add_option("--vicon-port", a->vicon_port,
                                     "motion-capture destination port (default 51001)")
                          ->check(CLI::Range(1, 65535));
  o["--vicon-rate"] = app.add_option("--vicon-rate", a->vicon_rate,
                                     "motion-capture frames per simulated second (default 100)")
                          ->check(positiveNumber());
  app.add_flag("--no-vicon", a->no_vicon, "no motion-capture stream");
  o["--control-port"] = app.add_option("--control-port", a->control_port,
                                       "control port (lockstep ticks, hello, stop; default 4096)")
                            ->check(CLI::Range(1, 65535));
  o["--control-token"] = app.add_option(
      "--control-token", a->control_token,
      "control requests must carry this token (docs/TWIN.md, \"Threat model\"; the command "
      "line is visible to other users: prefer twin.control_token in a private file)");
  o["--duration"] = app.add_option("--duration", a->duration,
                                   "stop after this much simulated time [s] (default: the "
                                   "scenario's; a testbed: until stopped)")
                        ->check(positiveNumber());
  o["--seed"] = app.add_option("--seed", a->seed, "device seed when opened from a testbed");
  app.add_option("--state-every", a->state_every,
                 "one state row every N steps (default: the scenario's; a testbed: 10)")
      ->check(positiveNumber());
  app.add_option("--fault", a->faults,
                 "emulated network fault KEY=VALUE (repeatable): commands.|telemetry.loss, "
                 "duplicate, reorder, delay, jitter; telemetry.swap, telemetry.swap_kind="
                 "rotate|exchange; silent=LINK:FROM[:TO]; seed=N");
  app.add_option("--rt-priority", a->rt_priority,
                 "run under SCHED_FIFO at this priority (1..99; needs CAP_SYS_NICE): on time on "
                 "a loaded machine")
      ->check(CLI::Range(1, 99));
  o["--view"] = app.add_option("--view", a->view_port,
                               "serve the live viewer on this port (0: one the system picks; "
                               "the address is printed)")
                    ->check(CLI::Range(0, 65535));
  app.add_option("--view-address", a->view_address,
                 "address the live viewer binds (default 127.0.0.1; any other is reachable "
                 "from the network: a warning says so)");
  app.add_option("-o,--output", a->out_dir,
                 "recording folder (default: <scenario outputs>/twin, or out/twin_<testbed>)");
  return [a] { return runTwin(*a); };
}

const Registrar reg({"twin", "the live digital twin: links, telemetry and motion capture over UDP",
                     90, setupTwin});

}  // namespace
}  // namespace fssim::cli
