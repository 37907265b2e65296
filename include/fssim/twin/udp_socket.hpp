#pragma once
/// @file udp_socket.hpp
/// @brief A small RAII wrapper of a non-blocking IPv4 UDP socket (POSIX), a poll over several of
/// them, and a wake-up event, for the live twin and its reference ground station. No heap
/// allocation after binding: sends and receives go through caller buffers.

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "fssim/twin/twin_config.hpp"

namespace fssim::twin {

using Clock = std::chrono::steady_clock;

/// An address and a UDP port.
struct Endpoint {
  Ipv4 addr;
  int port = 0;
  std::string str() const;  ///< "a.b.c.d:port"
  bool operator==(const Endpoint&) const = default;
};

/// A socket call failed; `code` is errno (EADDRINUSE when binding a port already in use).
class SocketError : public std::runtime_error {
 public:
  SocketError(int code, const std::string& what, std::string role = "")
      : std::runtime_error(what), code_(code), role_(std::move(role)) {}
  int code() const { return code_; }
  /// The role the socket was bound for (UdpSocket::bound's `role`); "" for other failures.
  const std::string& role() const { return role_; }

 private:
  int code_;
  std::string role_;
};

/// One received datagram.
struct Received {
  int size = 0;  ///< its real length (it may be longer than the buffer: then truncated)
  Endpoint from;
  Clock::time_point at;  ///< arrival: the kernel's receive timestamp when enabled, else now
};

class UdpSocket {
 public:
  UdpSocket() = default;
  /// A non-blocking socket bound to `at` (port 0: any free port). Throws SocketError naming the
  /// endpoint and `role` ("link A commands"), e.g. "UDP port 4097 on 127.0.1.1 (link A
  /// commands) is already in use".
  static UdpSocket bound(const Endpoint& at, const std::string& role);
  ~UdpSocket();
  UdpSocket(UdpSocket&& o) noexcept : fd_(o.fd_), local_(o.local_), stamps_(o.stamps_) {
    o.fd_ = -1;
  }
  UdpSocket& operator=(UdpSocket&& o) noexcept;
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int fd() const { return fd_; }
  bool open() const { return fd_ >= 0; }
  /// The bound address and port.
  const Endpoint& local() const { return local_; }

  /// Sends one datagram; false when it could not be queued (send buffer full, unreachable).
  bool sendTo(const Endpoint& to, std::span<const uint8_t> bytes) const;
  /// The next waiting datagram into `buf`, or nullopt when none is waiting.
  std::optional<Received> receive(std::span<uint8_t> buf) const;
  /// Asks the kernel to stamp each datagram's arrival (SO_TIMESTAMPNS): Received::at is then
  /// when it reached the socket, not when it was read.
  void enableArrivalTimestamps();

 private:
  int fd_ = -1;
  Endpoint local_;
  bool stamps_ = false;
};

/// An eventfd that wakes a poll from another thread or a signal handler.
class WakeEvent {
 public:
  WakeEvent();
  ~WakeEvent();
  WakeEvent(const WakeEvent&) = delete;
  WakeEvent& operator=(const WakeEvent&) = delete;
  int fd() const { return fd_; }
  /// Async-signal-safe.
  void notify() const;
  /// Consumes pending notifications; true when there were any.
  bool consume() const;

 private:
  int fd_ = -1;
};

/// Waits until one of `fds` is readable or `deadline` passes (nanosecond resolution; EINTR
/// returns early). Marks readable[i] for each fds[i]. Returns false on timeout/interruption.
/// At most kMaxWaitFds descriptors and `readable` at least as long as `fds` (else
/// std::invalid_argument): a larger set is a PollSet.
inline constexpr std::size_t kMaxWaitFds = 64;
bool waitReadable(std::span<const int> fds, Clock::time_point deadline, std::span<bool> readable);

/// A fixed set of descriptors to wait on, of any size (the twin's: one per link, and the format
/// allows hundreds), its storage allocated once here: wait() allocates nothing.
class PollSet {
 public:
  explicit PollSet(std::vector<int> fds);
  ~PollSet();
  PollSet(const PollSet&) = delete;
  PollSet& operator=(const PollSet&) = delete;
  /// Waits as waitReadable does; afterwards readable(i) says whether fds[i] is.
  bool wait(Clock::time_point deadline);
  bool readable(std::size_t i) const;
  std::size_t size() const { return n_; }

 private:
  struct Fds;
  std::unique_ptr<Fds> fds_;
  std::size_t n_ = 0;
};

/// SIGINT, SIGTERM and SIGHUP (the terminal closed) notify `ev` while the object lives (previous
/// handlers restored after).
class StopSignals {
 public:
  explicit StopSignals(const WakeEvent& ev);
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  /// The signal that arrived (0: none).
  static int received();
};

/// Tightens the calling thread's timer slack to 1 us, so that timed waits end on time.
void preciseTimers();

/// Runs the calling thread under SCHED_FIFO at `priority` (1..99) with the process's memory
/// locked, so that a loaded machine does not delay its wake-ups (needs CAP_SYS_NICE, e.g. root).
/// Returns "" on success, else why not (the thread keeps its normal scheduling).
std::string realtimeScheduling(int priority);

}  // namespace fssim::twin
