#pragma once
/// @file server.hpp
/// @brief A tiny HTTP server for the viewer page (cpp-httplib, Debian libcpp-httplib-dev):
/// GET / (and /index.html) answers the page, /favicon.ico 204 (none), anything else 404. Bound to
/// 127.0.0.1 unless told otherwise. Both viewer servers (this one and the live feed,
/// live_server.hpp) serve every connection under HttpLimits (docs/VIEWER.md, "Serving"): a browser,
/// or anything else that connects, cannot make them allocate or send more than a bounded amount
/// per request, nor hold their workers for ever.

#include <cstddef>
#include <memory>
#include <string>

namespace fssim::view {

/// What one connection may cost a viewer server. Each bound holds whatever the client sends:
/// - a request (line, headers, body) larger than `max_request_bytes` is answered 400 and closed;
/// - a request not complete `request_timeout` seconds after its first byte, or silent for
///   `idle_timeout` seconds inside it, is closed (a client sending one byte every few seconds
///   holds a worker at most `request_timeout`);
/// - a response (the event stream excepted) not written within `response_timeout`, or a write
///   blocked for `write_timeout`, ends the connection;
/// - `Range` headers are ignored: every answer is the whole resource, once (RFC 9110 lets a
///   server ignore ranges), so a request with many ranges costs what a plain one costs;
/// - the `Host` header must name the bound address, `localhost`, 127.0.0.1 or [::1] (any IPv4
///   literal when bound to 0.0.0.0), with the bound port if it gives one: anything else (a DNS
///   rebinding page's own domain) is answered 403;
/// - `workers` connections are served at once and `queue` more wait for one; a connection beyond
///   those is answered 503 at once and closed.
struct HttpLimits {
  int workers = 8;
  int queue = 16;
  double request_timeout = 5.0;    ///< [s]
  double idle_timeout = 2.0;       ///< [s]
  double write_timeout = 5.0;      ///< [s]
  double response_timeout = 60.0;  ///< [s]
  double keep_alive = 2.0;         ///< [s] an idle kept-alive connection is closed after this
  int keep_alive_requests = 20;    ///< requests per connection at most
  std::size_t max_request_bytes = 16384;
};

class PageServer {
 public:
  explicit PageServer(std::string page, const HttpLimits& limits = {});
  ~PageServer();
  PageServer(const PageServer&) = delete;
  PageServer& operator=(const PageServer&) = delete;

  /// Binds `address`:`port` (port 0: one the system picks). Returns the port. Throws
  /// fssim::InputError naming `port_flag` when the port is out of range or in use, `bind_flag`
  /// when the address is not one of this machine's.
  int bind(const std::string& address, int port, const std::string& bind_flag = "--bind",
           const std::string& port_flag = "--serve");
  /// Serves until stop(); returns false when the server failed.
  bool run();
  /// Stops run() (any thread).
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Serves `server` (already bound) until SIGINT or SIGTERM arrives; the signals are blocked in
/// every thread and taken by one waiting thread, which stops the server. Returns run()'s result.
bool serveUntilSignal(PageServer& server);

/// The warning a server bound to `address` deserves ("" for a loopback address): anything else
/// serves the run's data to every host that can reach this machine, without authentication.
/// `who` and `flag` name the command and its flag ("fssim view", "--bind").
std::string exposureWarning(const std::string& address, const std::string& who,
                            const std::string& flag);

}  // namespace fssim::view
