// The telemetry checksum as documented (docs/TWIN.md, docs/DEVICES.md) is the encoder's, bit for
// bit, over many seeded datagrams: the firmware's float32 arithmetic
// 100 - (tau*100 + p*100 + v*100), each operation rounded to float32 in that order. The shorter
// form 100 - 100 (tau + p + v) rounds differently in a few percent of them. Every encoded
// datagram closes within the documented accept tolerance.
#include "fssim/devices/telemetry.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <limits>
#include <random>

#include "support/paths.hpp"

namespace fssim::devices {
namespace {

// The documented arithmetic, one float32 rounding per operation (no contraction: each step is
// stored in a float).
float documentedChecksum(float p, float v, float tau) {
  const float a = tau * 100.0f;
  const float b = p * 100.0f;
  const float c = v * 100.0f;
  const float ab = a + b;
  const float abc = ab + c;
  return 100.0f - abc;
}

float shortForm(float p, float v, float tau) {
  const float s = tau + p;
  const float t = s + v;
  const float h = 100.0f * t;
  return 100.0f - h;
}

float fieldOf(const Datagram& d, int i) {
  return decodeCommand({d[4 * i], d[4 * i + 1], d[4 * i + 2], d[4 * i + 3]});
}

TEST(TelemetryChecksum, DocumentedArithmeticIsTheEncodersBitForBit) {
  constexpr int kCases = 200000;
  std::mt19937_64 rng(20160426);
  // The links' ranges: joint travel, the driver's velocity limit, the sensor's torques.
  std::uniform_real_distribution<float> pos(-1.6f, 1.6f), vel(-21.0f, 21.0f), tau(-3.0f, 3.0f);
  int short_form_differs = 0;
  for (int i = 0; i < kCases; ++i) {
    const float p = pos(rng), v = vel(rng), t = tau(rng);
    const Datagram d = encodeTelemetry(p, v, t);
    const float c = fieldOf(d, 3);
    ASSERT_EQ(std::bit_cast<uint32_t>(c), std::bit_cast<uint32_t>(documentedChecksum(p, v, t)))
        << "p " << p << " v " << v << " tau " << t;
    ASSERT_TRUE(parseTelemetry(d).has_value()) << "p " << p << " v " << v << " tau " << t;
    // The documented accept test: |c + 100 (p + v + tau) - 100| <= 16 eps_f32 max(100, 100 (|p|
    // + |v| + |tau|), |c|), in double.
    const double closing =
        static_cast<double>(c) + 100.0 * (double{p} + double{v} + double{t}) - 100.0;
    const double big = std::max({100.0, 100.0 * (std::fabs(p) + std::fabs(v) + std::fabs(t)),
                                 std::fabs(static_cast<double>(c))});
    EXPECT_LE(std::fabs(closing), 16.0 * std::numeric_limits<float>::epsilon() * big);
    if (std::bit_cast<uint32_t>(c) != std::bit_cast<uint32_t>(shortForm(p, v, t)))
      ++short_form_differs;
  }
  // The observation (13 of 260): the short form is not the firmware's.
  EXPECT_GT(short_form_differs, kCases / 100);
}

TEST(TelemetryChecksum, TheDocsGiveTheFirmwaresArithmetic) {
  for (const char* doc : {"docs/TWIN.md", "docs/DEVICES.md"}) {
    const std::string text = test::readText(test::sourceDir() / doc);
    EXPECT_NE(text.find("100 - (tau*100 + p*100 + v*100)"), std::string::npos) << doc;
    EXPECT_EQ(text.find("100 - 100 (torque + position + velocity)"), std::string::npos) << doc;
    EXPECT_EQ(text.find("100 - 100 (torque +\nposition + velocity)"), std::string::npos) << doc;
  }
}

}  // namespace
}  // namespace fssim::devices
