#include "fssim/view/server.hpp"

#include <fmt/format.h>
#include <httplib.h>
#undef _res  // <resolv.h>'s macro (httplib.h includes it) clashes with Eigen's names
#include <pthread.h>

#include <csignal>
#include <thread>

#include "fssim/model/yaml_util.hpp"

namespace fssim::view {

struct PageServer::Impl {
  std::string page;
  httplib::Server http;
};

PageServer::PageServer(std::string page) : impl_(std::make_unique<Impl>()) {
  impl_->page = std::move(page);
  Impl* im = impl_.get();
  const auto answer = [im](const httplib::Request&, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    res.set_content(im->page, "text/html; charset=utf-8");
  };
  im->http.Get("/", answer);
  im->http.Get("/index.html", answer);
  im->http.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) {
    res.status = 204;  // no icon (and no error in the browser's console)
  });
  im->http.set_read_timeout(5, 0);
  im->http.set_write_timeout(5, 0);
  im->http.set_keep_alive_max_count(20);
}

PageServer::~PageServer() = default;

int PageServer::bind(const std::string& address, int port) {
  if (port < 0 || port > 65535)
    throw InputError("command line", 0, "--serve", fmt::format("port {} is not 0-65535", port));
  const int bound = port == 0 ? impl_->http.bind_to_any_port(address)
                              : (impl_->http.bind_to_port(address, port) ? port : -1);
  if (bound <= 0)
    throw InputError(
        "command line", 0, "--bind",
        fmt::format("cannot listen on {}:{} (address not local, or port in use)", address, port));
  return bound;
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

}  // namespace fssim::view
