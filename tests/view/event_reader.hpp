#pragma once
// A browser's side of the live feed for the tests: reads GET /events of a LiveServer on loopback
// (cpp-httplib) on its own thread and keeps every server-sent event (name, JSON data); and the
// frames of a sequence of events put together (a reset replaces, a chunk appends), as the page
// does.

#include <httplib.h>
#undef _res  // <resolv.h>'s macro (httplib.h includes it) clashes with Eigen's names

#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "view/base64.hpp"

namespace fssim::test {

struct SseEvent {
  std::string name;
  nlohmann::json data;
};

class EventReader {
 public:
  explicit EventReader(int port) : cli_("127.0.0.1", port) {
    cli_.set_connection_timeout(2, 0);
    cli_.set_read_timeout(20, 0);  // the server sends a comment every second when idle
    thread_ = std::thread([this] {
      auto res = cli_.Get("/events", [this](const char* d, std::size_t n) {
        std::lock_guard<std::mutex> lk(m_);
        buf_.append(d, n);
        parse();
        return !stop_;
      });
      status_ = res ? res->status : -1;
      done_ = true;
    });
  }
  ~EventReader() {
    stop_ = true;
    cli_.stop();
    if (thread_.joinable()) thread_.join();
  }
  EventReader(const EventReader&) = delete;
  EventReader& operator=(const EventReader&) = delete;

  /// Waits (bounded) for the stream to end.
  bool waitDone(double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!done_ && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done_;
  }
  std::vector<SseEvent> events() {
    std::lock_guard<std::mutex> lk(m_);
    return events_;
  }
  std::size_t count() const { return count_; }  ///< events so far
  int status() const { return status_; }

 private:
  // Complete events ("...\n\n") out of the buffer; comments (":...") are skipped.
  void parse() {
    for (std::size_t end; (end = buf_.find("\n\n")) != std::string::npos;) {
      const std::string block = buf_.substr(0, end);
      buf_.erase(0, end + 2);
      SseEvent ev;
      std::string data;
      std::size_t at = 0;
      while (at <= block.size()) {
        std::size_t nl = block.find('\n', at);
        if (nl == std::string::npos) nl = block.size();
        const std::string line = block.substr(at, nl - at);
        if (line.rfind("event: ", 0) == 0) ev.name = line.substr(7);
        if (line.rfind("data: ", 0) == 0) data += line.substr(6);
        at = nl + 1;
      }
      if (ev.name.empty()) continue;
      ev.data = nlohmann::json::parse(data, nullptr, false);
      events_.push_back(std::move(ev));
      count_ = events_.size();
    }
  }

  httplib::Client cli_;
  std::thread thread_;
  std::mutex m_;
  std::string buf_;
  std::vector<SseEvent> events_;
  std::atomic<bool> stop_{false}, done_{false};
  std::atomic<int> status_{0};
  std::atomic<std::size_t> count_{0};
};

/// Frames put together from events, as the page keeps them.
struct FeedFrames {
  std::vector<double> t;
  std::vector<float> pose, site_pos, camera_pose;
  int resets = 0, chunks = 0;
};

inline FeedFrames assembleFrames(const std::vector<SseEvent>& events) {
  FeedFrames f;
  for (const SseEvent& e : events) {
    if (e.name != "reset" && e.name != "chunk") continue;
    if (e.name == "reset") {
      f = FeedFrames{{}, {}, {}, {}, f.resets + 1, f.chunks};
    } else {
      ++f.chunks;
    }
    const auto& fr = e.data["frames"];
    const auto add = [](auto& to, const auto& from) {
      to.insert(to.end(), from.begin(), from.end());
    };
    add(f.t, decodeArray<double>(fr["t"].get<std::string>()));
    add(f.pose, decodeArray<float>(fr["pose"].get<std::string>()));
    add(f.site_pos, decodeArray<float>(fr["site_pos"].get<std::string>()));
    add(f.camera_pose, decodeArray<float>(fr["camera_pose"].get<std::string>()));
  }
  return f;
}

}  // namespace fssim::test
