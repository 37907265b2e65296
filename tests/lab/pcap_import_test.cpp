// `importCapture`: a synthetic capture (crafted with pcap_dump) of a float of the nominal testbed
// becomes the lab log of its datagrams, classified, in order, raw; foreign traffic is skipped and
// counted; wrong sizes, failed checksums, duplicated and reordered datagrams are kept and
// counted; a truncated capture, a packet cut by the snap length, a link or Vicon object the
// testbed does not have are refused naming the file and the packet.
#include "fssim/lab/pcap_import.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "fssim/devices/telemetry.hpp"
#include "fssim/twin/vicon_stream.hpp"
#include "fssim/util/error.hpp"
#include "lab/pcap_writer.hpp"
#include "support/paths.hpp"

namespace fssim::lab {
namespace {

namespace fs = std::filesystem;
using test::Frame;
using ::testing::HasSubstr;
using Json = nlohmann::ordered_json;

const twin::Endpoint kGround{twin::Ipv4::of(127, 0, 0, 1), 40000};
twin::Endpoint linkAt(int k) { return {twin::Ipv4::of(127, 0, 1, 1).plus(k), 4097}; }
twin::Endpoint telemetryTo(int k) { return {kGround.addr, 25010 + 10 * k}; }
const twin::Endpoint kViconFrom{twin::Ipv4::of(127, 0, 1, 1), 50000};
const twin::Endpoint kViconTo{kGround.addr, 51001};

LabLayout layoutNamed(const std::string& testbed) {
  return layoutOf((test::sourceDir() / "models" / testbed).string());
}
LabLayout nominal() { return layoutNamed("fss_marsman_nominal.yaml"); }

std::vector<uint8_t> viconPayload(uint32_t frame, std::vector<std::string> names, double x) {
  std::vector<twin::ViconObject> objs(names.size());
  for (std::size_t j = 0; j < names.size(); ++j) {
    objs[j].setName(names[j]);
    objs[j].trans_mm = {x, -x, 10.0 * j};
    objs[j].rot_rad = {0.0, 0.0, 0.01 * x};
  }
  std::vector<uint8_t> out(twin::kViconMaxDatagram);
  out.resize(static_cast<std::size_t>(twin::encodeViconDatagram(frame, objs, out)));
  return out;
}

// A float of `ticks` ground-station ticks: per tick a command to each link, each link's
// telemetry, a Vicon frame; seeded values; 1 ms apart.
struct Float {
  std::vector<Frame> frames;
  std::vector<Record> expected;  ///< what the log must hold, in order
};

void add(Float& f, int64_t t, Stream s, int link, const twin::Endpoint& src,
         const twin::Endpoint& dst, std::vector<uint8_t> payload) {
  f.frames.push_back(test::ipFrame(t, src, dst, payload));
  f.expected.push_back({t, s, link, src, dst, std::move(payload)});
}

Float makeFloat(int ticks, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  Float f;
  int64_t t = 1'700'000'000'123'456'789;
  for (int n = 0; n < ticks; ++n) {
    for (int k = 0; k < 4; ++k) {
      const auto c = devices::encodeCommand(u(rng));
      add(f, t += 1'000'000, Stream::Command, k, kGround, linkAt(k), {c.begin(), c.end()});
      const auto d = devices::encodeTelemetry(u(rng), u(rng), u(rng));
      add(f, t += 1'000'000, Stream::Telemetry, k, linkAt(k), telemetryTo(k), {d.begin(), d.end()});
    }
    add(f, t += 1'000'000, Stream::Vicon, -1, kViconFrom, kViconTo,
        viconPayload(static_cast<uint32_t>(n), {"base", "D_ee"}, u(rng) * 1e3));
  }
  return f;
}

fs::path tempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("fssim_pcap_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

void expectSameRecords(const std::vector<Record>& got, const std::vector<Record>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    SCOPED_TRACE("record " + std::to_string(i));
    EXPECT_EQ(got[i].t_ns, want[i].t_ns);
    EXPECT_EQ(got[i].stream, want[i].stream);
    EXPECT_EQ(got[i].link, want[i].link);
    EXPECT_EQ(got[i].src, want[i].src);
    EXPECT_EQ(got[i].dst, want[i].dst);
    EXPECT_EQ(got[i].payload, want[i].payload);
  }
}

TEST(PcapImport, AFloatBecomesItsDatagramsInOrderAndForeignTrafficIsCounted) {
  Float f = makeFloat(20, 11);
  // Foreign traffic between the float's packets: ARP, TCP, DNS, the twin's control port.
  const std::vector<uint8_t> junk = {1, 2, 3, 4, 5, 6, 7, 8};
  f.frames.insert(f.frames.begin() + 3, test::arpFrame(f.frames[3].t_ns));
  f.frames.insert(f.frames.begin() + 7,
                  test::ipFrame(f.frames[7].t_ns, kGround, linkAt(0), junk, 6));
  f.frames.push_back(test::ipFrame(f.frames.back().t_ns, kGround, {kGround.addr, 53}, junk));
  f.frames.push_back(test::ipFrame(f.frames.back().t_ns, kGround, {linkAt(0).addr, 4096}, junk));
  const fs::path pcap = tempFile("float.pcap");
  test::writePcap(pcap, f.frames);
  const LabLog log = importCapture(pcap, nominal());
  expectSameRecords(log.records, f.expected);
  EXPECT_EQ(log.manifest.checks["packets"], f.frames.size());
  EXPECT_EQ(log.manifest.checks["skipped"]["not_ipv4"], 1);
  EXPECT_EQ(log.manifest.checks["skipped"]["not_udp"], 1);
  EXPECT_EQ(log.manifest.checks["skipped"]["other_port"], 2);
  EXPECT_EQ(log.manifest.source, "pcap");
}

TEST(PcapImport, WrongSizesBadChecksumsDuplicatesAndReordersAreKeptAndCounted) {
  Float f = makeFloat(10, 12);
  // Telemetry of link B (records 3, 11, ...): one of 15 bytes, one with a flipped checksum bit.
  f.frames[3].bytes.pop_back();
  test::putBe16(f.frames[3].bytes, 16, static_cast<uint16_t>(20 + 8 + 15));
  test::putBe16(f.frames[3].bytes, 38, static_cast<uint16_t>(8 + 15));
  f.expected[3].payload.pop_back();
  f.frames[12].bytes.back() ^= 0x40;
  f.expected[12].payload.back() ^= 0x40;
  // Link A's telemetry of ticks 1 and 2 reordered on the network (capture times in order); a
  // clock step back at link D's telemetry of tick 2.
  std::swap(f.frames[10].bytes, f.frames[19].bytes);
  std::swap(f.expected[10].payload, f.expected[19].payload);
  f.frames[25].t_ns = f.expected[25].t_ns = f.frames[0].t_ns;
  // Vicon frame 0 duplicated right after it, and again (stale) at the end.
  f.frames.insert(f.frames.begin() + 9, f.frames[8]);
  f.expected.insert(f.expected.begin() + 9, f.expected[8]);
  f.frames.push_back(f.frames[8]);
  f.expected.push_back(f.expected[8]);
  const fs::path pcap = tempFile("faults.pcap");
  test::writePcap(pcap, f.frames);
  const LabLayout l = nominal();
  LabLog log = importCapture(pcap, l);
  expectSameRecords(log.records, f.expected);
  const auto checks = manifestJson(log.manifest, log.records)["checks"];
  EXPECT_EQ(checks["links"]["B"]["telemetry_bad_size"], 1);
  EXPECT_EQ(checks["links"]["B"]["telemetry_bad_checksum"], 1);
  EXPECT_EQ(checks["links"]["A"]["telemetry_bad_checksum"], 0);
  EXPECT_EQ(checks["vicon"]["frame_repeated"], 1);
  EXPECT_EQ(checks["vicon"]["frame_back"], 1);  // frame 0 again after frame 9
  EXPECT_EQ(checks["vicon"]["frames_skipped"], 0);
  EXPECT_EQ(checks["vicon"]["datagrams"], 12);
  EXPECT_EQ(checks["time_backwards"]["telemetry"], 1);
  EXPECT_EQ(checks["time_backwards"]["command"], 0);
}

// The InputError of importing `frames` (written as a capture, then cut to `keep` bytes if > 0).
InputError refusal(const std::vector<Frame>& frames, std::size_t keep = 0) {
  const fs::path pcap = tempFile("bad.pcap");
  test::writePcap(pcap, frames);
  if (keep) fs::resize_file(pcap, keep);
  try {
    importCapture(pcap, nominal());
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), pcap.string());
    return e;
  }
  ADD_FAILURE() << "accepted";
  return InputError("", 0, "", "");
}

TEST(PcapImport, ATruncatedCaptureIsRefusedNamingThePacket) {
  const Float f = makeFloat(3, 13);
  const std::size_t full = 24 + 16 * f.frames.size() + [&] {
    std::size_t n = 0;
    for (const auto& fr : f.frames) n += fr.bytes.size();
    return n;
  }();
  const InputError e = refusal(f.frames, full - 5);
  EXPECT_EQ(e.key(), "packet " + std::to_string(f.frames.size()));
  EXPECT_THAT(e.message(), HasSubstr("truncated"));
  EXPECT_EQ(refusal(f.frames, 30).key(), "packet 1");  // inside the first record's header
}

TEST(PcapImport, APacketCutByTheSnapLengthIsRefused) {
  Float f = makeFloat(2, 14);
  f.frames[5].caplen = 40;
  const InputError e = refusal(f.frames);
  EXPECT_EQ(e.key(), "packet 6");
  EXPECT_THAT(e.message(), HasSubstr("snap length"));
}

// Another program's datagram to a port of the telemetry grid beyond the testbed's links (a DNS
// reply to an ephemeral port: 1 in 10 of them are on the grid) is skipped and counted, not
// taken for another testbed's link: the float is not lost to it.
TEST(PcapImport, AForeignDatagramOnTheTelemetryGridIsSkipped) {
  Float f = makeFloat(2, 17);
  const std::vector<uint8_t> dns(37, 0xab);
  f.frames.insert(f.frames.begin() + 4,
                  test::ipFrame(f.frames[4].t_ns, linkAt(4), telemetryTo(46), dns));
  const fs::path pcap = tempFile("foreign.pcap");
  test::writePcap(pcap, f.frames);
  const LabLog log = importCapture(pcap, nominal());
  EXPECT_EQ(log.manifest.checks["skipped"].value("other_port", 0), 1);
  EXPECT_EQ(log.records.size(), f.expected.size());
}

TEST(PcapImport, ALogOfAnotherTestbedIsRefused) {
  Float f = makeFloat(2, 15);
  const auto d = devices::encodeTelemetry(0.1f, 0.2f, 0.3f);
  f.frames.insert(f.frames.begin() + 4,
                  test::ipFrame(f.frames[4].t_ns, linkAt(4), telemetryTo(4), d));
  InputError e = refusal(f.frames);
  EXPECT_EQ(e.key(), "packet 5");
  EXPECT_THAT(e.message(), HasSubstr("link 4's (counting from 0), but testbed"));
  EXPECT_THAT(e.message(), HasSubstr("has 4 links (A, B, C, D)"));

  f = makeFloat(2, 16);
  f.frames.push_back(test::ipFrame(f.frames.back().t_ns, kViconFrom, kViconTo,
                                   viconPayload(2, {"base", "E_ee"}, 1.0)));
  e = refusal(f.frames);
  EXPECT_EQ(e.key(), "packet " + std::to_string(f.frames.size()));
  EXPECT_THAT(e.message(), HasSubstr("Vicon object 'E_ee' is not testbed"));
}

TEST(PcapImport, ATestbedLinkOrViconObjectAbsentFromTheCaptureIsRefusedUnlessAllowed) {
  const Float f = makeFloat(3, 18);
  const fs::path pcap = tempFile("four_links.pcap");
  test::writePcap(pcap, f.frames);
  const LabLayout eight = layoutNamed("fss_marsman_two_arm.yaml");
  ASSERT_EQ(eight.links.size(), 8u);
  try {
    importCapture(pcap, eight);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), pcap.string());
    EXPECT_THAT(e.message(), HasSubstr("has links E, F, G, H that sent no telemetry in the 27"));
  }
  CaptureOptions allow;
  allow.allow_missing = true;
  const LabLog log = importCapture(pcap, eight, allow);
  EXPECT_EQ(log.records.size(), f.expected.size());
  EXPECT_EQ(log.manifest.checks["missing"]["links"], Json({"E", "F", "G", "H"}));
  EXPECT_EQ(log.manifest.checks["missing"]["vicon_objects"], Json({"H_ee"}));

  Float g = makeFloat(3, 19);
  for (std::size_t i = 8; i < g.frames.size(); i += 9)  // the Vicon frames: base only
    g.frames[i] = test::ipFrame(g.frames[i].t_ns, kViconFrom, kViconTo,
                                viconPayload(static_cast<uint32_t>(i / 9), {"base"}, 1.0));
  const InputError e = refusal(g.frames);
  EXPECT_THAT(e.message(), HasSubstr("Vicon objects D_ee are in no Vicon frame"));
}

TEST(PcapImport, ACommandToAnAddressNoLinkSendsFromIsRefused) {
  Float f = makeFloat(2, 17);
  const auto c = devices::encodeCommand(0.5f);
  f.frames.push_back(
      test::ipFrame(f.frames.back().t_ns, kGround, {twin::Ipv4::of(127, 0, 1, 9), 4097}, c));
  const InputError e = refusal(f.frames);
  EXPECT_EQ(e.key(), "packet " + std::to_string(f.frames.size()));
  EXPECT_THAT(e.message(), HasSubstr("127.0.1.9:4097, which no link's telemetry came from"));
}

// A new user's finding: a neighbour's datagram to link A's telemetry port was logged as link
// A's. A link has one endpoint: a second source of its telemetry is refused, naming both.
TEST(PcapImport, TelemetryOfOneLinkFromTwoSourcesIsRefused) {
  Float f = makeFloat(2, 21);
  const auto d = devices::encodeTelemetry(0.1f, 0.2f, 0.3f);
  f.frames.push_back(test::ipFrame(f.frames.back().t_ns, {twin::Ipv4::of(127, 0, 1, 200), 4097},
                                   telemetryTo(0), d));
  const InputError e = refusal(f.frames);
  EXPECT_EQ(e.key(), "packet " + std::to_string(f.frames.size()));
  EXPECT_THAT(e.message(), HasSubstr("link A's telemetry comes from"));
  EXPECT_THAT(e.message(), HasSubstr("and from 127.0.1.200:4097"));
}

// The import itself refuses ports that would read one stream as another (the CLI names its
// flag with the same reason, lab::portClash).
TEST(PcapImport, AViconPortOfAnotherStreamIsRefused) {
  const fs::path pcap = tempFile("ports.pcap");
  test::writePcap(pcap, makeFloat(2, 22).frames);
  for (const int port : {4097, 25030}) {
    CaptureOptions o;
    o.vicon_port = port;
    EXPECT_THAT(portClash(o), HasSubstr("is also the links' command port"));
    EXPECT_THROW(importCapture(pcap, layoutNamed("fss_marsman_nominal.yaml"), o), InputError);
  }
  EXPECT_EQ(portClash(CaptureOptions{}), "");
}

TEST(PcapImport, AFileThatIsNoCaptureIsRefused) {
  const fs::path p = tempFile("not.pcap");
  std::ofstream(p) << "hello, not a capture\n";
  try {
    importCapture(p, nominal());
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), p.string());
    EXPECT_THAT(e.message(), HasSubstr("not a readable capture"));
  }
}

}  // namespace
}  // namespace fssim::lab
