// Link firmware: the joint-limit rule table, the tick sequence, telemetry packets and the
// seeded UDP path.

#include "fssim/devices/firmware.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "fssim/devices/telemetry.hpp"

namespace fssim::devices {
namespace {

constexpr double kLimit = 1.4835;
constexpr double kCpr = 624339.0;

struct RuleCase {
  double q, qdot;
  bool has_command;
  double command;
  bool forward, stop;
};

TEST(JointLimitRule, Table) {
  const std::vector<RuleCase> cases = {
      // inside the limits: any command runs, nothing stops
      {0.0, 0.0, true, 0.3, true, false},
      {1.4, 0.2, true, 0.3, true, false},
      {-1.4, -0.2, true, -0.3, true, false},
      {1.4835 - 1e-6, 0.2, true, 0.3, true, false},
      // beyond +limit: away from zero refused, back allowed, zero refused; moving on: stop
      {1.5, 0.0, true, 0.3, false, false},
      {1.5, 0.0, true, -0.3, true, false},
      {1.5, 0.0, true, 0.0, false, false},
      {1.5, 0.1, true, 0.3, false, true},
      {1.5, 0.1, false, 0.0, false, true},
      {1.5, -0.1, false, 0.0, false, false},
      // beyond -limit: mirror image
      {-1.5, 0.0, true, -0.3, false, false},
      {-1.5, 0.0, true, 0.3, true, false},
      {-1.5, -0.1, false, 0.0, false, true},
      {-1.5, 0.1, false, 0.0, false, false},
      // exactly at the limit: neither inside (|q| < limit) nor beyond: refused, no stop
      {kLimit, 0.1, true, 0.3, false, false},
      // no command, inside
      {0.5, 0.1, false, 0.0, false, false},
  };
  for (const RuleCase& c : cases) {
    const LimitDecision d = jointLimitRule(c.has_command, c.command, c.q, c.qdot, kLimit);
    EXPECT_EQ(d.forward, c.forward) << "q=" << c.q << " qdot=" << c.qdot << " cmd=" << c.command;
    EXPECT_EQ(d.stop, c.stop) << "q=" << c.q << " qdot=" << c.qdot << " cmd=" << c.command;
  }
}

FirmwareInputs at(double q, double qdot, double tau = 0.0) {
  FirmwareInputs in;
  in.position_counts = std::llround(q * kCpr);
  in.velocity_counts_s = qdot * kCpr;
  in.torque_reading = tau;
  return in;
}

TEST(LinkFirmware, TicksAtTenHertzOneCommandPerTick) {
  LinkFirmware fw(10.0, kCpr, kLimit, 0.0);
  fw.receive(0.2f, 0.01);
  fw.receive(0.4f, 0.02);
  EXPECT_TRUE(fw.due(0.0));
  EXPECT_EQ(fw.tick(0.0, at(0, 0)), 0.0);  // nothing has arrived by t = 0
  EXPECT_FALSE(fw.due(0.05));
  ASSERT_TRUE(fw.due(0.1));
  // The driver takes 0.1 counts/s integers: the command comes back quantized.
  const double quantum = 1.0 / (10.0 * kCpr);
  EXPECT_NEAR(fw.tick(0.1, at(0, 0)), 0.2, 0.5 * quantum);
  EXPECT_NEAR(fw.tick(0.2, at(0, 0.2)), 0.4, 0.5 * quantum);
  EXPECT_EQ(fw.state().commands_taken, 2);
  EXPECT_EQ(fw.state().ticks, 3);
}

// The Wi-Fi shield's buffer (firmware.hpp): 30 datagrams; a newcomer at a full buffer takes the
// newest one's place; one is read per tick, oldest first.
TEST(LinkFirmware, AFullBufferKeepsItsOldestAndTheNewestArrival) {
  constexpr int kFlood = 200;
  LinkFirmware fw(10.0, kCpr, kLimit, 0.0);
  for (int i = 0; i < kFlood; ++i) fw.receive(0.001f * static_cast<float>(i), 0.01);
  fw.receive(0.5f, 0.02);  // the real command, last
  EXPECT_EQ(LinkFirmware::kPortCapacity, 30);
  EXPECT_EQ(fw.state().commands_dropped, kFlood + 1 - LinkFirmware::kPortCapacity);
  const double quantum = 1.0 / (10.0 * kCpr);
  for (int n = 1; n <= LinkFirmware::kPortCapacity; ++n) {
    const double v = fw.tick(0.1 * n, at(0, 0));
    const double want = n < LinkFirmware::kPortCapacity ? 0.001 * (n - 1) : 0.5;
    EXPECT_NEAR(v, want, 1e-6 + 0.5 * quantum) << "tick " << n;
  }
  EXPECT_EQ(fw.state().commands_taken, LinkFirmware::kPortCapacity);
}

TEST(LinkFirmware, RefusesBeyondTheLimitAndStops) {
  LinkFirmware fw(10.0, kCpr, kLimit, 0.0);
  fw.receive(0.3f, 0.0);
  EXPECT_GT(fw.tick(0.0, at(1.50, 0.3)), 0.0);  // readings of the previous tick were 0
  // Now the firmware knows q = 1.50 moving out: it stops the joint.
  EXPECT_EQ(fw.tick(0.1, at(1.50, 0.0)), 0.0);
  EXPECT_EQ(fw.state().limit_stops, 1);
  // Away from zero: refused; back toward zero: executed.
  fw.receive(0.3f, 0.15);
  EXPECT_EQ(fw.tick(0.2, at(1.50, 0.0)), 0.0);
  EXPECT_EQ(fw.state().commands_refused, 1);
  fw.receive(-0.3f, 0.25);
  EXPECT_LT(fw.tick(0.3, at(1.49, -0.3)), 0.0);
}

// What became of each command, as events with the sender's tag: queued, then taken or refused
// by the tick that takes it (in arrival order), a limit stop, and the newest waiting one lost
// when a datagram arrives at a full buffer.
TEST(LinkFirmware, ReportsEachCommandsFateWithItsTag) {
  using Kind = CommandEvent::Kind;
  LinkFirmware fw(10.0, kCpr, kLimit, 0.0);
  EXPECT_FALSE(fw.receive(0.3f, 0.0, 7).displaced);
  fw.tick(0.0, at(1.50, 0.3));
  ASSERT_EQ(fw.lastTickEvents().n, 1);
  EXPECT_EQ(fw.lastTickEvents().ev[0].kind, Kind::Taken);
  EXPECT_EQ(fw.lastTickEvents().ev[0].tag, 7);
  EXPECT_FLOAT_EQ(fw.lastTickEvents().ev[0].value, 0.3f);
  fw.receive(0.3f, 0.05, 8);  // away from zero beyond the limit: refused, and the link stopped
  fw.tick(0.1, at(1.50, 0.0));
  ASSERT_EQ(fw.lastTickEvents().n, 2);
  EXPECT_EQ(fw.lastTickEvents().ev[0].kind, Kind::Refused);
  EXPECT_EQ(fw.lastTickEvents().ev[0].tag, 8);
  EXPECT_EQ(fw.lastTickEvents().ev[1].kind, Kind::LimitStop);
  EXPECT_DOUBLE_EQ(fw.lastTickEvents().ev[1].t, 0.1);
  fw.tick(0.2, at(0.0, 0.0));
  EXPECT_EQ(fw.lastTickEvents().n, 0);  // nothing waiting, inside the limits
  for (int i = 0; i < LinkFirmware::kPortCapacity; ++i)
    EXPECT_FALSE(fw.receive(0.1f, 0.25, 100 + i).displaced);
  // Full: the newcomer takes the newest one's place, and that one is reported lost.
  const Arrival a = fw.receive(0.2f, 0.25, 999);
  EXPECT_TRUE(a.displaced);
  EXPECT_EQ(a.displaced_tag, 100 + LinkFirmware::kPortCapacity - 1);
  EXPECT_FLOAT_EQ(a.displaced_value, 0.1f);
  EXPECT_EQ(fw.state().commands_dropped, 1);
  for (int i = 0; i < 3; ++i) {  // oldest first
    fw.tick(0.3 + 0.1 * i, at(0.0, 0.0));
    ASSERT_EQ(fw.lastTickEvents().n, 1);
    EXPECT_EQ(fw.lastTickEvents().ev[0].tag, 100 + i);
  }
}

// Beyond the limit the rule refuses a zero velocity too (only a command toward zero is
// executed): a ground station holding the link there has every such command refused, each
// counted, but only the first refusal and the first stop of an episode beyond the limit are
// the rule's events; the others are marked repeats (rule_events.hpp logs the first). Back inside
// the limit the episode ends: the next one logs its own. On main every refusal was an event.
TEST(LinkFirmware, RefusalsAndStopsOfAnEpisodeBeyondTheLimitAreOneEventEach) {
  using Kind = CommandEvent::Kind;
  LinkFirmware fw(10.0, kCpr, kLimit, 0.0);
  fw.tick(0.0, at(1.50, 0.01));  // the link beyond the limit, still creeping out
  constexpr int kHeld = 6;
  int refused = 0, refused_first = 0, stops = 0, stops_first = 0;
  for (int k = 1; k <= kHeld; ++k) {
    fw.receive(0.0f, 0.1 * k - 0.05);  // the ground station's zero-velocity hold
    fw.tick(0.1 * k, at(1.50, k <= 1 ? 0.01 : 0.0));  // stopped on ticks 1 and 2
    for (int e = 0; e < fw.lastTickEvents().n; ++e) {
      const CommandEvent& ev = fw.lastTickEvents().ev[static_cast<std::size_t>(e)];
      if (ev.kind == Kind::Refused) {
        ++refused;
        refused_first += !ev.repeat;
      }
      if (ev.kind == Kind::LimitStop) {
        ++stops;
        stops_first += !ev.repeat;
      }
    }
  }
  EXPECT_EQ(refused, kHeld);
  EXPECT_EQ(fw.state().commands_refused, kHeld);
  EXPECT_EQ(refused_first, 1);
  EXPECT_EQ(stops, 2);
  EXPECT_EQ(stops_first, 1);
  // Back toward zero: taken; a tick inside the limit ends the episode.
  fw.receive(-0.1f, 0.65);
  fw.tick(0.7, at(1.40, -0.1));
  ASSERT_EQ(fw.lastTickEvents().n, 1);
  EXPECT_EQ(fw.lastTickEvents().ev[0].kind, Kind::Taken);
  fw.receive(0.0f, 0.75);
  fw.tick(0.8, at(1.50, 0.0));  // inside on its previous reading: the zero is taken
  EXPECT_EQ(fw.lastTickEvents().ev[0].kind, Kind::Taken);
  fw.receive(0.0f, 0.85);  // a new episode beyond the limit: its first refusal is an event
  fw.tick(0.9, at(1.50, 0.0));
  ASSERT_EQ(fw.lastTickEvents().n, 1);
  EXPECT_EQ(fw.lastTickEvents().ev[0].kind, Kind::Refused);
  EXPECT_FALSE(fw.lastTickEvents().ev[0].repeat);
}

TEST(Telemetry, PacketRoundTripsLittleEndian) {
  const float p = 0.7853982f, v = -0.125f, t = 0.0421f;
  const Datagram d = encodeTelemetry(p, v, t);
  // Byte layout: float32 little-endian, 1.0f = 00 00 80 3f.
  const Datagram one = encodeTelemetry(1.0f, 0.0f, 0.0f);
  EXPECT_EQ(one[0], 0x00);
  EXPECT_EQ(one[2], 0x80);
  EXPECT_EQ(one[3], 0x3f);
  const auto back = parseTelemetry(d);
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->position, p);
  EXPECT_EQ(back->velocity, v);
  EXPECT_EQ(back->torque, t);
  EXPECT_EQ(back->checksum, 100.0f - 100.0f * t - 100.0f * p - 100.0f * v);
  EXPECT_EQ(decodeCommand(encodeCommand(-0.3f)), -0.3f);
}

TEST(Telemetry, ChecksumClosesOverAWideRangeOfValues) {
  Rng rng(7, 1);
  for (int k = 0; k < 10000; ++k) {
    const float p = static_cast<float>(3.2 * (rng.uniform() - 0.5));
    const float v = static_cast<float>(4.0 * (rng.uniform() - 0.5));
    const float t = static_cast<float>(12.0 * (rng.uniform() - 0.5));
    EXPECT_TRUE(parseTelemetry(encodeTelemetry(p, v, t)).has_value()) << p << " " << v << " " << t;
  }
}

TEST(Telemetry, CorruptedByteIsRejected) {
  const Datagram good = encodeTelemetry(0.61f, -0.21f, 0.35f);
  // Any change of an exponent or high mantissa byte of any of the four floats.
  for (int field = 0; field < 4; ++field) {
    for (int byte = 1; byte < 4; ++byte) {
      for (uint8_t flip : {0x01, 0x10, 0x40}) {
        Datagram bad = good;
        bad[4 * field + byte] ^= flip;
        EXPECT_FALSE(parseTelemetry(bad).has_value())
            << "field " << field << " byte " << byte << " flip " << int(flip);
      }
    }
  }
  // Values no link can send (their float32 checksum overflows) are rejected, whatever the
  // checksum field says (fuzz/telemetry found 1.7e38 - 1.7e38 accepted).
  const uint8_t huge[16] = {0xd2, 0xff, 0xff, 0x7e, 0, 0, 0, 0, 0, 0, 0, 0xff, 0xff, 0, 0, 0};
  Datagram h{};
  std::copy(std::begin(huge), std::end(huge), h.begin());
  EXPECT_FALSE(parseTelemetry(h).has_value());
  // The rotation the thesis saw (fields shifted by one place) is rejected too.
  Datagram rot{};
  for (int i = 0; i < 16; ++i) rot[i] = good[(i + 4) % 16];
  EXPECT_FALSE(parseTelemetry(rot).has_value());
}

TEST(UdpChannel, LossAndReorderAreReproducibleWithTheSeed) {
  auto run = [](uint64_t seed) {
    UdpChannel ch(0.1, 0.1, seed, 3);
    std::vector<float> got;
    for (int k = 0; k < 2000; ++k) {
      ch.send(encodeTelemetry(static_cast<float>(k), 0.0f, 0.0f), 0.1 * k);
      Datagram d;
      while (ch.receive(d)) got.push_back(parseTelemetry(d)->position);
    }
    return got;
  };
  const auto a = run(42), b = run(42), c = run(43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // About 10 % lost, some out of order.
  const double kFracTol = 0.03;
  EXPECT_NEAR(1.0 - static_cast<double>(a.size()) / 2000.0, 0.1, kFracTol);
  int inversions = 0;
  for (std::size_t i = 1; i < a.size(); ++i) inversions += a[i] < a[i - 1];
  EXPECT_GT(inversions, 100);
  EXPECT_LT(inversions, 300);
}

TEST(UdpChannel, PerfectPathDeliversEverythingInOrder) {
  UdpChannel ch(0.0, 0.0, 1, 0);
  for (int k = 0; k < 10; ++k) ch.send(encodeTelemetry(float(k), 0, 0), k);
  Datagram d;
  double ts = 0;
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(ch.receive(d, &ts));
    EXPECT_EQ(parseTelemetry(d)->position, float(k));
    EXPECT_EQ(ts, k);
  }
  EXPECT_FALSE(ch.receive(d));
}

}  // namespace
}  // namespace fssim::devices
