// Events drawn from the recorded rows: plumes exactly while a thruster fires (pixels in the
// plume's region differ from the frame without firing, and do not otherwise), sized by
// thrust; a pad off the table marked; the joint-limit rule marked on its joint for a while.
// Informative still times and contact sheets.
#include <gtest/gtest.h>

#include <cmath>
#include <initializer_list>

#include "fssim/render/image.hpp"
#include "fssim/render/render_job.hpp"
#include "fssim/render/still_times.hpp"
#include "render/render_fixture.hpp"
#include "support/mujoco_guard.hpp"

namespace fssim {
namespace {

using test::MujocoWarningGuard;

// A frame counts as showing the plume when the region's mean |difference| exceeds this [0-255].
constexpr double kMinPlumeContrast = 12.0;
constexpr int kW = 240, kH = 180;

const Testbed& actuatedTestbed() {
  static const Testbed tb = loadTestbed(FSSIM_SOURCE_DIR "/models/fss_marsman_actuated.yaml");
  return tb;
}

// Rows every 0.1 s over [0, 3] s, the base at rest at the origin; thruster 0 fires at `thrust`
// [N] for 1 <= t < 2 s, the others never.
StateTable firingTable(const Testbed& tb, double thrust) {
  StateTable s;
  s.source = "firing.csv";
  for (const auto& L : tb.links) s.links.push_back(L.name);
  for (const auto& th : tb.base.actuators.thrusters.units) s.thrusters.push_back(th.name);
  for (int i = 0; i <= 30; ++i) {
    const double t = 0.1 * i;
    s.t.push_back(t);
    s.base.push_back({0, 0, tb.base.com_height, 1, 0, 0, 0});
    for (std::size_t k = 0; k < s.links.size(); ++k) s.q.push_back(0.0);
    for (std::size_t k = 0; k < s.thrusters.size(); ++k)
      s.thrust.push_back(k == 0 && t >= 1.0 - 1e-9 && t < 2.0 - 1e-9 ? thrust : 0.0);
  }
  return s;
}

RenderRequest stillRequest() {
  RenderRequest req;
  req.kind = RenderKind::Still;
  req.name = "plume";
  req.width = kW;
  req.height = kH;
  req.camera = CameraSpec::named("oblique");
  req.overlays.time = req.overlays.base_trail = req.overlays.ee_trail = false;
  return req;
}

// A segmentation renderer of the oblique camera at the tests' size, and a state posed at t.
struct Segmented {
  Renderer r;
  MjDataPtr d;
  Segmented(const CompiledModel& cm, const StateTable& s, double t)
      : r(cm, options()), d(mj_makeData(cm.mj())) {
    StatePoser(cm, s).poseAt(t, d.get());
  }
  static RenderOptions options() {
    RenderOptions ro;
    ro.width = kW;
    ro.height = kH;
    ro.camera = CameraSpec::named("oblique");
    ro.segmentation = true;
    return ro;
  }
};

// Indices of the pixels that differ between a and b.
std::vector<std::size_t> changedPixels(const Image& a, const Image& b) {
  std::vector<std::size_t> px;
  for (std::size_t i = 0; i < a.rgb.size() / 3; ++i)
    if (!std::equal(a.rgb.begin() + 3 * i, a.rgb.begin() + 3 * i + 3, b.rgb.begin() + 3 * i))
      px.push_back(i);
  return px;
}

// Pixels whose segmentation differs with and without firing: where the plume is in front.
std::vector<std::size_t> plumeRegion(const CompiledModel& cm, const StateTable& s) {
  Segmented seg(cm, s, 1.5);
  Renderer& r = seg.r;
  const MjDataPtr& d = seg.d;
  std::vector<double> on(s.thrusters.size(), 0.0), off = on;
  on[0] = s.thrustAt(15, 0);
  FrameOverlay a, b;
  a.thrust = on;
  b.thrust = off;
  return changedPixels(r.renderFrame(d.get(), a), r.renderFrame(d.get(), b));
}

double meanDiff(const Image& a, const Image& b, const std::vector<std::size_t>& px) {
  double sum = 0;
  for (std::size_t i : px)
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a.rgb[3 * i + c]) - int(b.rgb[3 * i + c]));
  return px.empty() ? 0.0 : sum / (3.0 * px.size());
}

TEST(Events, PlumeIsDrawnExactlyWhileTheThrusterFires) {
  MujocoWarningGuard guard;
  const Testbed& tb = actuatedTestbed();
  ASSERT_GE(tb.base.actuators.thrusters.count(), 1);
  const test::TestModel m = test::compile(tb, ModelOptions{BearingModel::Ideal});
  const double force = tb.base.actuators.thrusters.force;
  const StateTable s = firingTable(tb, force);
  const std::vector<std::size_t> region = plumeRegion(*m, s);
  ASSERT_GT(region.size(), 20u) << "the plume covers too few pixels from the oblique camera";
  RenderJobOptions jo;
  jo.progress = false;
  const RenderRequest req = stillRequest();
  const Image before = renderStill(*m, s, req, 0.5, jo);
  const Image firing = renderStill(*m, s, req, 1.5, jo);
  const Image after = renderStill(*m, s, req, 2.5, jo);
  EXPECT_GT(meanDiff(firing, before, region), kMinPlumeContrast);
  EXPECT_GT(meanDiff(firing, after, region), kMinPlumeContrast);
  EXPECT_EQ(meanDiff(before, after, region), 0.0);
  // Sized by thrust: half the thrust covers fewer pixels.
  const std::vector<std::size_t> half = plumeRegion(*m, firingTable(tb, 0.5 * force));
  EXPECT_LT(half.size(), region.size());
  EXPECT_GT(half.size(), 0u);
}

TEST(Events, PadOffTheTableIsMarked) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  RenderOptions ro;
  ro.width = kW;
  ro.height = kH;
  ro.camera = CameraSpec::named("top");
  ro.segmentation = true;
  Renderer with(*m, ro);
  ro.overlays.events = false;
  Renderer without(*m, ro);
  MjDataPtr d(mj_makeData(m.get()));
  // Pixels where the events change the segmentation: the pad markers.
  auto markedAt = [&](double x) {
    d->qpos[m->jnt_qposadr[mj_name2id(m.get(), mjOBJ_JOINT, "base_x")]] = x;
    mj_forward(m.get(), d.get());
    const Image a = with.renderFrame(d.get(), FrameOverlay{});
    const Image b = without.renderFrame(d.get(), FrameOverlay{});
    int n = 0;
    for (std::size_t i = 0; i < a.rgb.size(); i += 3)
      n += !std::equal(a.rgb.begin() + i, a.rgb.begin() + i + 3, b.rgb.begin() + i);
    return n;
  };
  const double half_x = 0.5 * test::nominalTestbed().table_size.x();
  EXPECT_EQ(markedAt(0.0), 0);
  EXPECT_GT(markedAt(half_x), 0);  // base CoM on the edge: its outer pads are past it
}

// Pixels whose segmentation changes when a link's joint is marked (the rule's ball), for each
// of `links` (one renderer for all).
std::vector<std::vector<std::size_t>> ruleRegions(const CompiledModel& cm, const StateTable& s,
                                                  std::initializer_list<int> links) {
  Segmented seg(cm, s, 0.0);
  Renderer& r = seg.r;
  const MjDataPtr& d = seg.d;
  const Image plain = r.renderFrame(d.get(), FrameOverlay{});
  std::vector<std::vector<std::size_t>> out;
  for (int link : links) {
    std::vector<std::uint8_t> on(s.links.size(), 0);
    on[static_cast<std::size_t>(link)] = 1;
    FrameOverlay a;
    a.rule_marks = on;
    out.push_back(changedPixels(r.renderFrame(d.get(), a), plain));
  }
  return out;
}

// The firmware's 85 deg rule refuses link C's command at t = 1 s: a ball over joint C from
// then until kRuleMarkSeconds later, nowhere else and at no other time.
TEST(Events, TheJointLimitRuleIsMarkedOnItsJointForAShortTime) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  const StateTable s = firingTable(test::nominalTestbed(), 0.0);
  constexpr int kLink = 2;
  const auto regions = ruleRegions(*m, s, {kLink, 0});
  const std::vector<std::size_t>& region = regions[0];
  ASSERT_GT(region.size(), 20u) << "the rule's ball covers too few pixels";
  EXPECT_NE(regions[1], region);  // drawn on the joint it names
  const devices::CommandEvent refused{kLink, devices::CommandEvent::Kind::Refused, -1, 1.0, 0.2f};
  test::ScratchDir dir("rule");
  RenderJobOptions jo = test::quietJob(dir);
  jo.rule_events = std::span<const devices::CommandEvent>(&refused, 1);
  RenderRequest req = stillRequest();
  const double t[3] = {0.9, 1.0 + 0.8 * kRuleMarkSeconds, 1.0 + 1.2 * kRuleMarkSeconds};
  req.times.assign(t, t + 3);
  ASSERT_EQ(runRenderRequest(*m, s, req, jo).files.size(), 3u);  // one renderer, three stills
  auto still = [&](double ti) { return readPng(dir.path() / stillFileName(req.name, ti)); };
  const Image before = still(t[0]), marked = still(t[1]), after = still(t[2]);
  EXPECT_GT(meanDiff(marked, before, region), kMinPlumeContrast);
  EXPECT_GT(meanDiff(marked, after, region), kMinPlumeContrast);
  EXPECT_EQ(meanDiff(before, after, region), 0.0);
}

// Joint A out 0 -> 0.5 rad over [1, 2] s, held, back over [3, 4] s; run ends at 5 s.
StateTable outAndBack() {
  StateTable s;
  s.source = "moves.csv";
  s.links = {"A", "B"};
  for (int i = 0; i <= 50; ++i) {
    const double t = 0.1 * i;
    const double qa = t < 1 ? 0 : t < 2 ? 0.5 * (t - 1) : t < 3 ? 0.5 : t < 4 ? 0.5 * (4 - t) : 0;
    s.t.push_back(t);
    s.base.push_back({0.01 * t, 0, 0.25, 1, 0, 0, 0});
    s.q.push_back(qa);
    s.q.push_back(0.0);
  }
  return s;
}

TEST(StillTimes, EachManeuversPeakAndEndAndTheRunsEnd) {
  const StateTable s = outAndBack();
  const std::vector<Maneuver> mv = findManeuvers(s);
  ASSERT_EQ(mv.size(), 2u);  // the 1 s hold splits them (longer than kManeuverGap)
  EXPECT_NEAR(mv[0].t_begin, 1.0, 1e-9);
  EXPECT_NEAR(mv[0].t_end, 2.0, 1e-9);
  EXPECT_NEAR(mv[0].t_peak, 2.0, 1e-9);
  EXPECT_NEAR(mv[0].peak, 0.5, 1e-9);
  EXPECT_NEAR(mv[1].t_end, 4.0, 1e-9);
  const std::vector<double> t = informativeTimes(s);
  ASSERT_EQ(t.size(), 4u);
  EXPECT_NEAR(t[0], 2.0, 1e-9);  // largest excursion = end of the first maneuver
  EXPECT_NEAR(t[1], 3.0, 1e-9);  // the second maneuver starts at its largest excursion
  EXPECT_NEAR(t[2], 4.0, 1e-9);
  EXPECT_NEAR(t[3], 5.0, 1e-9);  // the run's end
}

TEST(StillTimes, WithoutJointMotionTheBasesLargestExcursion) {
  StateTable s = outAndBack();
  std::fill(s.q.begin(), s.q.end(), 0.0);
  for (std::size_t i = 0; i < s.t.size(); ++i) s.base[i][0] = 0.1 * std::sin(0.5 * s.t[i]);
  const std::vector<double> t = informativeTimes(s);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(t[0], 3.1, 1e-9);  // the row nearest pi s
  EXPECT_NEAR(t[1], 5.0, 1e-9);
}

// A base drifting away to the run's end (no joint moving), and a joint moving up to the run's
// end: the largest excursion is the end; the maneuver's middle row is a second still.
TEST(StillTimes, AManeuverStillGoingAtTheEndAlsoShowsItsMiddle) {
  StateTable drift = outAndBack();
  std::fill(drift.q.begin(), drift.q.end(), 0.0);  // the base drifts 0.01 m/s (outAndBack)
  EXPECT_EQ(informativeTimes(drift), (std::vector<double>{drift.t[25], 5.0}));
  StateTable tracking = outAndBack();
  for (std::size_t i = 0; i < tracking.t.size(); ++i) tracking.q[2 * i] = 0.2 * tracking.t[i];
  const std::vector<Maneuver> mv = findManeuvers(tracking);
  ASSERT_EQ(mv.size(), 1u);
  EXPECT_NEAR(mv[0].t_peak, 5.0, 1e-9);
  EXPECT_EQ(informativeTimes(tracking), (std::vector<double>{tracking.t[25], 5.0}));
}

TEST(ContactSheet, TilesTheRunsFramesIntoOnePng) {
  MujocoWarningGuard guard;
  const test::TestModel m = test::nominalModel();
  const StateTable s = parseStateCsv(test::syntheticStatesCsv(41, 0.1), "synthetic.csv");
  test::ScratchDir dir("sheet");
  RenderRequest req;
  req.kind = RenderKind::Sheet;
  req.name = "sheet";
  req.frames = 6;
  req.columns = 3;
  req.width = 240;
  req.height = 120;
  req.camera = CameraSpec::named("top");
  RenderJobOptions jo;
  jo.out_dir = dir.path();
  jo.progress = false;
  const RenderResult r = runRenderRequest(*m, s, req, jo);
  ASSERT_EQ(r.files.size(), 1u);
  EXPECT_EQ(r.frames, 6);
  const Image img = readPng(dir.path() / "sheet.png");
  ASSERT_EQ(img.width, 240);
  ASSERT_EQ(img.height, 120);
  // Tile k shows the frame at t_k = 4 k / 5 s: the first and the last differ (the arm moved).
  auto tile = [&](int k) {
    std::vector<std::uint8_t> px;
    const int x0 = (k % 3) * 80, y0 = (k / 3) * 60;
    for (int y = 0; y < 60; ++y)
      px.insert(px.end(), img.pixel(x0, y0 + y), img.pixel(x0, y0 + y) + 80 * 3);
    return px;
  };
  EXPECT_NE(tile(0), tile(5));
  EXPECT_EQ(evenTimes(0.0, 4.0, 6).back(), 4.0);
}

}  // namespace
}  // namespace fssim
