#pragma once
/// @file server.hpp
/// @brief A tiny HTTP server for the viewer page (cpp-httplib, Debian libcpp-httplib-dev):
/// GET / (and /index.html) answers the page, /favicon.ico 204 (none), anything else 404. Bound to
/// 127.0.0.1 unless told otherwise; a bounded thread pool (cpp-httplib's), short read/write
/// timeouts.

#include <memory>
#include <string>

namespace fssim::view {

class PageServer {
 public:
  explicit PageServer(std::string page);
  ~PageServer();
  PageServer(const PageServer&) = delete;
  PageServer& operator=(const PageServer&) = delete;

  /// Binds `address`:`port` (port 0: one the system picks). Returns the port. Throws
  /// fssim::InputError (key --bind / --serve) when it cannot bind.
  int bind(const std::string& address, int port);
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

}  // namespace fssim::view
