// What goes on the wire, read back by plain sockets and decoded here byte by byte (not through
// the twin's own decoders): each link's telemetry is the 16 bytes its firmware emitted, from the
// link's own address to the ground station's port 25010 + 10 k; the motion capture follows the
// Vicon Tracker UDP Object Stream layout (frame, count, id 0, size 72, 24-byte NUL-padded name,
// six float64 in mm and rad) at 100 Hz of simulated time. The test drives the twin's steps
// itself (lockstep, one thread): exact, no sleeps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <vector>

#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "twin/twin_test_util.hpp"
#include "fssim/sections/builtin_sections.hpp"

namespace fssim {
namespace {

using twin::Endpoint;
using twin::UdpSocket;

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr int kSteps = 2500;  // 2.5 s at 1 ms: 25 firmware ticks per link, 250 Vicon frames

uint32_t u32(const uint8_t* b) {
  return uint32_t{b[0]} | uint32_t{b[1]} << 8 | uint32_t{b[2]} << 16 | uint32_t{b[3]} << 24;
}
float f32(const uint8_t* b) {
  const uint32_t u = u32(b);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
double f64(const uint8_t* b) {
  uint64_t u = 0;
  for (int i = 7; i >= 0; --i) u = u << 8 | b[i];
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

struct Datagram {
  std::vector<uint8_t> bytes;
  Endpoint from;
};

// Everything waiting on `s`, appended to `out`.
void drain(const UdpSocket& s, std::vector<Datagram>& out) {
  std::array<uint8_t, 2048> buf{};
  while (const auto r = s.receive(buf))
    out.push_back({{buf.begin(), buf.begin() + std::min<int>(r->size, buf.size())}, r->from});
}

// Waits (bounded) until `sockets[i]` delivered want[i] datagrams into got[i].
void drainUntil(const std::vector<const UdpSocket*>& sockets, const std::vector<std::size_t>& want,
                std::vector<std::vector<Datagram>>& got) {
  const auto until = twin::Clock::now() + std::chrono::seconds(5);
  std::vector<int> fds;
  for (const UdpSocket* s : sockets) fds.push_back(s->fd());
  std::array<bool, 16> readable{};
  for (;;) {
    bool done = true;
    for (std::size_t i = 0; i < sockets.size(); ++i) {
      drain(*sockets[i], got[i]);
      done = done && got[i].size() >= want[i];
    }
    if (done || twin::Clock::now() >= until) return;
    twin::waitReadable(fds, std::min(until, twin::Clock::now() + std::chrono::milliseconds(20)),
                       readable);
  }
}

struct WireRun {
  int links = 0;
  std::vector<std::vector<Datagram>> telemetry;         // per link, as received
  std::vector<std::vector<devices::Datagram>> emitted;  // per link, the firmware's bytes
  std::vector<Datagram> vicon;
  // Per Vicon frame f: the true site positions [m] and frame z angle at t = f / 100 s.
  std::map<uint32_t, std::vector<std::array<double, 4>>> sites;
  std::vector<std::string> names;  // "base", then "<leaf>_ee"
  test::LoopbackBlock block;
};

// The default scenario's plan run inside the twin (it moves every joint), stepped by hand.
WireRun runWire() {
  const auto s = std::make_shared<const Scenario>(
      loadScenario(test::sourceDir() / "scenarios" / "default.yaml"));
  Simulation sim(s);
  twin::TwinOptions to;
  to.config.lockstep = true;
  WireRun w;
  auto tw = test::makeTwin(sim, to, w.block);
  w.links = sim.numLinks();
  const twin::TwinConfig cfg = w.block.twinConfig();
  std::vector<UdpSocket> ground;
  for (int k = 0; k < w.links; ++k)
    ground.push_back(UdpSocket::bound({cfg.ground, cfg.telemetryPort(k)}, "test ground station"));
  const UdpSocket vicon = UdpSocket::bound({cfg.viconAddress(), 51001}, "test Vicon client");
  w.telemetry.resize(static_cast<std::size_t>(w.links));
  w.emitted.resize(static_cast<std::size_t>(w.links));
  const ModelIndex& ix = sim.model().index();
  w.names.push_back("base");
  for (std::size_t j = 0; j < ix.ee_site.size(); ++j)
    w.names.push_back(sim.model().testbed().links[static_cast<std::size_t>(ix.leaf_link[j])].name +
                      "_ee");
  for (int n = 0; n < kSteps; ++n) {
    if (n % 10 == 0) {  // a Vicon frame goes out at this step: the sites now
      std::vector<std::array<double, 4>> now;
      for (std::size_t j = 0; j < w.names.size(); ++j) {
        const int site = j == 0 ? ix.base_marker_site : ix.ee_site[j - 1];
        const double* p = sim.data()->site_xpos + 3 * site;
        const double* R = sim.data()->site_xmat + 9 * site;
        now.push_back({p[0], p[1], p[2], std::atan2(R[3], R[0])});
      }
      w.sites[static_cast<uint32_t>(n / 10)] = now;
    }
    tw->serviceNetwork();
    tw->step();
    for (const EmittedTelemetry& e : sim.emittedTelemetry())
      w.emitted[static_cast<std::size_t>(e.link)].push_back(e.bytes);
    for (int k = 0; k < w.links; ++k) drain(ground[static_cast<std::size_t>(k)], w.telemetry[k]);
    drain(vicon, w.vicon);
  }
  std::vector<const UdpSocket*> socks;
  std::vector<std::size_t> want;
  std::vector<std::vector<Datagram>> got;
  for (int k = 0; k < w.links; ++k) {
    socks.push_back(&ground[static_cast<std::size_t>(k)]);
    want.push_back(w.emitted[static_cast<std::size_t>(k)].size());
    got.push_back(std::move(w.telemetry[static_cast<std::size_t>(k)]));
  }
  socks.push_back(&vicon);
  want.push_back(w.sites.size());
  got.push_back(std::move(w.vicon));
  drainUntil(socks, want, got);
  w.vicon = std::move(got.back());
  got.pop_back();
  w.telemetry = std::move(got);
  return w;
}

TEST(TwinWire, TelemetryIsTheFirmwaresBytesFromTheLinksAddressToItsPort) {
  test::MujocoWarningGuard guard;
  const WireRun w = runWire();
  ASSERT_EQ(w.links, 4);
  float moved = 0.0f;
  for (int k = 0; k < w.links; ++k) {
    const auto& rx = w.telemetry[static_cast<std::size_t>(k)];
    const auto& tx = w.emitted[static_cast<std::size_t>(k)];
    ASSERT_EQ(tx.size(), 25u) << k;  // 10 Hz over 2.5 s
    ASSERT_EQ(rx.size(), tx.size()) << k;
    for (std::size_t i = 0; i < rx.size(); ++i) {
      ASSERT_EQ(rx[i].bytes.size(), 16u);
      EXPECT_TRUE(std::equal(tx[i].begin(), tx[i].end(), rx[i].bytes.begin())) << k << " " << i;
      // From link k's own address (the ground station tells links apart by IP).
      EXPECT_EQ(rx[i].from.addr, w.block.links_base.plus(static_cast<uint32_t>(k)));
      // Four little-endian float32; checksum = 100 - 100 (p + v + tau) in the link's float32
      // arithmetic, 100 - (tau 100 + p 100 + v 100).
      const float p = f32(&rx[i].bytes[0]), v = f32(&rx[i].bytes[4]), tau = f32(&rx[i].bytes[8]);
      const float want = 100.0f - (tau * 100.0f + p * 100.0f + v * 100.0f);
      EXPECT_EQ(f32(&rx[i].bytes[12]), want) << k << " " << i;
      moved = std::max(moved, std::fabs(p));
    }
  }
  EXPECT_GT(moved, 0.05f);  // the plan moved a joint: the positions are not all zero
}

TEST(TwinWire, MotionCaptureFollowsTheTrackerObjectStreamInMillimetres) {
  test::MujocoWarningGuard guard;
  const WireRun w = runWire();
  const std::size_t n = w.names.size();
  ASSERT_GE(n, 2u);
  ASSERT_EQ(w.vicon.size(), w.sites.size());  // one datagram per frame: all objects fit
  for (std::size_t i = 0; i < w.vicon.size(); ++i) {
    const std::vector<uint8_t>& b = w.vicon[i].bytes;
    ASSERT_EQ(b.size(), 5 + 75 * n);
    const uint32_t frame = u32(&b[0]);
    EXPECT_EQ(frame, i);  // consecutive from 0 at 100 Hz of simulated time
    EXPECT_EQ(b[4], n);
    const auto& truth = w.sites.at(frame);
    for (std::size_t j = 0; j < n; ++j) {
      const uint8_t* item = &b[5 + 75 * j];
      EXPECT_EQ(item[0], 0);
      EXPECT_EQ(item[1] | item[2] << 8, 72);
      const std::string& name = w.names[j];
      EXPECT_EQ(std::string(reinterpret_cast<const char*>(item + 3), name.size()), name);
      for (std::size_t c = name.size(); c < 24; ++c) EXPECT_EQ(item[3 + c], 0) << name << c;
      // TransX, TransY, TransZ [mm]: the site's position [m] times 1000 (no mocap noise set).
      for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(f64(item + 27 + 8 * c), 1e3 * truth[j][c], 1e3 * 8 * kEps) << name << c;
      EXPECT_EQ(f64(item + 51), 0.0);  // RotX, RotY: the bearings keep the base level
      EXPECT_EQ(f64(item + 59), 0.0);
      EXPECT_NEAR(f64(item + 67), truth[j][3], 8 * kEps) << name;  // RotZ [rad]
    }
  }
}

}  // namespace
}  // namespace fssim
