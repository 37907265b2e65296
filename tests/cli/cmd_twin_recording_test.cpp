// Issue 26 item 3 / issue 25 item 1: the live twin's recording reaches the disk as it goes.
// A twin killed with SIGKILL leaves whole rows of its run (the first rows of `fssim run`'s
// recording of the same scenario) beside an INCOMPLETE marker, and `fssim view` opens the
// folder; a second Ctrl-C at the stop leaves no temporary file and a complete recording; a write
// error while streaming stops the twin naming the file and the reason, the prefix kept.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <sstream>
#include <thread>

#include "cli/twin_process.hpp"
#include "fssim/util/csv.hpp"

namespace fssim {
namespace {

using test::Background;
using test::twinArgs;
using test::waitForTwin;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// `n` lockstep ticks with no commands; each must be answered.
void tick(const test::LoopbackBlock& b, const twin::UdpSocket& client, int from, int n) {
  for (int k = from; k < from + n; ++k)
    ASSERT_THAT(test::request(client, {b.links_base, 4096}, fmt::format("tick {} 0", k)),
                HasSubstr("done"));
}

// Waits until `file` holds `rows` whole lines ('\n'-terminated) after its header (the idle
// twin's periodic flush writes the files one after the other).
bool waitForRows(const fs::path& file, std::size_t rows) {
  for (int i = 0; i < 1000; ++i) {
    if (fs::exists(file)) {
      const std::string text = test::readText(file);
      if (static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) >= rows + 1)
        return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

// Fails on the main of issue 26: the recording stayed in memory, a killed twin left nothing.
TEST(FssimTwinRecording, AKilledTwinLeavesWholeRowsOfItsRunAndTheIncompleteMarker) {
  constexpr int kTicks = 12;  // 10 Hz ground station: 1.2 s, 100 Hz rows
  test::TempDir dir("cli_twin_kill");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  const twin::UdpSocket client = twin::UdpSocket::bound({b.ground, 0}, "test client");
  Background twin(twinArgs("scenarios/default.yaml", b, dir / "twin", {"--lockstep"}),
                  dir / "twin.log");
  ASSERT_TRUE(waitForTwin(b, client)) << test::readText(dir / "twin.log");
  tick(b, client, 0, kTicks);
  ASSERT_TRUE(waitForRows(dir / "twin" / "state.csv", 10 * kTicks))
      << test::readText(dir / "twin.log");
  ASSERT_TRUE(waitForRows(dir / "twin" / "telemetry.csv", 11)) << test::readText(dir / "twin.log");
  twin.killHard();

  const fs::path out = dir / "twin";
  EXPECT_TRUE(fs::exists(out / "INCOMPLETE"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_THAT(test::readText(out / "INCOMPLETE"), HasSubstr("\"complete\": false"));
  const test::CliResult r =
      test::runFssim("run scenarios/default.yaml --no-render --max-duration 2 -o '" +
                     (dir / "run").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f : {"state.csv", "telemetry.csv", "commands.csv"}) {
    const std::string text = test::readText(out / f);
    ASSERT_FALSE(text.empty()) << f;
    EXPECT_EQ(text.back(), '\n') << f << ": ends inside a row";
    EXPECT_NO_THROW(readCsv(out / f)) << f;          // fssim's reader: whole rows, every cell there
    if (std::string(f) == "commands.csv") continue;  // `fssim run` has none
    const std::vector<std::string> got = lines(text), ref = lines(test::readText(dir / "run" / f));
    ASSERT_LE(got.size(), ref.size()) << f;
    EXPECT_GT(got.size(), 10u) << f;
    for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], ref[i]) << f << " line " << i;
  }
  EXPECT_EQ(lines(test::readText(out / "state.csv")).size(), 1u + 10 * kTicks);
  // The viewer opens the killed recording (its marker in place of summary.json).
  const test::CliResult v = test::runFssim("view '" + out.string() + "'");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_TRUE(fs::exists(out / "view.html"));
}

// A second Ctrl-C right after the first (during the final write) changes nothing: the recording
// is complete, no temporary file is left. Fails on main (the second signal killed the twin).
TEST(FssimTwinRecording, ASecondCtrlCAtTheStopLeavesACompleteRecording) {
  for (const int gap_ms : {0, 1, 3, 10}) {
    test::TempDir dir("cli_twin_twice");
    const test::LoopbackBlock b = test::LoopbackBlock::random();
    const twin::UdpSocket client = twin::UdpSocket::bound({b.ground, 0}, "test client");
    Background twin(twinArgs("models/fss_marsman_nominal.yaml", b, dir / "out", {"--lockstep"}),
                    dir / "log.txt");
    ASSERT_TRUE(waitForTwin(b, client)) << test::readText(dir / "log.txt");
    tick(b, client, 0, 3);
    twin.signal(SIGINT);
    std::this_thread::sleep_for(std::chrono::milliseconds(gap_ms));
    twin.signal(SIGINT);
    // 0, or -1 when the second signal came after everything was written, as the process ended
    // (its default handler back): the files below are what matters.
    const int rc = twin.wait(20.0);
    EXPECT_TRUE(rc == 0 || rc == -1) << gap_ms << " ms\n" << test::readText(dir / "log.txt");
    for (const auto& e : fs::directory_iterator(dir / "out"))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
    EXPECT_TRUE(fs::exists(dir / "out" / "summary.json")) << gap_ms;
    EXPECT_FALSE(fs::exists(dir / "out" / "INCOMPLETE")) << gap_ms;
    EXPECT_EQ(lines(test::readText(dir / "out" / "state.csv")).size(), 1u + 31) << gap_ms;
  }
}

// A write error while streaming (here the file-size limit, RLIMIT_FSIZE: EFBIG, as a full disk
// gives ENOSPC) stops the twin with an error naming the file and the reason; the rows written
// before it stay whole and the marker stays. Fails on main (nothing was written as it went).
TEST(FssimTwinRecording, AWriteErrorStopsTheTwinNamingTheFileAndTheReason) {
  constexpr rlim_t kLimit = 24 << 10;  // [bytes]: state.csv reaches it within a few seconds
  test::TempDir dir("cli_twin_full");
  const test::LoopbackBlock b = test::LoopbackBlock::random();
  const twin::UdpSocket client = twin::UdpSocket::bound({b.ground, 0}, "test client");
  Background twin(twinArgs("models/fss_marsman_nominal.yaml", b, dir / "out",
                           {"--lockstep", "--state-every", "1"}),
                  dir / "log.txt", [] {
                    ::signal(SIGXFSZ, SIG_IGN);  // write() fails with EFBIG instead
                    const rlimit lim{kLimit, kLimit};
                    ::setrlimit(RLIMIT_FSIZE, &lim);
                  });
  ASSERT_TRUE(waitForTwin(b, client)) << test::readText(dir / "log.txt");
  for (int k = 0; k < 200; ++k) {  // until the twin stops answering: it stopped on the error
    if (test::request(client, {b.links_base, 4096}, fmt::format("tick {} 0", k), 2.0).empty())
      break;
  }
  EXPECT_EQ(twin.wait(20.0), 1) << test::readText(dir / "log.txt");
  const std::string log = test::readText(dir / "log.txt");
  EXPECT_THAT(log, HasSubstr("error while writing " + (dir / "out" / "state.csv").string() +
                             ": File too large"));
  EXPECT_TRUE(fs::exists(dir / "out" / "INCOMPLETE"));
  EXPECT_FALSE(fs::exists(dir / "out" / "summary.json"));
  const std::string state = test::readText(dir / "out" / "state.csv");
  EXPECT_EQ(state.back(), '\n');
  EXPECT_GT(readCsv(dir / "out" / "state.csv").numRows(), 10);
  EXPECT_LE(state.size(), kLimit);
}

}  // namespace
}  // namespace fssim
