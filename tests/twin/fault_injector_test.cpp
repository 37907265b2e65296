// The emulated network path: identity when off; loss, reordering and duplication rates within
// binomial bounds of the settings (fixed seeds); delays; the byte-swap fault against the
// ground station's checksum; silent windows; the same seed gives the same fates.
#include "fssim/twin/fault_injector.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "fssim/devices/telemetry.hpp"

namespace fssim::twin {
namespace {

// Bounds at this many standard deviations of the binomial count (a 1e-4 two-sided chance of a
// false failure per check; the seeds are fixed, so a pass is reproducible).
constexpr double kSigmas = 4.0;
constexpr int kN = 20000;
constexpr double kPeriod = 0.1;  // [s] a datagram every firmware tick

devices::Datagram datagram(int i) {
  return devices::encodeTelemetry(1e-3f * static_cast<float>(i), 0.5f, -0.25f);
}

void expectBinomial(long count, long trials, double p, const char* what) {
  const double mean = p * static_cast<double>(trials);
  const double sd = std::sqrt(static_cast<double>(trials) * p * (1.0 - p));
  EXPECT_LE(std::abs(static_cast<double>(count) - mean), kSigmas * sd)
      << what << ": " << count << " of " << trials << ", expected " << mean << " +- " << sd;
}

// Sends kN datagrams one per period, delivering at each send time; returns the tags in
// delivery order.
std::vector<int64_t> pass(FaultChannel& ch) {
  std::vector<int64_t> got;
  Delivery d;
  for (int i = 0; i < kN; ++i) {
    const double t = kPeriod * i;
    ch.enter(datagram(i), 16, t, i);
    while (ch.deliver(t, d)) got.push_back(d.tag);
  }
  return got;
}

TEST(FaultChannel, OffDeliversEveryDatagramAtOnceUnchangedAndInOrder) {
  FaultChannel ch(FaultSettings{}, {}, 7, 0);
  Delivery d;
  for (int i = 0; i < 100; ++i) {
    const double t = kPeriod * i;
    ASSERT_EQ(ch.enter(datagram(i), 16, t, i), Fate::Passed);
    ASSERT_TRUE(ch.deliver(t, d));
    EXPECT_EQ(d.tag, i);
    EXPECT_EQ(d.t_due, t);
    EXPECT_EQ(d.size, 16);
    const devices::Datagram want = datagram(i);
    EXPECT_TRUE(std::equal(want.begin(), want.end(), d.bytes.begin()));
    EXPECT_FALSE(ch.deliver(t, d));
  }
}

TEST(FaultChannel, LossRateIsWithinBinomialBoundsOfTheSetting) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    for (const double p : {0.01, 0.1, 0.5}) {
      FaultSettings f;
      f.loss = p;
      FaultChannel ch(f, {}, seed, 0);
      const std::vector<int64_t> got = pass(ch);
      expectBinomial(kN - static_cast<long>(got.size()), kN, p, "lost");
      EXPECT_EQ(ch.counters().lost, kN - static_cast<long>(got.size()));
      EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));  // loss alone keeps the order
    }
  }
}

TEST(FaultChannel, ReorderRateIsWithinBinomialBoundsOfTheSetting) {
  for (const uint64_t seed : {1u, 2u, 3u}) {
    for (const double p : {0.02, 0.2}) {
      FaultSettings f;
      f.reorder = p;
      f.loss = 0.05;
      FaultChannel ch(f, {}, seed, 1);
      const std::vector<int64_t> got = pass(ch);
      // Seen by the receiver: a datagram arriving after one sent later was held back, and it
      // arrives right after its successor.
      long held = 0;
      int64_t newest = -1;
      for (int64_t tag : got) {
        if (tag < newest) {
          ++held;
        }
        newest = std::max(newest, tag);
      }
      // A survivor is held with probability p when none is held: held ~ B(survivors - held, p).
      const long survivors = static_cast<long>(got.size()) + (ch.inTransit() > 0 ? 1 : 0);
      expectBinomial(held, survivors - held, p, "reordered");
      EXPECT_EQ(held + ch.inTransit(), ch.counters().reordered);
    }
  }
}

TEST(FaultChannel, DuplicationRateIsWithinBinomialBoundsAndTheCopyFollowsTheOriginal) {
  FaultSettings f;
  f.duplicate = 0.1;
  FaultChannel ch(f, {}, 5, 2);
  const std::vector<int64_t> got = pass(ch);
  long copies = 0;
  for (std::size_t i = 1; i < got.size(); ++i)
    if (got[i] == got[i - 1]) ++copies;
  expectBinomial(copies, kN, 0.1, "duplicated");
  EXPECT_EQ(static_cast<long>(got.size()), kN + copies);
}

TEST(FaultChannel, DelayAndJitterHoldEachDatagramWithinTheirBounds) {
  FaultSettings f;
  f.delay = 0.25;
  f.jitter = 0.1;
  FaultChannel ch(f, {}, 9, 3);
  Delivery d;
  int delivered = 0;
  for (int i = 0; i < 2000; ++i) {
    const double t = 0.01 * i;
    ch.enter(datagram(i), 16, t, i);
    while (ch.deliver(t, d)) {
      EXPECT_GE(d.t_due - d.t_in, 0.25 - 1e-12);
      EXPECT_LT(d.t_due - d.t_in, 0.35);
      EXPECT_LE(d.t_due, t + 1e-12);
      EXPECT_GT(d.t_due, t - 0.01 - 1e-12);  // delivered at the first chance
      ++delivered;
    }
  }
  EXPECT_GT(delivered, 2000 - 40);  // all but the last 0.35 s
}

TEST(FaultChannel, RotatedFieldsAreCaughtByTheChecksumExchangedFieldsAreNot) {
  FaultSettings f;
  f.swap = 1.0;
  for (const SwapKind kind : {SwapKind::Rotate, SwapKind::Exchange}) {
    f.swap_kind = kind;
    FaultChannel ch(f, {}, 11, 4);
    Delivery d;
    int parsed = 0;
    for (int i = 1; i <= 300; ++i) {
      ch.enter(datagram(i), 16, 0.1 * i, i);
      ASSERT_TRUE(ch.deliver(0.1 * i, d));
      EXPECT_TRUE(d.swapped);
      devices::Datagram got;
      std::copy(d.bytes.begin(), d.bytes.begin() + 16, got.begin());
      const auto tm = devices::parseTelemetry(got);
      if (tm) {
        ++parsed;
        // Exchanged: the same three values in another order.
        const float want[3] = {1e-3f * static_cast<float>(i), 0.5f, -0.25f};
        const float have[3] = {tm->position, tm->velocity, tm->torque};
        EXPECT_TRUE(std::is_permutation(want, want + 3, have));
        EXPECT_FALSE(std::equal(want, want + 3, have));  // but not in the sent order
      }
    }
    if (kind == SwapKind::Rotate)
      EXPECT_EQ(parsed, 0);
    else
      EXPECT_EQ(parsed, 300);  // the checksum is a sum: it cannot see an exchange
  }
}

TEST(FaultChannel, ASilentLinkDropsEverythingInsideItsWindowOnly) {
  FaultChannel ch(FaultSettings{}, {{1.0, 2.0}}, 1, 5);
  Delivery d;
  for (int i = 0; i < 30; ++i) {
    const double t = kPeriod * i;
    const Fate fate = ch.enter(datagram(i), 16, t, i);
    const bool inside = t >= 1.0 - 1e-9 && t < 2.0 - 1e-9;
    EXPECT_EQ(fate, inside ? Fate::Silenced : Fate::Passed) << t;
    EXPECT_EQ(ch.deliver(t, d), !inside);
  }
  EXPECT_EQ(ch.counters().silenced, 10);
}

TEST(FaultChannel, TheSameSeedGivesTheSameFates) {
  FaultSettings f;
  f.loss = 0.2;
  f.reorder = 0.1;
  f.duplicate = 0.05;
  f.jitter = 0.3;
  FaultChannel a(f, {}, 42, 6), b(f, {}, 42, 6), c(f, {}, 43, 6);
  const auto ga = pass(a), gb = pass(b), gc = pass(c);
  EXPECT_EQ(ga, gb);
  EXPECT_NE(ga, gc);
}

}  // namespace
}  // namespace fssim::twin
