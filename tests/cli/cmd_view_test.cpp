// `fssim view`: a run folder becomes one self-contained page; a folder that is not a run is bad
// input with nothing written; so is a truncated state.csv (exit 2, file:line:column on stderr).
// A copy of the binary outside the build tree, run from the source root, finds viewer/ as it
// finds the scenarios (and says where it looked, exit 2, when there is none); a port in use is
// an error at --serve, not at --bind.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "support/paths.hpp"

namespace fssim {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(ViewCli, WritesOneSelfContainedPage) {
  test::TempDir dir("view_cli");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 2 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::runFssim("view '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("201 state rows -> 201 frames"));
  const std::string page = test::readText(run / "view.html");
  EXPECT_THAT(page, HasSubstr("\"format\":\"fssim-view/1\""));
  // Self-contained: the libraries are inlined, nothing is fetched.
  EXPECT_THAT(page, HasSubstr("REVISION=\"111\""));
  EXPECT_EQ(page.find("<script src="), std::string::npos);
  EXPECT_EQ(page.find("<link "), std::string::npos);
  r = test::runFssim("view '" + run.string() + "' -o '" + (dir / "copy.html").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(test::readText(dir / "copy.html"), page);  // same run, same bytes
}

TEST(ViewCli, NotARunIsBadInputAndWritesNothing) {
  test::TempDir dir("view_cli_bad");
  const fs::path out = dir / "page.html";
  auto r = test::runFssim("view '" + dir.path().string() + "' -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a run folder: no summary.json"));
  EXPECT_FALSE(fs::exists(out));
  r = test::runFssim("view '" + (dir / "nowhere").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("not a folder"));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(ViewCli, TruncatedStateIsBadInputAndWritesNothing) {
  test::TempDir dir("view_cli_cut");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 1 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string s = test::readText(run / "state.csv");
  s.resize(s.size() - 25);
  test::writeText(run / "state.csv", s);
  const auto before = std::distance(fs::directory_iterator(run), fs::directory_iterator());
  r = test::runFssim("view '" + run.string() + "' --serve 0");  // not served either
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("state.csv:102:"));
  EXPECT_THAT(r.output, HasSubstr("truncated"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("wrote")));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("serving")));
  EXPECT_FALSE(fs::exists(run / "view.html"));
  EXPECT_EQ(std::distance(fs::directory_iterator(run), fs::directory_iterator()), before);
}

// Runs `binary` with `args` from `cwd`, without FSSIM_DATA_DIR (which the test process sets).
test::CliResult runFrom(const fs::path& cwd, const fs::path& binary, const std::string& args) {
  const std::string cmd = "cd '" + cwd.string() + "' && env -u FSSIM_DATA_DIR '" +
                          binary.string() + "' " + args + " 2>&1";
  test::CliResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n = 0;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

TEST(ViewCli, ACopiedBinaryFindsTheViewerFromTheSourceRoot) {
  test::TempDir dir("view_cli_copy");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 0.5 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  fs::create_directories(dir / "bin");
  const fs::path copy = dir / "bin" / "fssim";
  fs::copy_file(FSSIM_BINARY, copy);
  // From the source root: viewer/ is found there, as scenarios/ and models/ are.
  r = runFrom(test::sourceDir(), copy,
              "view '" + run.string() + "' -o '" + (dir / "page.html").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(test::readText(dir / "page.html"), HasSubstr("\"format\":\"fssim-view/1\""));
  // From elsewhere: bad input naming the file and where it looked, nothing written.
  const std::string scenario = (test::sourceDir() / "scenarios" / "default.yaml").string();
  r = runFrom(dir.path(), copy,
              "view '" + run.string() + "' --scenario '" + scenario + "' -o '" +
                  (dir / "none.html").string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("viewer/index.html: not found (looked in "));
  EXPECT_THAT(r.output, HasSubstr("FSSIM_DATA_DIR"));
  EXPECT_FALSE(fs::exists(dir / "none.html"));
}

TEST(ViewCli, APortInUseIsAnErrorAtServe) {
  test::TempDir dir("view_cli_port");
  const fs::path run = dir / "run";
  auto r = test::runFssim("run --max-duration 0.5 --no-render -o '" + run.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // A listening socket holds a loopback port.
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::bind(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(::listen(fd, 1), 0);
  socklen_t len = sizeof a;
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  r = test::runFssim("view '" + run.string() + "' --serve " + std::to_string(port));
  ::close(fd);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, HasSubstr("key '--serve'"));
  EXPECT_THAT(r.output, HasSubstr("port " + std::to_string(port) + " is in use"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("--bind")));
  EXPECT_FALSE(fs::exists(run / "view.html"));
}

}  // namespace
}  // namespace fssim
