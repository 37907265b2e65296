// The viewer page in a real browser (headless Chromium through chromedriver): it loads without
// console errors, draws the scene and the plots, puts the base where its recorded pose projects,
// the slider moves the plot cursors and a click on a plot moves time there; a page whose embedded
// data is broken says what is wrong instead of drawing; the live page of a LiveServer fed by a
// Simulation stepped here draws the newest state as it is published, and the plumes and rule
// marks of an actuated run as the static page does. Skipped, saying so, when
// chromium or chromedriver is not installed.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <set>

#include "fssim/render/render_job.hpp"
#include "fssim/render/state_csv.hpp"
#include "render/scene_decor.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/view/live_server.hpp"
#include "fssim/view/page.hpp"
#include "support/mujoco_guard.hpp"
#include "view/data_json.hpp"
#include "view/twin_loop.hpp"
#include "view/view_fixture.hpp"
#include "view/webdriver.hpp"

namespace fssim::view {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The base's silhouette centroid vs the projection of its CoM: the top camera looks straight
// down, so the box's visible sides shift the centroid well under a pixel (0.5 px seen here);
// the silhouette's edge pixels are whole.
constexpr double kProjectionTolPx = 2.0;
// A cursor is placed with sub-pixel CSS transforms; a click lands on a whole pixel.
constexpr double kCursorTolPx = 1.5;

struct Fixture {
  test::TempDir dir{"view_browser"};
  std::unique_ptr<test::Browser> browser;
  fs::path page, bad_page;
};
Fixture* fx = nullptr;

void writePage(const fs::path& run, const fs::path& out) {
  ViewStats st;
  writeFileAtomic(out, buildPage(loadRunFolder(run), {}, loadPageAssets(), &st));
}

class BrowserTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!test::haveChromium()) return;
    fx = new Fixture;
    const fs::path run = fx->dir.path() / "run";
    test::writeRun(run, 8.0);
    fx->page = fx->dir.path() / "view.html";
    writePage(run, fx->page);
    // The same run's page with broken data (only a test makes one: fssim view checks the files
    // it reads): the time of frame 5 before that of frame 4.
    ViewStats st;
    nlohmann::ordered_json data = viewData(loadRunFolder(run), {}, &st);
    std::vector<double> t = loadStateCsv(run / "state.csv").t;
    std::swap(t[4], t[5]);
    data["frames"]["t"] = f64(t);
    fx->bad_page = fx->dir.path() / "bad.html";
    writeFileAtomic(fx->bad_page, renderPage(data, loadPageAssets()));
    fx->browser = std::make_unique<test::Browser>(fx->dir.path() / "profile", 1280, 720);
    fx->browser->setScriptTimeout(30000);
  }
  static void TearDownTestSuite() {
    delete fx;
    fx = nullptr;
  }
  void SetUp() override {
    // CI (FSSIM_REQUIRE_SERVICES=1, set by .ci/run) installs the browser: a skip there is a failure.
    if (!test::haveChromium() && std::getenv("FSSIM_REQUIRE_SERVICES") != nullptr)
      FAIL() << test::kChromium << " or " << test::kChromedriver
             << " not installed, and FSSIM_REQUIRE_SERVICES is set";
    if (!test::haveChromium())
      GTEST_SKIP() << "browser tests skipped: " << test::kChromium << " or " << test::kChromedriver
                   << " not installed (Debian packages chromium, chromium-driver)";
    ASSERT_TRUE(fx && fx->browser) << "the browser did not start (see SetUpTestSuite)";
  }
  test::Browser& b() { return *fx->browser; }
  void openPage(const fs::path& p) {
    b().open("file://" + p.string());
    ASSERT_TRUE(b().waitFor("window.fssimViewer && window.fssimViewer.ready", 30));
  }
  // Saves a screenshot for docs/ when FSSIM_VIEW_SHOTS names a folder.
  Image shot(const std::string& name) {
    const fs::path f = fx->dir.path() / (name + ".png");
    Image img = b().screenshot(f);
    if (const char* d = std::getenv("FSSIM_VIEW_SHOTS"))
      fs::copy_file(f, fs::path(d) / (name + ".png"), fs::copy_options::overwrite_existing);
    return img;
  }
};

// Distinct colours (4 bits per channel) in a rectangle of an image.
int colours(const Image& img, int x0, int y0, int w, int h) {
  std::set<int> c;
  for (int y = std::max(0, y0); y < std::min(img.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x0 + w); ++x) {
      const auto* p = img.pixel(x, y);
      c.insert((p[0] >> 4) << 8 | (p[1] >> 4) << 4 | (p[2] >> 4));
    }
  return static_cast<int>(c.size());
}

TEST_F(BrowserTest, LoadsWithoutErrorsAndDrawsSceneAndPlots) {
  openPage(fx->page);
  EXPECT_TRUE(b().run("return window.fssimViewer.error === undefined;").get<bool>());
  b().run("fssimViewer.seek(6.0);");
  const Image img = shot("viewer_oblique");
  for (const json& e : b().consoleLog()) EXPECT_NE(e.value("level", ""), "SEVERE") << e.dump();
  const json cam = b().run("return fssimViewer.camera();");
  const auto r = cam["rect"];
  EXPECT_GT(colours(img, r[0].get<int>(), r[1].get<int>(), r[2].get<int>(), r[3].get<int>()), 40);
  const json plots = b().run("return fssimViewer.cursors();");
  ASSERT_GE(plots.size(), 6u);  // base, joints, torques, momentum, telemetry...
  for (const json& p : plots) {
    const auto pr = p["rect"];
    if (pr[1].get<double>() + pr[3].get<double>() > img.height) continue;  // below the fold
    EXPECT_GT(colours(img, pr[0].get<int>(), pr[1].get<int>(), pr[2].get<int>(), pr[3].get<int>()),
              4)
        << p["id"];
  }
}

// Centroid of the pixels that differ between two screenshots.
std::array<double, 2> diffCentroid(const Image& a, const Image& c, int* count) {
  double sx = 0, sy = 0;
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const auto *p = a.pixel(x, y), *q = c.pixel(x, y);
      if (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 24) {
        sx += x;
        sy += y;
        ++n;
      }
    }
  *count = n;
  return {n ? sx / n + 0.5 : -1, n ? sy / n + 0.5 : -1};  // pixel centres
}

// Viewport pixel of world point p: three.js matrices (column-major), canvas rectangle.
std::array<double, 2> project(const json& cam, const Eigen::Vector3d& p) {
  Eigen::Matrix4d P, V;
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r) {
      P(r, c) = cam["projection"][c * 4 + r].get<double>();
      V(r, c) = cam["view"][c * 4 + r].get<double>();
    }
  const Eigen::Vector4d clip = P * V * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
  const auto& r = cam["rect"];
  return {r[0].get<double>() + 0.5 * (nx + 1) * r[2].get<double>(),
          r[1].get<double>() + 0.5 * (1 - ny) * r[3].get<double>()};
}

TEST_F(BrowserTest, BaseIsWhereItsRecordedPoseProjects) {
  openPage(fx->page);
  const StateTable st = loadStateCsv(fx->dir.path() / "run" / "state.csv");
  b().run("fssimViewer.setCamera('top');");
  std::array<double, 2> seen[2];
  const double times[2] = {0.5, 7.5};
  for (int k = 0; k < 2; ++k) {
    b().run("fssimViewer.seek(arguments[0]);", {times[k]});
    const Image with = b().screenshot(fx->dir.path() / "with.png");
    b().run("fssimViewer.setBodyVisible('base', false);");
    const Image without = b().screenshot(fx->dir.path() / "without.png");
    b().run("fssimViewer.setBodyVisible('base', true);");
    int n = 0;
    seen[k] = diffCentroid(with, without, &n);
    ASSERT_GT(n, 200) << "the base is not drawn at t = " << times[k];
    const json cam = b().run("return fssimViewer.camera();");
    const auto expect = project(cam, interpolateBasePose(st, times[k]).p_I_B);
    EXPECT_NEAR(seen[k][0], expect[0], kProjectionTolPx) << "t = " << times[k];
    EXPECT_NEAR(seen[k][1], expect[1], kProjectionTolPx) << "t = " << times[k];
  }
}

TEST_F(BrowserTest, SliderMovesTheCursorsAndAClickOnAPlotMovesTime) {
  openPage(fx->page);
  const json span = b().run("return fssimViewer.span();");
  const json before = b().run("return fssimViewer.cursors();");
  b().run(
      "var s = document.getElementById('slider'); s.value = 700;"
      "s.dispatchEvent(new Event('input'));");
  const double t = b().run("return fssimViewer.time();").get<double>();
  const double t0 = span[0].get<double>(), t1 = span[1].get<double>();
  EXPECT_NEAR(t, t0 + 0.7 * (t1 - t0), 1e-9);
  const json after = b().run("return fssimViewer.cursors();");
  ASSERT_EQ(after.size(), before.size());
  for (std::size_t i = 0; i < after.size(); ++i) {
    EXPECT_GT(after[i]["cursorX"].get<double>(), before[i]["cursorX"].get<double>() + 20);
    EXPECT_NEAR(after[i]["cursorX"].get<double>(), after[i]["expectedX"].get<double>(), 0.05);
  }
  // Click a quarter of the way across the first plot: its cursor comes to the click.
  const auto r = after[0]["rect"];
  const int x = static_cast<int>(r[0].get<double>() + 0.25 * r[2].get<double>());
  const int y = static_cast<int>(r[1].get<double>() + 0.5 * r[3].get<double>());
  b().click(x, y);
  const json c = b().run("return fssimViewer.cursors();");
  EXPECT_LT(b().run("return fssimViewer.time();").get<double>(), t);
  EXPECT_NEAR(r[0].get<double>() + c[0]["cursorX"].get<double>(), x + 0.5, kCursorTolPx);
}

TEST_F(BrowserTest, BrokenDataIsReportedOnThePageNotDrawn) {
  openPage(fx->bad_page);
  const std::string err = b().run("return window.fssimViewer.error;").get<std::string>();
  EXPECT_THAT(err, ::testing::HasSubstr("frames.t: time goes backwards at sample 5"));
  EXPECT_FALSE(b().run("return document.getElementById('error-banner').hidden;").get<bool>());
  EXPECT_THAT(
      b().run("return document.getElementById('error-banner').textContent;").get<std::string>(),
      ::testing::HasSubstr("time goes backwards at sample 5"));
  // Nothing drawn: no plot, the controls off; the summary is still shown.
  EXPECT_EQ(b().run("return document.querySelectorAll('#plots .plot').length;").get<int>(), 0);
  EXPECT_TRUE(b().run("return document.getElementById('slider').disabled;").get<bool>());
  EXPECT_GT(b().run("return document.querySelectorAll('#summary-body td').length;").get<int>(), 10);
  for (const json& e : b().consoleLog()) EXPECT_NE(e.value("level", ""), "SEVERE") << e.dump();
  shot("viewer_error");
}

TEST_F(BrowserTest, PageChecksItsOwnData) {
  openPage(fx->page);
  // A frame set whose time goes backwards, and one with a non-unit quaternion.
  const json r = b().run(
      "var v = fssimViewer.validate;"
      "var scene = {cameras: []};"
      "var f = {t: new Float64Array([0, 0.2, 0.1]), bodies: [1], sites: [],"
      "  pose: new Float32Array(21).fill(0), site_pos: new Float32Array(0),"
      "  camera_pose: new Float32Array(0), ghost: null};"
      "for (var i = 0; i < 3; ++i) f.pose[7 * i + 3] = 1;"
      "var a = v.frames(f, scene);"
      "f.t = new Float64Array([0, 0.1, 0.2]); f.pose[10] = 2;"
      "return [a, v.frames(f, scene)];");
  EXPECT_THAT(r[0].get<std::string>(), ::testing::HasSubstr("time goes backwards at sample 2"));
  EXPECT_THAT(r[1].get<std::string>(), ::testing::HasSubstr("quaternion 1 has norm"));
}

// Pixels that differ between two images inside a rectangle.
int changedPixels(const Image& a, const Image& c, const json& r) {
  int n = 0;
  for (int y = r[1].get<int>(); y < r[1].get<int>() + r[3].get<int>() && y < a.height; ++y)
    for (int x = r[0].get<int>(); x < r[0].get<int>() + r[2].get<int>() && x < a.width; ++x) {
      const auto *p = a.pixel(x, y), *q = c.pixel(x, y);
      if (std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 24) ++n;
    }
  return n;
}

// The plumes the page draws at every row of `s` (fssimViewer.plumes at the row's time): on
// exactly the thrusters whose recorded thrust is above zero, as long as the renders draw them
// (kPlumeMetersPerNewton N^-1 m). `t_fire`: the first firing row's time; `t_idle`: the first
// idle row's after the first row.
void expectPlumesAsRecorded(test::Browser& b, const StateTable& s, double* t_fire, double* t_idle) {
  std::vector<double> times(s.t.begin(), s.t.end());
  const json shown =
      b.run("return arguments[0].map(function (t) { return fssimViewer.plumes(t); });", {times});
  ASSERT_EQ(shown.size(), times.size());
  int firing = 0, idle = 0;
  *t_fire = *t_idle = -1;
  for (int r = 0; r < s.rows(); ++r) {
    std::map<std::string, double> want, got;
    for (std::size_t k = 0; k < s.thrusters.size(); ++k)
      if (s.thrustAt(r, static_cast<int>(k)) > 0)
        want[s.thrusters[k]] = render_detail::kPlumeMetersPerNewton *
                               static_cast<float>(s.thrustAt(r, static_cast<int>(k)));
    for (const json& p : shown[static_cast<std::size_t>(r)])
      got[p["name"].get<std::string>()] = p["length"].get<double>();
    ASSERT_EQ(got.size(), want.size()) << "t = " << s.t[r];
    for (const auto& [name, len] : want) {
      ASSERT_TRUE(got.count(name)) << name << " at t = " << s.t[r];
      EXPECT_NEAR(got[name], len, 1e-9) << name << " at t = " << s.t[r];
    }
    if (want.empty()) {
      ++idle;
      if (*t_idle < 0 && r > 0) *t_idle = s.t[r];
    } else {
      ++firing;
      if (*t_fire < 0) *t_fire = s.t[r];
    }
  }
  ASSERT_GT(firing, 0);
  ASSERT_GT(idle, 0);
}

// On screen (oblique camera): pixels change when the plumes are hidden at t_fire, none at t_idle.
void expectPlumesOnScreen(test::Browser& b, const fs::path& dir, double t_fire, double t_idle) {
  b.run("fssimViewer.setCamera('oblique');");
  const json cam = b.run("return fssimViewer.camera();");
  for (const double t : {t_fire, t_idle}) {
    b.run("fssimViewer.seek(arguments[0]);", {t});
    const Image with = b.screenshot(dir / "plume_on.png");
    b.run("fssimViewer.setPlumesVisible(false);");
    const Image without = b.screenshot(dir / "plume_off.png");
    b.run("fssimViewer.setPlumesVisible(true);");
    if (t == t_fire)
      EXPECT_GT(changedPixels(with, without, cam["rect"]), 20) << "t = " << t;
    else
      EXPECT_EQ(changedPixels(with, without, cam["rect"]), 0) << "t = " << t;
  }
}

// The rule's marker: on `link` from its event at t_event for kRuleMarkSeconds, on no link else.
void expectRuleMark(test::Browser& b, double t_event, const std::string& link) {
  const auto marks = [&](double t) {
    return b.run("fssimViewer.seek(arguments[0]); return fssimViewer.ruleMarks();", {t});
  };
  EXPECT_EQ(marks(t_event - 0.01), json::array());
  EXPECT_EQ(marks(t_event), json::array({link}));
  EXPECT_EQ(marks(t_event + kRuleMarkSeconds - 0.01), json::array({link}));
  EXPECT_EQ(marks(t_event + kRuleMarkSeconds + 0.01), json::array());
}

// The renders' events on the page (issue 31, item 5): on station_keeping's first second the
// page draws a plume on exactly the thrusters whose recorded thrust (state.csv) is above zero,
// and it shows on screen; the 85 deg rule's marker shows on its link for kRuleMarkSeconds after
// an event of the summary.
TEST_F(BrowserTest, PlumesShowExactlyWhileAThrusterFiresAndRuleEventsAreMarked) {
  test::MujocoWarningGuard guard;
  const fs::path run = fx->dir.path() / "sk_run";
  test::writeRun(run, 1.0, "station_keeping");
  ViewStats st;
  nlohmann::ordered_json data = viewData(loadRunFolder(run), {}, &st);
  ASSERT_EQ(st.frame_stride, 1);
  data["summary"]["rule_events"] = {{{"t", 0.3}, {"link", "B"}, {"kind", "refused"}}};
  const fs::path page = fx->dir.path() / "sk.html";
  writeFileAtomic(page, renderPage(data, loadPageAssets()));
  openPage(page);
  const StateTable s = loadStateCsv(run / "state.csv");
  ASSERT_EQ(s.thrusters.size(), 8u);
  double t_fire = -1, t_idle = -1;
  expectPlumesAsRecorded(b(), s, &t_fire, &t_idle);
  if (HasFatalFailure()) return;
  expectPlumesOnScreen(b(), fx->dir.path(), t_fire, t_idle);
  expectRuleMark(b(), 0.3, "B");
  for (const json& e : b().consoleLog()) EXPECT_NE(e.value("level", ""), "SEVERE") << e.dump();
}

// The live page draws the same events from the feed (issue 31, item 5): station_keeping's first
// second stepped here, recorded by the one recorder (its thrust_<name> columns) and published as
// the twin does; the page is opened at 0.3 s, so that most rows and the rule's event (link B at
// 0.45 s, published as a step's command events are) reach it in later events.
TEST_F(BrowserTest, LivePageDrawsThePlumesAndRuleMarksAsTheStaticPage) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "station_keeping.yaml");
  test::TwinLoop twin(*sim, 10);
  LiveOptions o;  // the pump on, as in the twin
  o.summary = {{"scenario", sim->scenario().name}};
  LiveServer live(sim->modelPtr(), twin.columns(), o);
  twin.attach(live);
  const auto shownUpTo = [&](double t) {
    return b().waitFor(fmt::format("fssimViewer.live && fssimViewer.live().t1 >= {}", t), 30);
  };
  twin.stepTo(301);
  b().open(live.url());
  ASSERT_TRUE(b().waitFor("window.fssimViewer && window.fssimViewer.ready", 30));
  ASSERT_TRUE(shownUpTo(twin.lastRow()[0]));
  const devices::CommandEvent refused{1, devices::CommandEvent::Kind::Refused, -1, 0.45, 0.0f};
  live.publishRuleEvents({&refused, 1});
  twin.stepTo(1001);
  ASSERT_TRUE(shownUpTo(twin.lastRow()[0]));
  EXPECT_GE(b().run("return fssimViewer.live().events;").get<int>(), 1);  // after the first
  const StateTable s = stateTableOf(twin.published, sim->model().testbed(), "published");
  ASSERT_EQ(s.thrusters.size(), 8u);  // every thruster's column, from the recorder
  ASSERT_EQ(static_cast<int>(b().run("return fssimViewer.live().frames;").get<int>()), s.rows());
  double t_fire = -1, t_idle = -1;
  expectPlumesAsRecorded(b(), s, &t_fire, &t_idle);
  if (HasFatalFailure()) return;
  expectPlumesOnScreen(b(), fx->dir.path(), t_fire, t_idle);
  expectRuleMark(b(), refused.t, sim->model().testbed().links[1].name);
  for (const json& e : b().consoleLog()) EXPECT_NE(e.value("level", ""), "SEVERE") << e.dump();
  live.stop();
}

TEST_F(BrowserTest, LivePageFollowsTheSimulationAsItRuns) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "default.yaml");
  LiveOptions o;  // the pump on (20 events/s), as in the twin
  o.summary = {{"scenario", "default"}, {"seed", sim->scenario().seed}};
  test::TwinLoop twin(*sim, 10);
  LiveServer live(sim->modelPtr(), twin.columns(), o);
  twin.attach(live);
  const auto lastT = [&] { return twin.lastRow()[0]; };
  const auto shownUpTo = [&](double t) {
    return b().waitFor(fmt::format("fssimViewer.live && fssimViewer.live().t1 >= {}", t), 30);
  };
  // The base as drawn at the newest time vs the newest row published (float32 poses).
  const auto expectBaseAtNewestRow = [&] {
    const json p = b().run("return fssimViewer.bodyPosition('base');");
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k].get<double>(), twin.lastRow()[1 + k], 1e-6);
  };
  twin.stepTo(1001);  // rows to t = 1 s
  b().open(live.url());
  ASSERT_TRUE(b().waitFor("window.fssimViewer && window.fssimViewer.ready", 30));
  ASSERT_TRUE(shownUpTo(lastT()));
  EXPECT_EQ(b().run("return fssimViewer.time();").get<double>(), lastT());  // following
  expectBaseAtNewestRow();
  const json cam = b().run("return fssimViewer.camera();");
  const Image before = b().screenshot(fx->dir.path() / "live0.png");

  twin.stepTo(6001);  // to t = 6 s while the page is open
  ASSERT_TRUE(shownUpTo(lastT()));
  json st = b().run("return fssimViewer.live();");
  EXPECT_EQ(st["frames"].get<int>(), twin.published.rows());
  EXPECT_EQ(st["t0"].get<double>(), 0.0);
  EXPECT_TRUE(st["follow"].get<bool>());
  EXPECT_EQ(b().run("return fssimViewer.time();").get<double>(), lastT());
  EXPECT_EQ(b().run("return +document.getElementById('slider').value;").get<int>(), 1000);
  expectBaseAtNewestRow();
  // The plots grow to the newest time (redrawn at most twice a second).
  EXPECT_TRUE(b().waitFor(fmt::format("fssimViewer.cursors().every(function (c) {{ return "
                                      "c.xrange[1] >= {} - 0.25; }})",
                                      lastT()),
                          10));
  const Image after = shot("viewer_live");
  EXPECT_GT(changedPixels(before, after, cam["rect"]), 200);  // the arm moved on screen

  // A seek by the user stops following: the view stays while the feed goes on.
  b().run(
      "var s = document.getElementById('slider'); s.value = 500;"
      "s.dispatchEvent(new Event('input'));");
  const double held = b().run("return fssimViewer.time();").get<double>();
  EXPECT_NEAR(held, 0.5 * lastT(), 1e-9);
  twin.stepTo(7001);
  ASSERT_TRUE(shownUpTo(lastT()));
  EXPECT_FALSE(b().run("return fssimViewer.live().follow;").get<bool>());
  EXPECT_EQ(b().run("return fssimViewer.time();").get<double>(), held);
  for (const json& e : b().consoleLog()) EXPECT_NE(e.value("level", ""), "SEVERE") << e.dump();

  // A state that is not finite (a diverged simulation): the page says so and draws no more.
  std::vector<double> bad = twin.lastRow();
  bad[0] += 0.01;
  bad[1] = std::nan("");
  live.publishRow(bad);
  ASSERT_TRUE(b().waitFor("fssimViewer.error", 10));
  EXPECT_THAT(b().run("return fssimViewer.error;").get<std::string>(),
              ::testing::HasSubstr("not a finite number"));
  EXPECT_FALSE(b().run("return document.getElementById('error-banner').hidden;").get<bool>());
  live.stop();
}

}  // namespace
}  // namespace fssim::view
