// The viewer's HTTP servers against hostile clients, on loopback: a request with hundreds of
// byte ranges gets the page once (bytes sent and peak memory bounded), clients sending one byte
// at a time cannot keep a normal request from being served within a bound, a connection beyond
// the workers and the queue is answered 503 at once, and a Host header that is not ours (a DNS
// rebinding page) is refused.
#include "view/http_guard.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "fssim/view/server.hpp"

namespace fssim::view {
namespace {

using Clock = std::chrono::steady_clock;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// A raw TCP client to 127.0.0.1:port (what a browser or an attacker sends, byte for byte).
class RawClient {
 public:
  explicit RawClient(int port) : fd_(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0)) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    ok_ = ::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
  }
  ~RawClient() { ::close(fd_); }
  bool ok() const { return ok_; }
  bool send(const std::string& s) const {
    return ::send(fd_, s.data(), s.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(s.size());
  }
  // Everything until the server closes or `seconds` pass; `total` counts every byte received.
  std::string readAll(double seconds, std::size_t keep = 1 << 16) {
    const auto end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(seconds));
    std::string out;
    char buf[65536];
    while (Clock::now() < end) {
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, 50) <= 0) continue;
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) {
        closed_ = true;
        break;
      }
      total_ += static_cast<std::size_t>(n);
      if (out.size() < keep) out.append(buf, static_cast<std::size_t>(n));
    }
    return out;
  }
  std::size_t total() const { return total_; }
  bool closed() const { return closed_; }

 private:
  int fd_;
  bool ok_ = false, closed_ = false;
  std::size_t total_ = 0;
};

// A PageServer running on its own thread, stopped and joined at the end.
struct Served {
  explicit Served(std::string page, const HttpLimits& l = {}) : server(std::move(page), l) {
    port = server.bind("127.0.0.1", 0);
    thread = std::thread([this] { server.run(); });
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ~Served() {
    server.stop();
    thread.join();
  }
  std::string get(const std::string& host_line = "") const {
    RawClient c(port);
    c.send("GET / HTTP/1.1\r\n" +
           (host_line.empty() ? "Host: 127.0.0.1:" + std::to_string(port) : host_line) +
           "\r\nConnection: close\r\n\r\n");
    return c.readAll(5.0);
  }
  PageServer server;
  int port = 0;
  std::thread thread;
};

// Peak resident memory of this process since the last reset [kB] (0 when unreadable).
long peakRssKb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}
bool resetPeakRss() { return static_cast<bool>(std::ofstream("/proc/self/clear_refs") << "5"); }

TEST(HttpGuard, ManyByteRangesGetTheWholePageOnceInBoundedMemory) {
  const std::string page = "<html>" + std::string(200000, 'x') + "</html>";
  Served s(page);
  // The request of the report: 1.2 KB of Range header asking for the whole page 300 times (a
  // multipart answer would be 300 copies: 60 MB built in memory and sent).
  std::string ranges = "bytes=0-";
  for (int i = 1; i < 300; ++i) ranges += ",0-";
  const bool reset = resetPeakRss();
  const long rss0 = peakRssKb();
  RawClient c(s.port);
  ASSERT_TRUE(c.ok());
  c.send("GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(s.port) + "\r\nRange: " + ranges +
         "\r\nConnection: close\r\n\r\n");
  const std::string head = c.readAll(10.0, 256);
  EXPECT_THAT(head, StartsWith("HTTP/1.1 200"));
  EXPECT_TRUE(c.closed());
  constexpr std::size_t kHeaderAllowance = 1024;  // status line and headers
  EXPECT_LE(c.total(), page.size() + kHeaderAllowance);
  EXPECT_GE(c.total(), page.size());
  if (reset && rss0 > 0) {
    constexpr long kPeakGrowthKb = 16 * 1024;  // a few copies of the 0.2 MB page at most
    EXPECT_LT(peakRssKb() - rss0, kPeakGrowthKb);
  }
}

TEST(HttpGuard, SlowClientsCannotKeepANormalRequestWaiting) {
  HttpLimits l;
  l.workers = 4;
  l.queue = 16;
  l.request_timeout = 1.0;  // short for the test; the default is 5 s
  l.idle_timeout = 3.0;     // so that only the request deadline cuts a byte every 2 s
  Served s("<html>page</html>", l);
  // Twice as many slow clients as workers, each sending one byte every 2 s (today's pool of 8
  // was held by 8 of them for good).
  std::vector<std::unique_ptr<RawClient>> slow;
  for (int i = 0; i < 2 * l.workers; ++i) {
    slow.push_back(std::make_unique<RawClient>(s.port));
    ASSERT_TRUE(slow.back()->send("G"));
  }
  std::thread drip([&] {
    std::this_thread::sleep_for(std::chrono::seconds(2));
    for (auto& c : slow) c->send("E");
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const auto t0 = Clock::now();
  const std::string answer = s.get();
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  drip.join();
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 200"));
  EXPECT_THAT(answer, HasSubstr("<html>page</html>"));
  // At most one request deadline behind the slow ones, plus scheduling.
  constexpr double kMargin = 1.0;  // [s]
  EXPECT_LT(waited, l.request_timeout + kMargin);
}

TEST(HttpGuard, AConnectionBeyondWorkersAndQueueIsRefusedAtOnce) {
  HttpLimits l;
  l.workers = 2;
  l.queue = 1;
  l.request_timeout = 3.0;
  Served s("<html>page</html>", l);
  std::vector<std::unique_ptr<RawClient>> slow;
  for (int i = 0; i < l.workers + l.queue; ++i) {
    slow.push_back(std::make_unique<RawClient>(s.port));
    slow.back()->send("G");
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
  }
  const auto t0 = Clock::now();
  const std::string answer = s.get();
  const double waited = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_THAT(answer, StartsWith("HTTP/1.1 503"));
  constexpr double kAtOnce = 0.5;  // [s], well before any slow client's deadline
  EXPECT_LT(waited, kAtOnce);
}

TEST(HttpGuard, AHostHeaderThatIsNotOursIsRefused) {
  Served s("<html>page</html>");
  const std::string port = std::to_string(s.port);
  // A DNS-rebinding page reaches 127.0.0.1 under its own name: refused.
  EXPECT_THAT(s.get("Host: attacker.example:" + port), StartsWith("HTTP/1.1 403"));
  EXPECT_THAT(s.get("Host: attacker.example"), StartsWith("HTTP/1.1 403"));
  EXPECT_THAT(s.get("Host: 127.0.0.1:1"), StartsWith("HTTP/1.1 403"));  // another port
  EXPECT_THAT(s.get("X-No-Host: 1"), StartsWith("HTTP/1.1 403"));
  EXPECT_THAT(s.get("Host: localhost:" + port), StartsWith("HTTP/1.1 200"));
  EXPECT_THAT(s.get("Host: 127.0.0.1:" + port), HasSubstr("<html>page</html>"));
}

TEST(HttpGuard, HostRulesAndTheExposureWarning) {
  EXPECT_TRUE(GuardedHttp::hostAllowed("[::1]:8000", "127.0.0.1", 8000));
  EXPECT_TRUE(GuardedHttp::hostAllowed("LOCALHOST", "127.0.0.1", 8000));
  EXPECT_TRUE(GuardedHttp::hostAllowed("192.168.1.5:8000", "192.168.1.5", 8000));
  EXPECT_FALSE(GuardedHttp::hostAllowed("192.168.1.6:8000", "192.168.1.5", 8000));
  EXPECT_TRUE(GuardedHttp::hostAllowed("10.0.0.7:8000", "0.0.0.0", 8000));  // any address ours
  EXPECT_FALSE(GuardedHttp::hostAllowed("rebind.example:8000", "0.0.0.0", 8000));
  EXPECT_FALSE(GuardedHttp::hostAllowed("[::1", "127.0.0.1", 8000));
  EXPECT_EQ(exposureWarning("127.0.0.1", "fssim view", "--bind"), "");
  EXPECT_EQ(exposureWarning("127.3.4.5", "fssim view", "--bind"), "");
  EXPECT_THAT(exposureWarning("0.0.0.0", "fssim view", "--bind"),
              HasSubstr("fssim view: warning: --bind 0.0.0.0 serves the run's data to every host"));
  EXPECT_THAT(exposureWarning("192.168.1.5", "fssim twin", "--view-address"),
              HasSubstr("without authentication"));
}

}  // namespace
}  // namespace fssim::view
