// The command plan's closed forms against numerical integration, and the ground station's
// per-tick mean velocities summing to each segment's displacement exactly.
#include "fssim/scenario/command_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fssim {
namespace {

// Composite Simpson on [a, b] with `n` (even) intervals.
template <class F>
double simpson(F f, double a, double b, int n) {
  const double h = (b - a) / n;
  double s = f(a) + f(b);
  for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * f(a + i * h);
  return s * h / 3.0;
}

std::vector<VelocitySegment> sampleSegments() {
  std::vector<VelocitySegment> v;
  VelocitySegment c;
  c.t0 = 0.3;
  c.t1 = 2.05;
  c.profile = VelocityProfile::Constant;
  c.v = 0.21;
  v.push_back(c);
  VelocitySegment r = c;
  r.profile = VelocityProfile::Ramp;
  r.v = -0.1;
  r.v_end = 0.35;
  v.push_back(r);
  VelocitySegment cs = c;
  cs.profile = VelocityProfile::Cosine;
  cs.v = -0.4;
  v.push_back(cs);
  VelocitySegment tz = c;
  tz.profile = VelocityProfile::Trapezoid;
  tz.v = 0.3;
  tz.ramp_time = 0.4;
  v.push_back(tz);
  return v;
}

TEST(VelocitySegment, DisplacementIsTheIntegralOfTheVelocity) {
  // Simpson on piecewise-smooth integrands: split at the trapezoid's corners.
  constexpr double kQuadTol = 1e-12;
  for (const VelocitySegment& s : sampleSegments()) {
    for (double t : {0.0, 0.5, 0.71, 1.3, 1.9, 2.05, 3.0}) {
      const double te = std::clamp(t, s.t0, s.t1);
      double expected = 0.0;
      std::vector<double> knots = {s.t0};
      if (s.profile == VelocityProfile::Trapezoid) {
        knots.push_back(s.t0 + s.ramp_time);
        knots.push_back(s.t1 - s.ramp_time);
      }
      knots.push_back(s.t1);
      for (std::size_t k = 1; k < knots.size(); ++k) {
        const double a = knots[k - 1], b = std::min(knots[k], te);
        // velocity() is defined on [t0, t1): evaluate the end point as a left limit.
        const double last = std::nextafter(s.t1, s.t0);
        if (b > a)
          expected += simpson([&](double x) { return s.velocity(std::min(x, last)); }, a, b, 2000);
      }
      EXPECT_NEAR(s.displacement(t), expected, kQuadTol)
          << "profile " << static_cast<int>(s.profile) << " at t = " << t;
    }
  }
}

TEST(VelocitySegment, ProfilesStartAndEndAtRestWhereTheyShould) {
  const auto segs = sampleSegments();
  const VelocitySegment& cs = segs[2];
  const VelocitySegment& tz = segs[3];
  constexpr double kTol = 1e-15;
  EXPECT_NEAR(cs.velocity(cs.t0), 0.0, kTol);
  EXPECT_NEAR(cs.velocity(cs.t0 + cs.duration() / 2), cs.v, kTol);
  EXPECT_NEAR(tz.velocity(tz.t0), 0.0, kTol);
  EXPECT_NEAR(tz.velocity(tz.t0 + 1.0), tz.v, kTol);
  // Trapezoid area: v (T - ramp_time).
  EXPECT_NEAR(tz.total(), tz.v * (tz.duration() - tz.ramp_time), 1e-15);
}

TEST(CommandPlan, TickMeansReproduceThePlannedDisplacementExactly) {
  // Segments that start and end between ticks: the per-tick means still sum to the total.
  auto segs = sampleSegments();
  std::vector<VelocitySegment> plan_segs;
  double t = 0.05;
  for (auto s : segs) {
    s.link = 0;
    s.t1 = t + s.duration();
    s.t0 = t;
    t = s.t1 + 0.37;
    plan_segs.push_back(s);
  }
  const CommandPlan plan(1, plan_segs, {});
  const double h = 0.1;
  double sum = 0.0, total = 0.0;
  for (const auto& s : plan_segs) total += s.total();
  for (int k = 0; k * h < plan.end() + h; ++k) sum += plan.meanVelocity(0, k * h, (k + 1) * h) * h;
  constexpr double kSumTol = 1e-14;
  EXPECT_NEAR(sum, total, kSumTol);
  EXPECT_FALSE(plan.commanded(0, plan.end(), plan.end() + 1.0));
  EXPECT_TRUE(plan.commanded(0, 0.0, 0.1));
}

TEST(CommandPlan, TargetLoopIsProportionalAndClamped) {
  PositionTarget g;
  g.link = 1;
  g.t0 = 1.0;
  g.t1 = 3.0;
  g.q_target = 0.5;
  g.gain = 2.0;
  g.max_speed = 0.3;
  const CommandPlan plan(2, {}, {g});
  constexpr double kTol = 1e-15;
  EXPECT_NEAR(groundStationCommand(plan, 1, 1.5, 0.1, 0.45), 2.0 * 0.05, kTol);
  EXPECT_NEAR(groundStationCommand(plan, 1, 1.5, 0.1, 0.0), 0.3, kTol);
  EXPECT_NEAR(groundStationCommand(plan, 1, 1.5, 0.1, 1.0), -0.3, kTol);
  EXPECT_EQ(groundStationCommand(plan, 1, 3.0, 0.1, 0.0), 0.0);  // after its end
  EXPECT_EQ(groundStationCommand(plan, 0, 1.5, 0.1, 0.0), 0.0);  // another link
}

}  // namespace
}  // namespace fssim
