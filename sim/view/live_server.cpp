// The live viewer's server: publish queues, the pump, the browsers' event streams
// (live_server.hpp).
#include "fssim/view/live_server.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "fssim/simulation/rule_events.hpp"
#include "fssim/view/page.hpp"
#include "view/http_guard.hpp"
#include "view/live_feed.hpp"
#include "view/spsc_ring.hpp"

namespace fssim::view {

namespace {

using Event = std::shared_ptr<const std::string>;

Event sse(const char* name, const std::string& data) {
  return std::make_shared<const std::string>(fmt::format("event: {}\ndata: {}\n\n", name, data));
}

// One browser on /events: the events queued for it (bounded), or a reset owed to it.
struct Client {
  std::mutex m;
  std::condition_variable cv;
  std::deque<Event> q;
  bool needs_reset = true;  ///< new, or fell behind: its next event is the whole window
  bool closed = false;      ///< the server is stopping: write what is queued, then end
};

// Every browser's stream holds a worker; the page and a few more requests need the rest.
HttpLimits liveLimits(const LiveOptions& o) {
  HttpLimits l = o.http;
  l.workers = o.max_clients + 4;
  return l;
}

bool powerOfTwo(int n) { return n > 0 && (n & (n - 1)) == 0; }

void checkOptions(const LiveOptions& o) {
  if (!(o.send_hz >= 0.0 && o.send_hz <= 1000.0))
    throw std::invalid_argument("LiveOptions::send_hz must be in [0, 1000] (0: flush by hand)");
  if (!powerOfTwo(o.row_capacity) || !powerOfTwo(o.telemetry_capacity))
    throw std::invalid_argument("LiveOptions: the queue capacities must be powers of two");
  if (o.client_queue < 1 || o.max_clients < 1 || o.window_rows < 2)
    throw std::invalid_argument("LiveOptions: client_queue, max_clients >= 1, window_rows >= 2");
}

}  // namespace

struct LiveServer::Impl {
  Impl(CompiledModelPtr cm, std::vector<std::string> columns, const LiveOptions& o)
      : opt(o),
        feed(std::move(cm), std::move(columns), o.window_rows),
        rows(static_cast<std::size_t>(o.row_capacity), feed.columns().size()),
        datagrams(static_cast<std::size_t>(o.telemetry_capacity), 1),
        rule_events(static_cast<std::size_t>(o.telemetry_capacity), 1),
        http(liveLimits(o)) {}

  LiveOptions opt;
  LiveFeed feed;  // the pump's (under pump_m)
  SpscRing<double> rows;
  SpscRing<LiveDatagram> datagrams;
  SpscRing<devices::CommandEvent> rule_events;
  std::atomic<long> rows_published{0}, rows_dropped{0}, dg_published{0}, dg_dropped{0},
      ev_published{0}, ev_dropped{0};
  std::atomic<bool> stopped{false};

  std::mutex pump_m;  // the feed and the pump's buffers
  std::vector<double> row_buf;
  std::vector<LiveDatagram> dg_buf;
  std::vector<devices::CommandEvent> ev_buf;
  long rows_sent = 0, events = 0, resets = 0;

  std::mutex clients_m;
  std::vector<std::shared_ptr<Client>> clients;

  std::string page;
  GuardedHttp http;
  int port = 0;
  std::thread http_thread, pump_thread;
  std::mutex wake_m;
  std::condition_variable wake;

  void pumpOnce();
  void deliver(const Event& chunk, bool reset_all);
  void serveEvents(const httplib::Request&, httplib::Response& res);
  void pumpLoop();
};

// Drains the queues into the feed, encodes one chunk and hands it (or a reset) to every browser.
void LiveServer::Impl::pumpOnce() {
  std::lock_guard<std::mutex> lk(pump_m);
  row_buf.clear();
  dg_buf.clear();
  ev_buf.clear();
  const std::size_t n = rows.popAll(&row_buf);
  const std::size_t nd = datagrams.popAll(&dg_buf);
  const std::size_t ne = rule_events.popAll(&ev_buf);
  bool reset_all = false;
  Event chunk;
  if (n > 0 || nd > 0 || ne > 0) {
    reset_all = feed.add(row_buf, dg_buf, ev_buf);
    rows_sent += static_cast<long>(n);
    if (!reset_all) {
      chunk = sse("chunk", feed.lastChunk());
      ++events;
    }
  }
  deliver(chunk, reset_all);
}

void LiveServer::Impl::deliver(const Event& chunk, bool reset_all) {
  std::lock_guard<std::mutex> lk(clients_m);
  Event reset;  // made once per pump, for every browser that needs it
  for (const auto& c : clients) {
    std::lock_guard<std::mutex> ck(c->m);
    if (reset_all) c->needs_reset = true;
    if (!c->needs_reset && chunk) {
      if (c->q.size() >= static_cast<std::size_t>(opt.client_queue)) {
        c->q.clear();  // fell behind: start it again from the window
        c->needs_reset = true;
      } else {
        c->q.push_back(chunk);
      }
    }
    if (c->needs_reset && feed.windowRows() > 0) {
      if (!reset) reset = sse("reset", feed.window());
      c->q.push_back(reset);
      c->needs_reset = false;
      ++resets;
    }
    c->cv.notify_one();
  }
}

// The event stream of one browser: its queued events, a comment every second when idle (that
// also finds a closed connection), `end` when the server stops.
void LiveServer::Impl::serveEvents(const httplib::Request&, httplib::Response& res) {
  auto c = std::make_shared<Client>();
  {
    std::lock_guard<std::mutex> lk(clients_m);
    if (stopped || clients.size() >= static_cast<std::size_t>(opt.max_clients)) {
      res.status = 503;
      res.set_content(stopped ? "stopped" : "too many live viewers", "text/plain");
      return;
    }
    clients.push_back(c);
  }
  res.set_header("Cache-Control", "no-store");
  res.set_header("X-Accel-Buffering", "no");
  res.set_chunked_content_provider(
      "text/event-stream",
      [c](std::size_t, httplib::DataSink& sink) {
        std::unique_lock<std::mutex> lk(c->m);
        c->cv.wait_for(lk, std::chrono::seconds(1), [&] { return !c->q.empty() || c->closed; });
        if (c->q.empty()) {
          lk.unlock();
          if (c->closed) {
            sink.done();
            return true;
          }
          return sink.write(":\n\n", 3);
        }
        const Event ev = c->q.front();
        c->q.pop_front();
        lk.unlock();
        return sink.write(ev->data(), ev->size());
      },
      [this, c](bool) {
        std::lock_guard<std::mutex> lk(clients_m);
        clients.erase(std::remove(clients.begin(), clients.end(), c), clients.end());
      });
}

void LiveServer::Impl::pumpLoop() {
  const auto period = std::chrono::duration<double>(1.0 / opt.send_hz);
  auto next = std::chrono::steady_clock::now();
  while (!stopped) {
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    {
      std::unique_lock<std::mutex> lk(wake_m);
      wake.wait_until(lk, next, [&] { return stopped.load(); });
    }
    if (stopped) break;
    pumpOnce();
    const auto now = std::chrono::steady_clock::now();
    if (next < now) next = now;  // a slow encode does not make the pump race to catch up
  }
}

LiveServer::LiveServer(CompiledModelPtr cm, std::vector<std::string> columns,
                       const LiveOptions& opt) {
  checkOptions(opt);
  impl_ = std::make_unique<Impl>(std::move(cm), std::move(columns), opt);
  Impl* im = impl_.get();
  const PageAssets assets = loadPageAssets();
  nlohmann::ordered_json data = im->feed.pageData(opt.summary, opt.send_hz);
  for (const auto& [k, v] : assets.versions.items()) data["viewer"][k] = v;
  im->page = renderPage(data, assets);
  im->http.servePage(&im->page);
  im->http.Get("/events",
               [im](const httplib::Request& q, httplib::Response& r) { im->serveEvents(q, r); });
  im->http.allowStreaming("/events");
  im->port = im->http.bindOrThrow(opt.address, opt.port, "--view-address", "--view");
  im->http_thread = std::thread([im] { im->http.listen_after_bind(); });
  // Until it listens: a stop() before that would not reach it (cpp-httplib).
  for (int i = 0; i < 500 && !im->http.is_running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  if (opt.send_hz > 0) im->pump_thread = std::thread([im] { im->pumpLoop(); });
}

LiveServer::~LiveServer() { stop(); }

int LiveServer::port() const { return impl_->port; }

std::string LiveServer::url() const {
  return fmt::format("http://{}:{}/", impl_->opt.address, impl_->port);
}

const std::vector<std::string>& LiveServer::columns() const { return impl_->feed.columns(); }

void LiveServer::publishRow(std::span<const double> row) {
  Impl& im = *impl_;
  im.rows_published.fetch_add(1, std::memory_order_relaxed);
  if (row.size() != im.rows.width() || im.stopped.load(std::memory_order_relaxed) ||
      !im.rows.push(row.data()))
    im.rows_dropped.fetch_add(1, std::memory_order_relaxed);
}

void LiveServer::publishTelemetry(std::span<const ReceivedTelemetry> received) {
  Impl& im = *impl_;
  for (const ReceivedTelemetry& rx : received) {
    const LiveDatagram d{rx.t_sent, rx.link, rx.value.position, rx.value.velocity, rx.value.torque};
    im.dg_published.fetch_add(1, std::memory_order_relaxed);
    if (im.stopped.load(std::memory_order_relaxed) || !im.datagrams.push(&d))
      im.dg_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void LiveServer::publishRuleEvents(std::span<const devices::CommandEvent> events) {
  Impl& im = *impl_;
  for (const devices::CommandEvent& e : events) {
    if (!isRuleEvent(e)) continue;
    im.ev_published.fetch_add(1, std::memory_order_relaxed);
    if (im.stopped.load(std::memory_order_relaxed) || !im.rule_events.push(&e))
      im.ev_dropped.fetch_add(1, std::memory_order_relaxed);
  }
}

void LiveServer::flush() { impl_->pumpOnce(); }

void LiveServer::stop() {
  Impl& im = *impl_;
  if (im.stopped.exchange(true)) return;
  {
    std::lock_guard<std::mutex> lk(im.wake_m);
    im.wake.notify_all();
  }
  if (im.pump_thread.joinable()) im.pump_thread.join();
  im.pumpOnce();  // what was published before stop
  {
    std::lock_guard<std::mutex> lk(im.clients_m);
    const Event end = sse("end", "{}");
    for (const auto& c : im.clients) {
      std::lock_guard<std::mutex> ck(c->m);
      c->q.push_back(end);
      c->closed = true;
      c->cv.notify_one();
    }
  }
  // The streams end once their queues are written (bounded by the write timeout).
  for (int i = 0; i < 300; ++i) {
    {
      std::lock_guard<std::mutex> lk(im.clients_m);
      if (im.clients.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  im.http.stop();
  if (im.http_thread.joinable()) im.http_thread.join();
}

LiveStats LiveServer::stats() const {
  Impl& im = *impl_;
  LiveStats s;
  s.rows_published = im.rows_published.load();
  s.rows_dropped = im.rows_dropped.load();
  s.telemetry_published = im.dg_published.load();
  s.telemetry_dropped = im.dg_dropped.load();
  s.rule_events_published = im.ev_published.load();
  s.rule_events_dropped = im.ev_dropped.load();
  {
    std::lock_guard<std::mutex> lk(im.pump_m);
    s.telemetry_late = im.feed.late();
    s.rows_sent = im.rows_sent;
    s.events = im.events;
    s.resets = im.resets;
  }
  std::lock_guard<std::mutex> lk(im.clients_m);
  s.clients = static_cast<int>(im.clients.size());
  return s;
}

}  // namespace fssim::view
