// The page of a run folder: the run folder checks, a malformed state.csv is bad input (file, line,
// column),
// the analytic ghost only from this run's comparison, byte-identical pages, script-safe data,
// and the HTTP server on loopback.
#include "fssim/view/page.hpp"

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>
#undef _res  // <resolv.h>'s macro (httplib.h includes it) clashes with Eigen's names

#include <cmath>
#include <thread>

#include "fssim/model/yaml_util.hpp"
#include "fssim/render/state_csv.hpp"
#include "fssim/util/atomic_file.hpp"
#include "fssim/view/server.hpp"
#include "support/mujoco_guard.hpp"
#include "view/view_fixture.hpp"

namespace fssim::view {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

class PageTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("view_page");
    test::writeRun(dir_->path() / "run", 3.0);
  }
  static void TearDownTestSuite() { delete dir_; }
  // A copy of the run folder to damage.
  fs::path copyRun(const std::string& name) {
    const fs::path to = dir_->path() / name;
    fs::remove_all(to);
    fs::copy(dir_->path() / "run", to, fs::copy_options::recursive);
    return to;
  }
  static test::TempDir* dir_;
};
test::TempDir* PageTest::dir_ = nullptr;

InputError runFolderError(const fs::path& dir) {
  try {
    loadRunFolder(dir);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << dir;
  return InputError("", 0, "", "");
}

TEST_F(PageTest, NotARunFolderIsBadInput) {
  EXPECT_THAT(runFolderError(dir_->path() / "missing").what(), HasSubstr("not a folder"));
  const fs::path empty = dir_->path() / "empty";
  fs::create_directories(empty);
  EXPECT_THAT(runFolderError(empty).what(), HasSubstr("no summary.json"));
  const fs::path bad = copyRun("bad_summary");
  test::writeText(bad / "summary.json", "{\"name\": 1}\n");
  EXPECT_EQ(runFolderError(bad).key(), "scenario");
  const fs::path lost = copyRun("lost_scenario");
  std::string s = test::readText(lost / "summary.json");
  s.replace(s.find("default.yaml"), 12, "gone.yaml");
  test::writeText(lost / "summary.json", s);
  const InputError e = runFolderError(lost);
  EXPECT_EQ(e.key(), "scenario_file");
  EXPECT_THAT(e.what(), HasSubstr("--scenario"));
}

TEST_F(PageTest, DataHasSceneFramesPlotsAndSummary) {
  test::MujocoWarningGuard guard;
  const RunFolder run = loadRunFolder(dir_->path() / "run");
  ViewStats st;
  const auto data = viewData(run, {}, &st);
  EXPECT_EQ(data["format"], "fssim-view/1");
  EXPECT_EQ(data["summary"]["scenario"], "default");
  EXPECT_EQ(st.frames, st.state_rows);  // a short run: every row is a frame
  EXPECT_EQ(data["frames"]["count"].get<int>(), st.frames);
  EXPECT_FALSE(st.ghost);
  std::vector<std::string> ids;
  for (const auto& p : data["plots"]) ids.push_back(p["id"]);
  EXPECT_THAT(
      ids, ::testing::IsSupersetOf({"base_xy", "q", "qdot", "tau", "P", "L", "telemetry_torque"}));
}

InputError viewDataError(const fs::path& dir) {
  try {
    ViewStats st;
    viewData(loadRunFolder(dir), {}, &st);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << dir;
  return InputError("", 0, "", "");
}

TEST_F(PageTest, MalformedStateIsBadInputNamingLineAndColumn) {
  test::MujocoWarningGuard guard;
  const fs::path cut = copyRun("truncated");
  std::string s = test::readText(cut / "state.csv");
  s.resize(s.size() - 40);  // the last row loses its last cells
  test::writeText(cut / "state.csv", s);
  const int lines = static_cast<int>(std::count(s.begin(), s.end(), '\n')) + 1;
  InputError e = viewDataError(cut);
  EXPECT_EQ(e.file(), (cut / "state.csv").string());
  EXPECT_EQ(e.line(), lines);
  EXPECT_THAT(e.what(), HasSubstr(fmt::format("state.csv:{}:", lines)));
  EXPECT_THAT(e.what(), HasSubstr("truncated"));
  // A cell that is not a number: its line and its column.
  const fs::path nan = copyRun("not_a_number");
  s = test::readText(nan / "state.csv");
  const auto row3 = s.find('\n', s.find('\n', s.find('\n') + 1) + 1) + 1;  // start of line 4
  s.replace(s.find(',', row3) + 1, 0, "x");  // base_x of line 4 becomes "x<number>"
  test::writeText(nan / "state.csv", s);
  e = viewDataError(nan);
  EXPECT_EQ(e.line(), 4);
  EXPECT_EQ(e.key(), "base_x");
  const fs::path wrong = copyRun("wrong_joint");
  s = test::readText(wrong / "state.csv");
  s.replace(s.find("q_A"), 3, "q_Z");
  test::writeText(wrong / "state.csv", s);
  EXPECT_THAT(viewDataError(wrong).what(), HasSubstr("q_Z"));
}

// compare.csv as `fssim compare` writes it, from this run's state: analytic = sim + offset.
void writeCompare(const fs::path& run, double dx, double sim_shift) {
  const StateTable st = loadStateCsv(run / "state.csv");
  std::string c =
      "t,sim_x,sim_y,sim_yaw,analytic_x,analytic_y,analytic_yaw,analytic_err_pos,"
      "analytic_err_yaw\n";
  for (int r = 0; r < st.rows(); ++r) {
    const auto& b = st.base[static_cast<std::size_t>(r)];
    const double yaw = 2 * std::atan2(b[6], b[3]);
    c += fmt::format("{},{},{},{},{},{},{},{},0\n", st.t[static_cast<std::size_t>(r)],
                     b[0] + sim_shift, b[1], yaw, b[0] + dx, b[1], yaw, std::abs(dx));
  }
  writeFileAtomic(run / "compare" / "compare.csv", c);
}

TEST_F(PageTest, GhostFromThisRunsComparisonOnly) {
  test::MujocoWarningGuard guard;
  const fs::path with = copyRun("with_compare");
  writeCompare(with, 0.05, 0.0);
  ViewStats st;
  const auto data = viewData(loadRunFolder(with), {}, &st);
  ASSERT_TRUE(st.ghost) << ::testing::PrintToString(st.notices);
  EXPECT_FALSE(data["frames"]["ghost"].is_null());
  std::vector<std::string> ids;
  for (const auto& p : data["plots"]) ids.push_back(p["id"]);
  EXPECT_THAT(ids, ::testing::Contains("compare_err_pos"));
  const fs::path other = copyRun("other_compare");
  writeCompare(other, 0.05, 0.01);  // its simulated base is not this run's
  ViewStats st2;
  viewData(loadRunFolder(other), {}, &st2);
  EXPECT_FALSE(st2.ghost);
  ASSERT_EQ(st2.notices.size(), 1u);
  EXPECT_THAT(st2.notices[0], HasSubstr("not this run's comparison"));
}

TEST_F(PageTest, PagesAreByteIdenticalAndScriptSafe) {
  test::MujocoWarningGuard guard;
  const PageAssets assets = loadPageAssets();
  const RunFolder run = loadRunFolder(dir_->path() / "run");
  ViewStats a, b;
  const std::string p1 = buildPage(run, {}, assets, &a), p2 = buildPage(run, {}, assets, &b);
  EXPECT_EQ(p1, p2);
  EXPECT_EQ(a.page_bytes, p1.size());
  RunFolder evil = run;
  evil.summary["scenario"] = "</script><script>alert(1)</script>@FSSIM_DATA@";
  ViewStats c;
  const std::string p3 = buildPage(evil, {}, assets, &c);
  EXPECT_EQ(p3.find("alert(1)</script>"), std::string::npos);
  EXPECT_EQ(p3.find("<script>alert"), std::string::npos);
  const std::string open = "<script type=\"application/json\" id=\"fssim-data\">";
  const auto at = p3.find(open);
  ASSERT_NE(at, std::string::npos);
  // The data element ends where the page's does: the JSON holds no '<'.
  const auto end = p3.find("</script>", at);
  EXPECT_EQ(p3.substr(at + open.size(), end - at - open.size()).find('<'), std::string::npos);
}

TEST_F(PageTest, ServerAnswersThePageOnLoopback) {
  PageServer server("<html>page</html>");
  const int port = server.bind("127.0.0.1", 0);
  ASSERT_GT(port, 0);
  std::thread t([&] { server.run(); });
  httplib::Client cli("127.0.0.1", port);
  cli.set_connection_timeout(2, 0);
  cli.set_read_timeout(2, 0);
  auto res = cli.Get("/");
  for (int i = 0; !res && i < 50; ++i) {  // until the server thread listens (<= 1 s)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    res = cli.Get("/");
  }
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->body, "<html>page</html>");
  EXPECT_EQ(cli.Get("/other")->status, 404);
  server.stop();
  t.join();
  EXPECT_THROW(PageServer("x").bind("192.0.2.1", 0), InputError);  // not an address of ours
}

}  // namespace
}  // namespace fssim::view
