#pragma once
// The viewer servers' HTTP core (internal to sim/view): cpp-httplib's Server with every
// connection served under HttpLimits (server.hpp). cpp-httplib 0.11.4 (Debian) has no limit of
// its own on the number of headers, the number of ranges, the time a request may take to arrive
// or the connections waiting for a worker; GuardedHttp serves each connection itself (its own
// Stream with a request deadline and a byte budget, its own task queue with a bounded queue and
// an immediate 503 beyond it), checks the Host header and drops Range headers before routing.

#include <httplib.h>
#undef _res  // <resolv.h>'s macro (httplib.h includes it) clashes with Eigen's names

#include <atomic>
#include <string>
#include <vector>

#include "fssim/view/server.hpp"

namespace fssim::view {

/// Counts since the start (any thread).
struct HttpGuardStats {
  long requests = 0;
  long refused_busy = 0;  ///< 503: every worker busy and the queue full
  long refused_host = 0;  ///< 403: Host header not ours
  long cut_slow = 0;      ///< closed: the request did not arrive in time
  long cut_large = 0;     ///< closed: the request was larger than max_request_bytes
};

class GuardedHttp : public httplib::Server {
 public:
  explicit GuardedHttp(const HttpLimits& limits);
  ~GuardedHttp() override;

  /// Binds `address`:`port` (0: any free). Returns the port; throws fssim::InputError naming
  /// `port_flag` (range, port in use) or `bind_flag` (the address is not this machine's).
  int bindOrThrow(const std::string& address, int port, const std::string& bind_flag,
                  const std::string& port_flag);
  /// Serves `*page` at / and /index.html, 204 at /favicon.ico.
  void servePage(const std::string* page);
  /// Responses under `path` may stream for ever (no response deadline): the event stream.
  void allowStreaming(std::string path) { streaming_.push_back(std::move(path)); }
  const HttpLimits& limits() const { return limits_; }
  HttpGuardStats stats() const;

  /// Whether a request's Host header value is ours (server.hpp, HttpLimits).
  static bool hostAllowed(const std::string& host, const std::string& bound, int port);

 private:
  bool process_and_close_socket(socket_t sock) override;
  void serveConnection(int fd);

  HttpLimits limits_;
  std::string address_;
  int port_ = -1;
  std::vector<std::string> streaming_;
  std::atomic<long> requests_{0}, refused_busy_{0}, refused_host_{0}, cut_slow_{0}, cut_large_{0};
};

}  // namespace fssim::view
