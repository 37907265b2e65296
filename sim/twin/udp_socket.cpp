#include "fssim/twin/udp_socket.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/eventfd.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <ctime>
#include <stdexcept>

namespace fssim::twin {

namespace {

sockaddr_in toSockaddr(const Endpoint& e) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(e.port));
  a.sin_addr.s_addr = htonl(e.addr.host);
  return a;
}

Endpoint fromSockaddr(const sockaddr_in& a) {
  return {Ipv4{ntohl(a.sin_addr.s_addr)}, ntohs(a.sin_port)};
}

// Steady-clock time of a CLOCK_REALTIME kernel timestamp (the two clocks read side by side).
Clock::time_point steadyOf(const timespec& rt) {
  timespec now_rt{};
  clock_gettime(CLOCK_REALTIME, &now_rt);
  const Clock::time_point now = Clock::now();
  const auto age = std::chrono::seconds(now_rt.tv_sec - rt.tv_sec) +
                   std::chrono::nanoseconds(now_rt.tv_nsec - rt.tv_nsec);
  return now - std::chrono::duration_cast<Clock::duration>(age);
}

std::atomic<int> g_stop_fd{-1};
std::atomic<int> g_signal{0};
struct sigaction g_old_int {
}, g_old_term{}, g_old_hup{};

void onStopSignal(int sig) {
  g_signal.store(sig);
  const int fd = g_stop_fd.load();
  if (fd >= 0) {
    const uint64_t one = 1;
    [[maybe_unused]] const ssize_t n = ::write(fd, &one, sizeof one);
  }
}

}  // namespace

std::string Endpoint::str() const { return fmt::format("{}:{}", addr.str(), port); }

UdpSocket UdpSocket::bound(const Endpoint& at, const std::string& role) {
  UdpSocket s;
  s.fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (s.fd_ < 0)
    throw SocketError(errno, fmt::format("cannot open a UDP socket: {}", std::strerror(errno)));
  const sockaddr_in a = toSockaddr(at);
  if (::bind(s.fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const int e = errno;
    if (e == EADDRINUSE)
      throw SocketError(
          e, fmt::format("UDP port {} on {} ({}) is already in use", at.port, at.addr.str(), role),
          role);
    throw SocketError(
        e, fmt::format("cannot bind UDP {} ({}): {}", at.str(), role, std::strerror(e)), role);
  }
  sockaddr_in got{};
  socklen_t len = sizeof got;
  ::getsockname(s.fd_, reinterpret_cast<sockaddr*>(&got), &len);
  s.local_ = fromSockaddr(got);
  return s;
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) ::close(fd_);
}

UdpSocket& UdpSocket::operator=(UdpSocket&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    local_ = o.local_;
    stamps_ = o.stamps_;
    o.fd_ = -1;
  }
  return *this;
}

bool UdpSocket::sendTo(const Endpoint& to, std::span<const uint8_t> bytes) const {
  const sockaddr_in a = toSockaddr(to);
  const ssize_t n =
      ::sendto(fd_, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a), sizeof a);
  return n == static_cast<ssize_t>(bytes.size());
}

std::optional<Received> UdpSocket::receive(std::span<uint8_t> buf) const {
  sockaddr_in from{};
  iovec iov{buf.data(), buf.size()};
  alignas(cmsghdr) char control[CMSG_SPACE(sizeof(timespec))];
  msghdr msg{};
  msg.msg_name = &from;
  msg.msg_namelen = sizeof from;
  msg.msg_iov = &iov;
  msg.msg_iovlen = 1;
  msg.msg_control = stamps_ ? control : nullptr;
  msg.msg_controllen = stamps_ ? sizeof control : 0;
  // MSG_TRUNC: the return value is the datagram's real length even when it did not fit.
  const ssize_t n = ::recvmsg(fd_, &msg, MSG_TRUNC | MSG_DONTWAIT);
  if (n < 0) return std::nullopt;
  Received r;
  r.size = static_cast<int>(n);
  r.from = fromSockaddr(from);
  r.at = Clock::now();
  for (cmsghdr* c = stamps_ ? CMSG_FIRSTHDR(&msg) : nullptr; c; c = CMSG_NXTHDR(&msg, c)) {
    if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SCM_TIMESTAMPNS) {
      timespec ts{};
      std::memcpy(&ts, CMSG_DATA(c), sizeof ts);
      r.at = std::min(r.at, steadyOf(ts));
    }
  }
  return r;
}

void UdpSocket::enableArrivalTimestamps() {
  const int on = 1;
  stamps_ = ::setsockopt(fd_, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof on) == 0;
}

WakeEvent::WakeEvent() : fd_(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) {
  if (fd_ < 0) throw SocketError(errno, "cannot create an eventfd");
}

WakeEvent::~WakeEvent() { ::close(fd_); }

void WakeEvent::notify() const {
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(fd_, &one, sizeof one);
}

bool WakeEvent::consume() const {
  uint64_t v = 0;
  return ::read(fd_, &v, sizeof v) == static_cast<ssize_t>(sizeof v) && v > 0;
}

namespace {

// ppoll over `p` until `deadline`; marks ready[i] (POLLIN or POLLERR). Returns whether any is.
bool pollUntil(pollfd* p, std::size_t n, Clock::time_point deadline, bool* ready) {
  const auto left = std::max(deadline - Clock::now(), Clock::duration::zero());
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(left).count();
  const timespec ts{static_cast<time_t>(ns / 1000000000), static_cast<long>(ns % 1000000000)};
  const int r = ::ppoll(p, n, &ts, nullptr);
  bool any = false;
  for (std::size_t i = 0; i < n; ++i) {
    ready[i] = r > 0 && (p[i].revents & (POLLIN | POLLERR)) != 0;
    any = any || ready[i];
  }
  return any;
}

}  // namespace

bool waitReadable(std::span<const int> fds, Clock::time_point deadline, std::span<bool> readable) {
  if (fds.size() > kMaxWaitFds || readable.size() < fds.size())
    throw std::invalid_argument(fmt::format(
        "waitReadable: {} descriptors, {} flags (at most {}: a larger set is a PollSet)",
        fds.size(), readable.size(), kMaxWaitFds));
  pollfd p[kMaxWaitFds];
  for (std::size_t i = 0; i < fds.size(); ++i) p[i] = {fds[i], POLLIN, 0};
  return pollUntil(p, fds.size(), deadline, readable.data());
}

struct PollSet::Fds {
  std::vector<pollfd> p;
  std::unique_ptr<bool[]> ready;
};

PollSet::PollSet(std::vector<int> fds) : fds_(std::make_unique<Fds>()), n_(fds.size()) {
  for (int fd : fds) fds_->p.push_back({fd, POLLIN, 0});
  fds_->ready = std::make_unique<bool[]>(n_);  // value-initialized: false
}

PollSet::~PollSet() = default;

bool PollSet::wait(Clock::time_point deadline) {
  return pollUntil(fds_->p.data(), n_, deadline, fds_->ready.get());
}

bool PollSet::readable(std::size_t i) const { return i < n_ && fds_->ready[i]; }

StopSignals::StopSignals(const WakeEvent& ev) {
  g_signal.store(0);
  g_stop_fd.store(ev.fd());
  struct sigaction sa {};
  sa.sa_handler = &onStopSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a waiting poll returns
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
  // SIGHUP stays ignored when the twin was started with it ignored (nohup, `trap '' HUP`): a
  // long run meant to survive its terminal does.
  sigaction(SIGHUP, nullptr, &g_old_hup);
  if (g_old_hup.sa_handler != SIG_IGN) sigaction(SIGHUP, &sa, &g_old_hup);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
  sigaction(SIGHUP, &g_old_hup, nullptr);
  g_stop_fd.store(-1);
}

int StopSignals::received() { return g_signal.load(); }

void preciseTimers() { ::prctl(PR_SET_TIMERSLACK, 1000UL, 0, 0, 0); }

std::string realtimeScheduling(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  const int e = ::pthread_setschedparam(::pthread_self(), SCHED_FIFO, &p);
  if (e != 0) return fmt::format("SCHED_FIFO priority {} refused: {}", priority, std::strerror(e));
  if (::mlockall(MCL_CURRENT | MCL_FUTURE) != 0)
    return fmt::format("SCHED_FIFO on, but memory not locked: {}", std::strerror(errno));
  return "";
}

}  // namespace fssim::twin
