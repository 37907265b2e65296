// The viewer servers' HTTP core: connections served under HttpLimits (http_guard.hpp).
#include "view/http_guard.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <thread>

#include "fssim/model/yaml_util.hpp"

namespace fssim::view {

namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s));
}

// Waits until `fd` is ready for `events` or `timeout` passes; true when ready.
bool waitFd(int fd, short events, Clock::duration timeout) {
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(timeout).count();
  pollfd p{fd, events, 0};
  return ::poll(&p, 1, static_cast<int>(std::clamp<long long>(ms, 0, 60000))) > 0;
}

void addressOf(const sockaddr_storage& a, std::string& ip, int& port) {
  char text[INET6_ADDRSTRLEN] = {};
  if (a.ss_family == AF_INET) {
    const auto* v4 = reinterpret_cast<const sockaddr_in*>(&a);
    ::inet_ntop(AF_INET, &v4->sin_addr, text, sizeof text);
    port = ntohs(v4->sin_port);
  } else if (a.ss_family == AF_INET6) {
    const auto* v6 = reinterpret_cast<const sockaddr_in6*>(&a);
    ::inet_ntop(AF_INET6, &v6->sin6_addr, text, sizeof text);
    port = ntohs(v6->sin6_port);
  }
  ip = text;
}

enum class Cut { None, Slow, Large };

// One connection's stream: reads buffered, under the request's deadline and byte budget; writes
// under the write timeout and the response's deadline.
class GuardedStream final : public httplib::Stream {
 public:
  GuardedStream(int fd, const HttpLimits& l) : fd_(fd), lim_(l) {}

  // A request starts (its first byte may be awaited until `start` + request_timeout): its
  // deadline, budget and response deadline.
  void begin(Clock::time_point start) {
    read_deadline_ = start + seconds(lim_.request_timeout);
    write_deadline_ = read_deadline_ + seconds(lim_.response_timeout);
    read_ = 0;
    cut_ = Cut::None;
  }
  // Its head has arrived: the response may take response_timeout (for ever when it streams).
  void headDone(bool streams) {
    write_deadline_ =
        streams ? Clock::time_point::max() : Clock::now() + seconds(lim_.response_timeout);
  }
  bool buffered() const { return pos_ < len_; }
  Cut cut() const { return cut_; }

  bool is_readable() const override { return buffered() || waitFd(fd_, POLLIN, readWait()); }
  bool is_writable() const override {
    return Clock::now() < write_deadline_ && waitFd(fd_, POLLOUT, writeWait());
  }
  ssize_t read(char* ptr, size_t size) override {
    if (!buffered()) {
      const ssize_t n = fill();
      if (n <= 0) return n;
    }
    const std::size_t k = std::min(size, len_ - pos_);
    std::memcpy(ptr, buf_ + pos_, k);
    pos_ += k;
    return static_cast<ssize_t>(k);
  }
  ssize_t write(const char* ptr, size_t size) override {
    if (!is_writable()) return -1;
    const ssize_t n = ::send(fd_, ptr, size, MSG_NOSIGNAL | MSG_DONTWAIT);
    return n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) ? 0 : n;  // 0: cpp-httplib retries
  }
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getpeername(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0) addressOf(a, ip, port);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    sockaddr_storage a{};
    socklen_t len = sizeof a;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0) addressOf(a, ip, port);
  }
  socket_t socket() const override { return fd_; }

 private:
  Clock::duration readWait() const {
    return std::min(seconds(lim_.idle_timeout), read_deadline_ - Clock::now());
  }
  Clock::duration writeWait() const {
    const Clock::duration left = write_deadline_ == Clock::time_point::max()
                                     ? Clock::duration::max()
                                     : write_deadline_ - Clock::now();
    return std::min(seconds(lim_.write_timeout), left);
  }
  // Reads what has arrived into the buffer (at most the request's remaining budget).
  ssize_t fill() {
    if (read_ >= lim_.max_request_bytes) {
      cut_ = Cut::Large;
      return -1;
    }
    if (!waitFd(fd_, POLLIN, readWait())) {
      cut_ = Cut::Slow;
      return -1;
    }
    const std::size_t room = std::min(sizeof buf_, lim_.max_request_bytes - read_);
    const ssize_t n = ::recv(fd_, buf_, room, MSG_DONTWAIT);
    if (n <= 0) return n;
    read_ += static_cast<std::size_t>(n);
    pos_ = 0;
    len_ = static_cast<std::size_t>(n);
    return n;
  }

  int fd_;
  const HttpLimits& lim_;
  char buf_[4096];
  std::size_t pos_ = 0, len_ = 0, read_ = 0;
  Clock::time_point read_deadline_{}, write_deadline_{};
  Cut cut_ = Cut::None;
};

// Set on the thread that refuses connections (GuardedPool): process_and_close_socket answers 503.
thread_local bool t_refuser = false;
// When the connection being served was accepted (GuardedPool): its first request's deadline
// counts from there, queueing included.
thread_local Clock::time_point t_accepted{};

struct Job {
  std::function<void()> fn;
  Clock::time_point accepted;
};

// `workers` threads serve connections in arrival order; at most `queue` wait; one more thread
// answers the rest 503 at once.
class GuardedPool final : public httplib::TaskQueue {
 public:
  GuardedPool(int workers, int queue) : queue_(static_cast<std::size_t>(std::max(0, queue))) {
    for (int i = 0; i < std::max(1, workers); ++i) threads_.emplace_back([this] { work(false); });
    threads_.emplace_back([this] { work(true); });
  }
  void enqueue(std::function<void()> fn) override {
    {
      std::lock_guard<std::mutex> lk(m_);
      (jobs_.size() >= queue_ ? refused_ : jobs_).push_back({std::move(fn), Clock::now()});
    }
    cv_.notify_all();
  }
  void shutdown() override {
    {
      std::lock_guard<std::mutex> lk(m_);
      down_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }

 private:
  void work(bool refuser) {
    t_refuser = refuser;
    std::deque<Job>& q = refuser ? refused_ : jobs_;
    for (;;) {
      Job job;
      {
        std::unique_lock<std::mutex> lk(m_);
        cv_.wait(lk, [&] { return !q.empty() || down_; });
        if (q.empty()) return;  // down, and nothing left
        job = std::move(q.front());
        q.pop_front();
      }
      t_accepted = job.accepted;
      job.fn();
    }
  }

  std::size_t queue_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Job> jobs_, refused_;
  bool down_ = false;
  std::vector<std::thread> threads_;
};

// Answers 503 without waiting and closes (what the client sent is read first, so that the close
// does not reset the connection before the answer is read).
void refuse(int fd) {
  static constexpr char k503[] =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: text/plain\r\nContent-Length: 5\r\n"
      "Retry-After: 1\r\nConnection: close\r\n\r\nbusy\n";
  [[maybe_unused]] const ssize_t n = ::send(fd, k503, sizeof k503 - 1, MSG_NOSIGNAL | MSG_DONTWAIT);
  ::shutdown(fd, SHUT_WR);
  char sink[4096];
  while (::recv(fd, sink, sizeof sink, MSG_DONTWAIT) > 0) {
  }
}

// Whether `address` is one of this machine's (a socket binds to it on a free port).
bool addressIsLocal(const std::string& address) {
  addrinfo hints{};
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  addrinfo* res = nullptr;
  if (::getaddrinfo(address.c_str(), "0", &hints, &res) != 0 || !res) return false;
  bool ok = false;
  const int fd = ::socket(res->ai_family, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd >= 0) {
    ok = ::bind(fd, res->ai_addr, res->ai_addrlen) == 0;
    ::close(fd);
  }
  ::freeaddrinfo(res);
  return ok;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

GuardedHttp::GuardedHttp(const HttpLimits& limits) : limits_(limits) {
  new_task_queue = [this] { return new GuardedPool(limits_.workers, limits_.queue); };
  set_payload_max_length(limits_.max_request_bytes);
  // (The connections' own streams apply the timeouts; these are cpp-httplib's socket options.)
  const auto whole = [](double s) { return static_cast<time_t>(s); };
  const auto micro = [](double s) { return static_cast<time_t>(1e6 * (s - std::floor(s))); };
  set_read_timeout(whole(limits_.idle_timeout), micro(limits_.idle_timeout));
  set_write_timeout(whole(limits_.write_timeout), micro(limits_.write_timeout));
  set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    ++requests_;
    if (hostAllowed(req.get_header_value("Host"), address_, port_))
      return HandlerResponse::Unhandled;
    ++refused_host_;
    res.status = 403;
    res.set_content("this server answers only to its own address (Host header refused)\n",
                    "text/plain");
    return HandlerResponse::Handled;
  });
}

GuardedHttp::~GuardedHttp() = default;

void GuardedHttp::servePage(const std::string* page) {
  const auto answer = [page](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(*page, "text/html; charset=utf-8");
  };
  Get("/", answer);
  Get("/index.html", answer);
  Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) {
    res.status = 204;  // no icon (and no error in the browser's console)
  });
}

int GuardedHttp::bindOrThrow(const std::string& address, int port, const std::string& bind_flag,
                             const std::string& port_flag) {
  if (port < 0 || port > 65535)
    throw InputError("command line", 0, port_flag, fmt::format("port {} is not 0-65535", port));
  const int bound =
      port == 0 ? bind_to_any_port(address) : (bind_to_port(address, port) ? port : -1);
  if (bound <= 0) {
    if (port != 0 && addressIsLocal(address))
      throw InputError("command line", 0, port_flag,
                       fmt::format("cannot listen on {}:{}: port {} is in use (another "
                                   "viewer or twin running?)",
                                   address, port, port));
    throw InputError("command line", 0, bind_flag,
                     fmt::format("cannot listen on {}: not an address of this machine", address));
  }
  address_ = address;
  port_ = bound;
  return bound;
}

bool GuardedHttp::hostAllowed(const std::string& host, const std::string& bound, int port) {
  std::string h = lower(host), p;
  if (h.empty()) return false;
  if (h[0] == '[') {
    const auto e = h.find(']');
    if (e == std::string::npos) return false;
    const std::string rest = h.substr(e + 1);
    if (!rest.empty() && rest[0] != ':') return false;
    if (!rest.empty()) p = rest.substr(1);
    h = h.substr(0, e + 1);
  } else if (const auto c = h.rfind(':'); c != std::string::npos) {
    p = h.substr(c + 1);
    h = h.substr(0, c);
  }
  if (!p.empty() && p != std::to_string(port)) return false;
  if (h == "localhost" || h == "127.0.0.1" || h == "[::1]" || h == lower(bound)) return true;
  in_addr a{};
  return bound == "0.0.0.0" && ::inet_pton(AF_INET, h.c_str(), &a) == 1;
}

HttpGuardStats GuardedHttp::stats() const {
  return {requests_.load(), refused_busy_.load(), refused_host_.load(), cut_slow_.load(),
          cut_large_.load()};
}

bool GuardedHttp::process_and_close_socket(socket_t sock) {
  if (t_refuser) {
    ++refused_busy_;
    refuse(sock);
  } else {
    serveConnection(sock);
  }
  ::shutdown(sock, SHUT_RDWR);
  ::close(sock);
  return true;
}

// Requests one after another on one connection (keep-alive), each under the limits.
void GuardedHttp::serveConnection(int fd) {
  GuardedStream s(fd, limits_);
  const auto stopping = [this] { return svr_sock_ == INVALID_SOCKET; };
  for (int n = 0; n < limits_.keep_alive_requests && !stopping(); ++n) {
    // The next request: the first within request_timeout of the connection's arrival, the
    // next ones within the keep-alive time (looking for a stop every 100 ms).
    const Clock::time_point start = n == 0 ? t_accepted : Clock::now();
    const Clock::time_point idle_end =
        start + seconds(n == 0 ? limits_.request_timeout : limits_.keep_alive);
    bool ready = s.buffered();
    while (!ready && !stopping() && Clock::now() < idle_end)
      ready = waitFd(fd, POLLIN, std::min(seconds(0.1), idle_end - Clock::now()));
    if (!ready || stopping()) return;
    s.begin(start);
    bool closed = false;
    const bool ok = process_request(
        s, n + 1 == limits_.keep_alive_requests, closed, [&](httplib::Request& req) {
          req.ranges.clear();  // the whole resource, once
          const bool streams = std::any_of(streaming_.begin(), streaming_.end(),
                                           [&](const std::string& p) { return req.path == p; });
          s.headDone(streams);
        });
    if (s.cut() == Cut::Slow) ++cut_slow_;
    if (s.cut() == Cut::Large) ++cut_large_;
    if (!ok || closed || s.cut() != Cut::None) return;
  }
}

}  // namespace fssim::view
