// The live feed: a Simulation stepped here publishes its recorded rows and received telemetry
// to a LiveServer on loopback; a reader of the event stream gets back every row's time exactly
// and the very frames the static page makes of the same rows, and every datagram; publish
// neither blocks nor allocates and drops what a full queue cannot take; a browser that stops
// reading is reset, not waited for; a simulation started again restarts the window.
#include "fssim/view/live_server.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cmath>

#include "fssim/render/render_job.hpp"
#include "fssim/simulation/rule_events.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/view/scene.hpp"
#include "support/malloc_counter.hpp"
#include "support/mujoco_guard.hpp"
#include "support/paths.hpp"
#include "view/event_reader.hpp"
#include "view/live_feed.hpp"
#include "view/twin_loop.hpp"

namespace fssim::view {
namespace {

using ::testing::HasSubstr;

bool waitFor(const std::function<bool()>& cond, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

LiveOptions manualFlush() {
  LiveOptions o;
  o.send_hz = 0;  // no pump: the test flushes, so the events are known exactly
  o.summary = {{"scenario", "default"}};
  return o;
}

TEST(LiveServer, StreamsASimulationSteppedHereAsTheStaticPageWouldDrawIt) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "default.yaml");
  test::TwinLoop pub(*sim, 10);
  LiveServer live(sim->modelPtr(), pub.columns(), manualFlush());
  // The page: the viewer with the scene and where the feed is, no frames.
  httplib::Client cli("127.0.0.1", live.port());
  cli.set_read_timeout(5, 0);
  const auto page = cli.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_THAT(page->body, HasSubstr("\"live\":{\"events\":\"events\""));
  EXPECT_THAT(page->body, HasSubstr("\"trail_sites\":[\"D_ee\"]"));
  test::EventReader reader(live.port());
  ASSERT_TRUE(waitFor([&] { return live.stats().clients == 1; }, 5));

  pub.attach(live);
  pub.stepTo(3001, 7);  // 3 s: 301 rows, 30 datagrams per link; an event every 7 rows
  live.stop();
  ASSERT_TRUE(reader.waitDone(10));
  const auto events = reader.events();
  ASSERT_GE(events.size(), 3u);
  EXPECT_EQ(events.front().name, "reset");  // the window so far, then what came after it
  EXPECT_EQ(events.back().name, "end");

  // Every row's time, exactly, and the frames the static page makes of the same rows.
  const int n = pub.published.rows();
  const test::FeedFrames got = test::assembleFrames(events);
  EXPECT_EQ(got.resets, 1);
  ASSERT_EQ(static_cast<int>(got.t.size()), n);
  for (int r = 0; r < n; ++r) EXPECT_EQ(got.t[static_cast<std::size_t>(r)], pub.published.at(r, 0));
  const StateTable table = stateTableOf(pub.published, sim->model().testbed(), "recorded");
  const FrameSet expect = computeFrames(sim->model(), table, 1, nullptr);
  EXPECT_EQ(got.pose, expect.body_pose);
  EXPECT_EQ(got.site_pos, expect.site_pos);
  EXPECT_EQ(got.camera_pose, expect.camera_pose);

  // Every accepted datagram, once, in the telemetry plots (one series per link).
  ASSERT_FALSE(pub.telemetry.empty());
  long values = 0;
  double torque_sum = 0.0, expect_sum = 0.0;
  for (const auto& e : events) {
    if (e.name != "chunk" && e.name != "reset") continue;
    for (const auto& p : e.data["plots"]) {
      if (p["id"] != "telemetry_torque") continue;
      EXPECT_EQ(p["labels"], nlohmann::json({"A", "B", "C", "D"}));
      for (const auto& y : p["y"])
        for (float v : test::decodeArray<float>(y.get<std::string>()))
          if (!std::isnan(v)) {
            ++values;
            torque_sum += v;
          }
    }
  }
  for (const auto& rx : pub.telemetry) expect_sum += rx.value.torque;
  EXPECT_EQ(values, static_cast<long>(pub.telemetry.size()));
  EXPECT_NEAR(torque_sum, expect_sum, 1e-9 * (1.0 + std::abs(expect_sum)));

  const LiveStats st = live.stats();
  EXPECT_EQ(st.rows_published, n);
  EXPECT_EQ(st.rows_dropped, 0);
  EXPECT_EQ(st.rows_sent, n);
  EXPECT_EQ(st.telemetry_published, static_cast<long>(pub.telemetry.size()));
  EXPECT_EQ(st.telemetry_dropped + st.telemetry_late, 0);
}

TEST(LiveServer, PublishNeverAllocatesAndDropsWhatAFullQueueCannotTake) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "default.yaml");
  StateSampler sampler(sim->model());
  LiveOptions o = manualFlush();
  o.row_capacity = 16;
  LiveServer live(sim->modelPtr(), sampler.columns(), o);
  std::vector<double> row(static_cast<std::size_t>(sampler.cols()));
  sim->updateDevices();
  sampler.sample(sim->mj(), sim->data(), sim->time(), sim->outputTorques().data(), row.data());
  const std::vector<double> short_row(row.begin(), row.end() - 1);
  const ReceivedTelemetry rx[2] = {{0, 0.0, 0.001, {0.1f, 0.2f, 0.3f, 0.0f}},
                                   {1, 0.0, 0.001, {0.4f, 0.5f, 0.6f, 0.0f}}};
  using Kind = devices::CommandEvent::Kind;
  const devices::CommandEvent ev[2] = {{0, Kind::Refused, 1, 0.0, 0.1f}, {1, Kind::Taken, 2, 0.0}};
  test::startCountingAllocations();
  for (int i = 0; i < 40; ++i) {
    row[0] = 0.01 * i;
    live.publish(row, rx);
    live.publishRuleEvents(ev);  // the rule's (the first) queued, the other ignored
  }
  live.publishRow(short_row);  // not a row of these columns: dropped
  const long allocations = test::stopCountingAllocations();
  EXPECT_EQ(allocations, 0);
  LiveStats st = live.stats();
  EXPECT_EQ(st.rows_published, 41);
  EXPECT_EQ(st.rows_dropped, 41 - 16);
  EXPECT_EQ(st.telemetry_published, 80);
  EXPECT_EQ(st.telemetry_dropped, 0);
  EXPECT_EQ(st.rule_events_published, 40);
  EXPECT_EQ(st.rule_events_dropped, 0);
  live.flush();
  st = live.stats();
  EXPECT_EQ(st.rows_sent, 16);
  // The second datagram of each link at the same tick time is kept (time order holds).
  EXPECT_EQ(st.telemetry_late, 0);
  live.publishRow(row);  // the queue has room again
  EXPECT_EQ(live.stats().rows_dropped, 41 - 16);
}

// A client that asks for the events and never reads them (a tiny receive buffer).
int stalledClient(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = htons(static_cast<uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) return -1;
  const std::string req = "GET /events HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  if (::send(fd, req.data(), req.size(), 0) != static_cast<ssize_t>(req.size())) return -1;
  return fd;
}

TEST(LiveServer, ABrowserThatStopsReadingIsResetNotWaitedFor) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "default.yaml");
  StateSampler sampler(sim->model());
  LiveOptions o = manualFlush();
  o.client_queue = 8;
  o.window_rows = 64;
  LiveServer live(sim->modelPtr(), sampler.columns(), o);
  test::EventReader healthy(live.port());
  const int stalled = stalledClient(live.port());
  ASSERT_GE(stalled, 0);
  ASSERT_TRUE(waitFor([&] { return live.stats().clients == 2; }, 5));
  std::vector<double> row(static_cast<std::size_t>(sampler.cols()));
  sim->updateDevices();
  sampler.sample(sim->mj(), sim->data(), sim->time(), sim->outputTorques().data(), row.data());
  // Events of 50 rows until the stalled stream's socket is full and its queue overflows: the
  // pump resets it (a third reset after the two first ones) and goes on. The healthy browser is
  // waited for after each event, so that only the stalled one can fall behind. Bounded: 40 MB.
  constexpr int kRowsPerEvent = 50;
  int rows_sent = 0, events = 0;
  for (; events < 2000 && live.stats().resets < 3; ++events) {
    for (int r = 0; r < kRowsPerEvent; ++r, ++rows_sent) {
      row[0] = 0.01 * rows_sent;
      live.publishRow(row);
    }
    live.flush();
    const std::size_t want = static_cast<std::size_t>(events) + 1;
    ASSERT_TRUE(waitFor([&] { return healthy.count() >= want; }, 10)) << "event " << events;
  }
  EXPECT_EQ(live.stats().resets, 3) << "after " << events << " events";
  ::close(stalled);
  live.stop();
  ASSERT_TRUE(healthy.waitDone(10));
  // The healthy browser got every row, from its one reset on.
  const test::FeedFrames f = test::assembleFrames(healthy.events());
  EXPECT_EQ(f.resets, 1);
  ASSERT_EQ(static_cast<int>(f.t.size()), rows_sent);
  EXPECT_EQ(f.t.back(), 0.01 * (rows_sent - 1));
  EXPECT_EQ(live.stats().rows_dropped, 0);
}

TEST(LiveFeed, ASimulationStartedAgainRestartsTheWindow) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "default.yaml");
  StateSampler sampler(sim->model());
  LiveFeed feed(sim->modelPtr(), sampler.columns(), 100);
  std::vector<double> row(static_cast<std::size_t>(sampler.cols()));
  sim->updateDevices();
  sampler.sample(sim->mj(), sim->data(), sim->time(), sim->outputTorques().data(), row.data());
  std::vector<double> rows;
  for (int i = 0; i < 200; ++i) {
    row[0] = 0.01 * i;
    rows.insert(rows.end(), row.begin(), row.end());
  }
  EXPECT_FALSE(feed.add(rows, {}));
  EXPECT_LE(feed.windowRows(), 125);  // a window of 100 rows, trimmed a quarter at a time
  const nlohmann::json w = nlohmann::json::parse(feed.window());
  EXPECT_EQ(w["frames"]["count"].get<int>(), feed.windowRows());
  EXPECT_EQ(test::decodeArray<double>(w["frames"]["t"]).back(), 0.01 * 199);
  row[0] = 0.0;  // time goes back: reset() of the simulation
  EXPECT_TRUE(feed.add(row, {}));
  EXPECT_EQ(feed.windowRows(), 1);
  // The page data: the scene of the compiled model, the summary completed from it.
  const auto page = feed.pageData({{"scenario", "x"}}, 20.0);
  EXPECT_EQ(page["scene"], sceneJson(sim->model()));
  EXPECT_EQ(page["summary"]["testbed"], sim->model().testbed().name);
  EXPECT_EQ(page["live"]["window_rows"], 100);
  EXPECT_THROW(LiveFeed(sim->modelPtr(), {"t", "base_y", "base_x"}, 10), std::invalid_argument);
}

// The feed of an actuated run (issue 31, item 5): the recorder's columns carry thrust_<name> of
// every thruster of the model; a chunk's frames carry its rows' thrust (float32, as the static
// page's) and the 85 deg rule's events it took (only those) as summary.json writes them; the
// window keeps the events, a bounded number of them, and drops those no mark shows for any more.
TEST(LiveFeed, ChunksCarryTheRecordedThrustAndTheRulesEvents) {
  test::MujocoWarningGuard guard;
  const auto sim = Simulation::open(test::sourceDir() / "scenarios" / "station_keeping.yaml");
  const Testbed& tb = sim->model().testbed();
  test::TwinLoop twin(*sim, 10);
  std::vector<int> col;
  for (const Thruster& u : tb.base.actuators.thrusters.units) {
    const auto& c = twin.columns();
    ASSERT_NE(std::find(c.begin(), c.end(), "thrust_" + u.name), c.end()) << u.name;
    col.push_back(twin.published.column("thrust_" + u.name));
  }
  ASSERT_EQ(col.size(), 8u);
  LiveFeed feed(sim->modelPtr(), twin.columns(), 60);
  twin.stepTo(1001);  // 101 rows, to t = 1 s
  const std::vector<double>& v = twin.published.values;
  const std::size_t w = twin.published.columns.size(), half = 50 * w;
  feed.add({v.begin(), v.begin() + static_cast<long>(half)}, {});
  using Kind = devices::CommandEvent::Kind;
  const std::vector<devices::CommandEvent> ev = {{1, Kind::Refused, 7, 0.6, 0.5f},
                                                 {0, Kind::Taken, 8, 0.6, 0.5f},
                                                 {2, Kind::LimitStop, 8, 0.7}};
  EXPECT_FALSE(feed.add({v.begin() + static_cast<long>(half), v.end()}, {}, ev));
  const nlohmann::json chunk = nlohmann::json::parse(feed.lastChunk());
  const nlohmann::json rules = {{{"t", 0.6}, {"link", "B"}, {"kind", "refused"}},
                                {{"t", 0.7}, {"link", "C"}, {"kind", "limit_stop"}}};
  EXPECT_EQ(chunk["rule_events"], rules);
  EXPECT_EQ(chunk["rule_events"][0], ruleEventJson(tb, ev[0]));
  ASSERT_EQ(chunk["frames"]["thruster_count"].get<std::size_t>(), col.size());
  const auto thrust = test::decodeArray<float>(chunk["frames"]["thrust"]);
  const int n = twin.published.rows() - 50;
  ASSERT_EQ(thrust.size(), static_cast<std::size_t>(n) * col.size());
  int firing = 0;
  for (int r = 0; r < n; ++r)
    for (std::size_t k = 0; k < col.size(); ++k) {
      const double want = twin.published.at(50 + r, col[k]);
      EXPECT_EQ(thrust[static_cast<std::size_t>(r) * col.size() + k], static_cast<float>(want));
      firing += want > 0 ? 1 : 0;
    }
  EXPECT_GT(firing, 0);
  EXPECT_EQ(nlohmann::json::parse(feed.window())["rule_events"], rules);
  // Many events: the window keeps window_rows (60) of them, a quarter more at most.
  feed.add({}, {}, std::vector<devices::CommandEvent>(200, ev[0]));
  const std::size_t kept = nlohmann::json::parse(feed.window())["rule_events"].size();
  EXPECT_GE(kept, 60u);
  EXPECT_LE(kept, 75u);
  // Rows from 2 s on: the window starts there, the events of 0.6 s show no mark any more.
  std::vector<double> later;
  for (int r = 0; r < 60; ++r) {
    later.insert(later.end(), v.end() - static_cast<long>(w), v.end());
    later[later.size() - w] = 2.0 + 0.01 * r;
  }
  EXPECT_FALSE(feed.add(later, {}));
  EXPECT_EQ(nlohmann::json::parse(feed.window())["rule_events"], nlohmann::json::array());
}

}  // namespace
}  // namespace fssim::view
