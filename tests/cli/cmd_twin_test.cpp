// `fssim twin` and `fssim groundstation`: a port in use and bad flags exit 2 naming them and
// write nothing; SIGINT and SIGTERM stop a twin cleanly with its recording written; the two
// commands in lockstep reproduce `fssim run` byte for byte.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cli/twin_process.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"
#include "view/event_reader.hpp"

namespace fssim {
namespace {

using test::Background;
using test::twinArgs;
using test::waitForTwin;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

TEST(FssimTwin, APortInUseExitsWithTwoNamingItAndWritesNothing) {
  test::TempDir dir("cli_twin_port");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  const twin::UdpSocket squatter = twin::UdpSocket::bound({b.links_base, 4097}, "squatter");
  const test::CliResult r = test::runFssim(
      "twin models/fss_marsman_nominal.yaml --lockstep --links-base " + b.links_base.str() +
      " --ground " + b.ground.str() + " -o '" + (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--links-base': UDP port 4097 on " + b.links_base.str() +
                                  " (link A commands) is already in use"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// An address that is not this machine's (a new user typed the lab's 10.0.0.1 on a laptop):
// exit 1 from the bind. A configuration error: exit 2 naming the flag, nothing written. The
// address is TEST-NET-1 (RFC 5737), never a local one; no datagram is sent.
TEST(FssimTwin, AnAddressNotOfThisMachineExitsWithTwoNamingTheFlag) {
  test::TempDir dir("cli_twin_addr");
  const test::CliResult r =
      test::runFssim("twin models/fss_marsman_nominal.yaml --lockstep --links-base 192.0.2.1 -o '" +
                     (dir / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--links-base': cannot bind UDP 192.0.2.1:4097"));
  EXPECT_THAT(r.output, HasSubstr("not an address of this machine"));
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Issue 26 item 3: an unwritable -o was found only at the end, after the whole run (a lockstep
// twin nobody drives would wait for good). It is refused before the first tick: exit 2, named.
TEST(FssimTwin, AnUnwritableOutputFolderIsRefusedBeforeTheFirstTick) {
  test::TempDir dir("cli_twin_unwritable");
  test::writeText(dir / "file", "x");
  for (const fs::path& out : {fs::path("/proc/fssim_twin_unwritable/out"), dir / "file" / "out"}) {
    const test::LoopbackBlock b = test::LoopbackBlock::random();
    Background twin(twinArgs("models/fss_marsman_nominal.yaml", b, out, {"--lockstep"}),
                    dir / "twin.log");
    EXPECT_EQ(twin.wait(20.0), 2) << out << "\n" << test::readText(dir / "twin.log");
    const std::string log = test::readText(dir / "twin.log");
    EXPECT_THAT(log, HasSubstr("error: -o: ")) << out;
    EXPECT_THAT(log, HasSubstr(out.string()));
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(FssimTwin, BadFlagsExitWithTwo) {
  test::TempDir dir("cli_twin_flags");
  for (const std::string flags :
       {"--fault telemetry.loss=2", "--fault silent=Z:1", "--ground 1.2.3", "--speed 0"}) {
    const test::CliResult r = test::runFssim("twin models/fss_marsman_nominal.yaml " + flags +
                                             " -o '" + (dir / "out").string() + "'");
    EXPECT_EQ(r.exit_code, 2) << flags << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  const test::CliResult g =
      test::runFssim("groundstation scenarios/default.yaml --duration 30 --lockstep");
  EXPECT_EQ(g.exit_code, 2) << g.output;
  EXPECT_THAT(g.output, HasSubstr("add --repeat"));
}

// Issue 26 item 3: SIGHUP (the terminal closed) killed the twin and its recording with it; it
// stops cleanly like Ctrl-C, and the complete recording has no INCOMPLETE marker.
TEST(FssimTwin, SigintSigtermAndSighupStopCleanlyAndWriteTheRecordingAtomically) {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    test::TempDir dir("cli_twin_signal");
    const test::LoopbackBlock b = test::LoopbackBlock::random();
    const twin::UdpSocket client = twin::UdpSocket::bound({b.ground, 0}, "test client");
    Background twin(twinArgs("models/fss_marsman_nominal.yaml", b, dir / "out", {"--lockstep"}),
                    dir / "log.txt");
    ASSERT_TRUE(waitForTwin(b, client)) << test::readText(dir / "log.txt");
    for (int n = 0; n < 3; ++n)
      EXPECT_THAT(test::request(client, {b.links_base, 4096}, fmt::format("tick {} 0", n)),
                  HasSubstr("done"));
    twin.signal(sig);
    EXPECT_EQ(twin.wait(20.0), 0) << test::readText(dir / "log.txt");
    for (const char* f :
         {"state.csv", "telemetry.csv", "commands.csv", "summary.json", "twin.json"})
      EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
    for (const auto& e : fs::directory_iterator(dir / "out"))
      EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_FALSE(fs::exists(dir / "out" / "INCOMPLETE")) << sig;
    // Three ticks then the final sample: rows every 10 steps, 0 .. 0.3 s.
    const std::string state = test::readText(dir / "out" / "state.csv");
    EXPECT_EQ(std::count(state.begin(), state.end(), '\n'), 1 + 31);
    EXPECT_THAT(state, HasSubstr("\n0.3,"));
  }
}

TEST(FssimTwin, GroundStationAndTwinInLockstepReproduceFssimRun) {
  test::TempDir dir("cli_twin_lockstep");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  Background twin(twinArgs("scenarios/default.yaml", b, dir / "twin", {"--lockstep", "--no-plan"}),
                  dir / "twin.log");
  const test::CliResult g = test::runFssim(
      "groundstation scenarios/default.yaml --lockstep --twin " + b.links_base.str() +
      " --listen " + b.ground.str() + " -o '" + (dir / "gs").string() + "'");
  EXPECT_EQ(g.exit_code, 0) << g.output;
  EXPECT_THAT(g.output, HasSubstr("804 telemetry datagrams received of 804 sent (0 lost)"));
  ASSERT_EQ(twin.wait(30.0), 0) << test::readText(dir / "twin.log");
  const test::CliResult r =
      test::runFssim("run scenarios/default.yaml --no-render -o '" + (dir / "run").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"state.csv", "telemetry.csv"})
    EXPECT_TRUE(test::readText(dir / "twin" / f) == test::readText(dir / "run" / f)) << f;
  EXPECT_TRUE(fs::exists(dir / "gs" / "received_telemetry.csv"));
}

// `--view 0`: the live viewer on a port the system picks, printed; the page is served and the
// feed carries the rows of the ticks the twin stepped, then `end` when it stops.
TEST(FssimTwin, LiveViewServesThePageAndFeedsTheTicks) {
  test::TempDir dir("cli_twin_view");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  const twin::UdpSocket client = twin::UdpSocket::bound({b.ground, 0}, "test client");
  Background twin(
      twinArgs("models/fss_marsman_nominal.yaml", b, dir / "out", {"--lockstep", "--view", "0"}),
      dir / "log.txt");
  ASSERT_TRUE(waitForTwin(b, client)) << test::readText(dir / "log.txt");
  std::smatch m;
  const std::string log = test::readText(dir / "log.txt");
  ASSERT_TRUE(std::regex_search(log, m, std::regex("live view on http://127\\.0\\.0\\.1:(\\d+)/")))
      << log;
  const int port = std::stoi(m[1]);
  httplib::Client http("127.0.0.1", port);
  http.set_connection_timeout(2, 0);
  const auto page = http.Get("/");
  ASSERT_TRUE(page) << "no answer on port " << port;
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("three"));
  {
    test::EventReader feed(port);
    // A socket of its own: the hellos of waitForTwin may still have answers queued on `client`.
    const twin::UdpSocket ticker = twin::UdpSocket::bound({b.ground, 0}, "test ticker");
    // Tick 0 records the first row; the feed is connected once its reset (or a chunk) arrived.
    EXPECT_THAT(test::request(ticker, {b.links_base, 4096}, "tick 0 0"), HasSubstr("done"));
    for (int i = 0; i < 1000 && feed.count() == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GT(feed.count(), 0u) << "no event from the live feed within 10 s";
    for (int n = 1; n < 5; ++n)
      EXPECT_THAT(test::request(ticker, {b.links_base, 4096}, fmt::format("tick {} 0", n)),
                  HasSubstr("done"));
    twin.signal(SIGINT);
    EXPECT_EQ(twin.wait(20.0), 0) << test::readText(dir / "log.txt");
    ASSERT_TRUE(feed.waitDone(20.0));
    const auto events = feed.events();
    ASSERT_FALSE(events.empty());
    EXPECT_EQ(events.back().name, "end");
    // Rows every 10 steps over five 100-ms ticks, then the final sample: t = 0 .. 0.5 s.
    const test::FeedFrames f = test::assembleFrames(events);
    ASSERT_FALSE(f.t.empty());
    EXPECT_DOUBLE_EQ(f.t.front(), 0.0);
    EXPECT_NEAR(f.t.back(), 0.5, 1e-9);
  }
}

}  // namespace
}  // namespace fssim
