// `fssim log import`: a synthetic capture becomes a log folder (exit 0, the summary line); a
// truncated capture, one of another testbed, a missing file are exit 2 with the message naming
// the capture and the packet, and nothing is written.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "fssim/devices/telemetry.hpp"
#include "lab/pcap_writer.hpp"
#include "support/paths.hpp"

namespace fssim::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::vector<Frame> linkTelemetry(int links) {
  std::vector<Frame> f;
  for (int k = 0; k < links; ++k) {
    const auto d = devices::encodeTelemetry(0.1f * k, 0.0f, 0.0f);
    f.push_back(ipFrame(1'000'000'000 + k, {twin::Ipv4::of(127, 0, 1, 1).plus(k), 4097},
                        {twin::Ipv4::of(127, 0, 0, 1), 25010 + 10 * k}, d));
  }
  return f;
}

TEST(CmdLog, ImportWritesTheLogAndRefusesBadCapturesWritingNothing) {
  TempDir tmp("cmd_log");
  const fs::path good = tmp / "good.pcap", other = tmp / "five_links.pcap";
  const fs::path cut = tmp / "cut.pcap";
  writePcap(good, linkTelemetry(4));
  writePcap(other, linkTelemetry(5));
  writePcap(cut, linkTelemetry(4));
  fs::resize_file(cut, fs::file_size(cut) - 3);
  const std::string tb = " --testbed models/fss_marsman_nominal.yaml -o ";

  CliResult r = runFssim("log import " + good.string() + tb + (tmp / "log").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("0 commands, 4 telemetry, 0 Vicon datagrams of 4 packets"));
  EXPECT_TRUE(fs::exists(tmp / "log/manifest.json"));
  EXPECT_TRUE(fs::exists(tmp / "log/datagrams.csv"));

  const std::pair<fs::path, std::string> bad[] = {
      {other, "key 'packet 5': telemetry to port 25050 is link 4's (counting from 0)"},
      {cut, "key 'packet 4': unreadable: truncated dump file"},
      {tmp / "missing.pcap", "not a readable capture"}};
  for (const auto& [file, message] : bad) {
    r = runFssim("log import " + file.string() + tb + (tmp / "refused").string());
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr(file.string()));
    EXPECT_THAT(r.output, HasSubstr(message));
    EXPECT_FALSE(fs::exists(tmp / "refused")) << file;
  }
  // A Vicon port that is another stream's would read that stream as Vicon frames.
  for (const char* port : {"4097", "25030"}) {
    r = runFssim("log import " + good.string() + tb + (tmp / "refused").string() +
                 " --vicon-port " + port);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_THAT(r.output, HasSubstr("--vicon-port"));
    EXPECT_FALSE(fs::exists(tmp / "refused"));
  }
}

}  // namespace
}  // namespace fssim::test
