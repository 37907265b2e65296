#pragma once
// A minimal WebDriver client for the viewer's browser tests: starts Debian's chromedriver on a
// loopback port (its own process group, so chromium goes with it), opens a headless Chromium
// session (software rendering, no network, fresh profile) and speaks the W3C WebDriver JSON
// protocol over HTTP (cpp-httplib). Every request is bounded in time.

#include <fcntl.h>
#include <httplib.h>
#undef _res  // <resolv.h>'s macro (httplib.h includes it) clashes with Eigen's names
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "base64.hpp"  // beside this file (the benchmarks include it too)
#include "fssim/render/image.hpp"
#include "fssim/util/atomic_file.hpp"

extern char** environ;

namespace fssim::test {

inline const char* kChromium = "/usr/bin/chromium";
inline const char* kChromedriver = "/usr/bin/chromedriver";

inline bool haveChromium() {
  return ::access(kChromium, X_OK) == 0 && ::access(kChromedriver, X_OK) == 0;
}

// A free loopback port (the system's pick; released just before chromedriver takes it).
inline int freeLoopbackPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    throw std::runtime_error("no free loopback port");
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

class Browser {
 public:
  /// Starts chromedriver and a headless Chromium of `width` x `height`; `profile` is a fresh
  /// folder for the user data.
  Browser(const std::filesystem::path& profile, int width, int height) {
    port_ = freeLoopbackPort();
    std::filesystem::create_directories(profile);
    startDriver(profile / "chromedriver.log");
    http_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    http_->set_connection_timeout(2, 0);
    http_->set_read_timeout(60, 0);
    waitReady();
    nlohmann::json args = {"--headless=new",
                           "--no-sandbox",
                           "--disable-gpu",
                           "--disable-quic",
                           "--no-first-run",
                           "--disable-background-networking",
                           "--disable-component-update",
                           "--disable-sync",
                           "--disable-dev-shm-usage",
                           "--use-angle=swiftshader",
                           "--enable-unsafe-swiftshader",
                           "--hide-scrollbars",
                           "--force-device-scale-factor=1",
                           "--user-data-dir=" + (profile / "chrome").string(),
                           "--window-size=" + std::to_string(width) + "," + std::to_string(height)};
    const nlohmann::json caps = {
        {"capabilities",
         {{"alwaysMatch",
           {{"browserName", "chrome"},
            {"goog:loggingPrefs", {{"browser", "ALL"}}},
            {"goog:chromeOptions", {{"binary", kChromium}, {"args", args}}}}}}}};
    const nlohmann::json r = call("POST", "/session", caps);
    session_ = r["value"]["sessionId"].get<std::string>();
    // --window-size includes the (invisible) window frame: make the viewport width x height.
    const nlohmann::json frame =
        run("return [outerWidth - innerWidth, outerHeight - innerHeight];");
    call("POST", path("/window/rect"),
         {{"width", width + frame[0].get<int>()}, {"height", height + frame[1].get<int>()}});
  }

  ~Browser() {
    if (!session_.empty() && http_) http_->Delete(("/session/" + session_).c_str());
    if (pid_ > 0) {
      ::kill(-pid_, SIGTERM);  // chromedriver's process group: the driver and its browser
      int status = 0;
      for (int i = 0; i < 50 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      ::kill(-pid_, SIGKILL);
      ::waitpid(pid_, &status, WNOHANG);
    }
  }
  Browser(const Browser&) = delete;
  Browser& operator=(const Browser&) = delete;

  void open(const std::string& url) { call("POST", path("/url"), {{"url", url}}); }

  /// Runs `script` (a function body; `arguments` holds `args`) and returns its value.
  nlohmann::json run(const std::string& script, nlohmann::json args = nlohmann::json::array()) {
    return call("POST", path("/execute/sync"), {{"script", script}, {"args", args}})["value"];
  }
  /// Same for a script that calls arguments[arguments.length - 1](value) when done.
  nlohmann::json runAsync(const std::string& script,
                          nlohmann::json args = nlohmann::json::array()) {
    return call("POST", path("/execute/async"), {{"script", script}, {"args", args}})["value"];
  }
  void setScriptTimeout(int ms) { call("POST", path("/timeouts"), {{"script", ms}}); }

  /// Waits (bounded) until `condition` (a JS expression) is true.
  bool waitFor(const std::string& condition, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (run("return !!(" + condition + ");").get<bool>()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  /// The viewport as an image.
  Image screenshot(const std::filesystem::path& file) {
    const std::string png = base64Decode(call("GET", path("/screenshot"))["value"]);
    writeFileAtomic(file, png);
    return readPng(file);
  }

  /// A left click at viewport pixel (x, y) (W3C actions: a mouse).
  void click(int x, int y) {
    const nlohmann::json actions = {
        {"actions",
         {{{"type", "pointer"},
           {"id", "mouse"},
           {"parameters", {{"pointerType", "mouse"}}},
           {"actions",
            {{{"type", "pointerMove"}, {"duration", 0}, {"x", x}, {"y", y}, {"origin", "viewport"}},
             {{"type", "pointerDown"}, {"button", 0}},
             {{"type", "pointerUp"}, {"button", 0}}}}}}}};
    call("POST", path("/actions"), actions);
  }

  /// Browser console entries since the last call (level, message).
  nlohmann::json consoleLog() {
    return call("POST", path("/se/log"), {{"type", "browser"}})["value"];
  }

 private:
  std::string path(const std::string& p) const { return "/session/" + session_ + p; }

  nlohmann::json call(const std::string& method, const std::string& p,
                      const nlohmann::json& body = nlohmann::json::object()) {
    httplib::Result r = method == "GET" ? http_->Get(p.c_str())
                                        : http_->Post(p.c_str(), body.dump(), "application/json");
    if (!r) throw std::runtime_error("chromedriver did not answer " + method + " " + p);
    nlohmann::json j = nlohmann::json::parse(r->body, nullptr, false);
    if (r->status != 200 || j.is_discarded())
      throw std::runtime_error("chromedriver: " + method + " " + p + " -> " +
                               std::to_string(r->status) + ": " + r->body.substr(0, 2000));
    return j;
  }

  void startDriver(const std::filesystem::path& log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawnattr_t at;
    posix_spawnattr_init(&at);
    posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP);
    posix_spawnattr_setpgroup(&at, 0);
    const std::string port = "--port=" + std::to_string(port_);
    char* argv[] = {const_cast<char*>(kChromedriver), const_cast<char*>(port.c_str()),
                    const_cast<char*>("--allowed-ips=127.0.0.1"), nullptr};
    const int rc = posix_spawn(&pid_, kChromedriver, &fa, &at, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&at);
    if (rc != 0) throw std::runtime_error("cannot start chromedriver");
  }

  void waitReady() {
    for (int i = 0; i < 100; ++i) {  // <= 10 s
      if (auto r = http_->Get("/status"); r && r->status == 200) return;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    throw std::runtime_error("chromedriver did not start");
  }

  int port_ = 0;
  pid_t pid_ = -1;
  std::unique_ptr<httplib::Client> http_;
  std::string session_;
};

}  // namespace fssim::test
