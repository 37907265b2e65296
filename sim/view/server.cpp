#include "fssim/view/server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <pthread.h>

#include <csignal>
#include <thread>

#include "view/http_guard.hpp"

namespace fssim::view {

struct PageServer::Impl {
  explicit Impl(std::string p, const HttpLimits& l) : page(std::move(p)), http(l) {}
  std::string page;
  GuardedHttp http;
};

PageServer::PageServer(std::string page, const HttpLimits& limits)
    : impl_(std::make_unique<Impl>(std::move(page), limits)) {
  impl_->http.servePage(&impl_->page);
}

PageServer::~PageServer() = default;

int PageServer::bind(const std::string& address, int port, const std::string& bind_flag,
                     const std::string& port_flag) {
  return impl_->http.bindOrThrow(address, port, bind_flag, port_flag);
}

bool PageServer::run() { return impl_->http.listen_after_bind(); }

void PageServer::stop() { impl_->http.stop(); }

bool serveUntilSignal(PageServer& server) {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // the server's threads inherit the mask
  std::thread waiter([&] {
    int sig = 0;
    sigwait(&set, &sig);
    server.stop();
  });
  const bool ok = server.run();
  // run() may end on its own (a failure): wake the waiter.
  pthread_kill(waiter.native_handle(), SIGTERM);
  waiter.join();
  return ok;
}

std::string exposureWarning(const std::string& address, const std::string& who,
                            const std::string& flag) {
  in_addr a{};
  const bool v4 = ::inet_pton(AF_INET, address.c_str(), &a) == 1;
  if ((v4 && (ntohl(a.s_addr) >> 24) == 127) || address == "localhost" || address == "::1")
    return "";
  return fmt::format(
      "{}: warning: {} {} serves the run's data to every host that can reach this machine on "
      "that address, without authentication (the default, 127.0.0.1, serves this machine only)",
      who, flag, address);
}

}  // namespace fssim::view
