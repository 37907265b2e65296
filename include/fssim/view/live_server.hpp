#pragma once
/// @file live_server.hpp
/// @brief The live viewer of a running simulation (the twin's `--view PORT`): serves the viewer
/// page over HTTP with a live data source and pushes the recorded state rows and the telemetry
/// to every connected browser as they happen, over server-sent events.
///
/// HTTP (cpp-httplib, bound to 127.0.0.1 unless told otherwise, every connection under
/// HttpLimits, server.hpp):
/// - `GET /` the same page as `fssim view` (viewer/ and the libraries inlined); its embedded data
///   holds the summary, the scene (from the compiled model, scene.hpp) and `live` (where the
///   feed is) instead of frames and plots;
/// - `GET /events` `text/event-stream`: first a `reset` event (the frames and plots of the
///   window kept so far, so a browser that connects late or falls behind starts from the same
///   picture), then a `chunk` event about `send_hz` times a second with what was published since
///   the last one, `end` when the server stops. Each event's data is one JSON object
///   `{frames: {...}, plots: [...], rule_events: [...]}` with the fields of the static page's
///   data (docs/VIEWER.md): the frames carry the rows' thrust_<name> columns (the plumes), and
///   rule_events the 85 deg rule's events as summary.json writes them (the page's marks).
///
/// Threads: publish*() are called by ONE producer thread (the simulation's). They copy into
/// preallocated single-producer queues and return: no lock, no allocation, no system call; when
/// a queue is full the row (or datagram) is dropped and counted. A pump thread drains the queues
/// `send_hz` times a second, poses the model from the rows (FramePoser: MuJoCo's own poses, as
/// the static page), groups the columns into the static page's plots, encodes one event and
/// hands it to every browser's bounded queue; a browser whose queue is full loses its queue and
/// is sent a `reset` instead (slow browsers never slow the pump, let alone the simulation).
/// The HTTP threads only write queued events to their sockets.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "fssim/model/compiled_model.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/view/server.hpp"

namespace fssim::view {

struct LiveOptions {
  std::string address = "127.0.0.1";  ///< local address to serve on
  int port = 0;                       ///< 0: one the system picks (see LiveServer::port)
  /// Shown as the run summary (scenario, testbed, seed, ...); the testbed and bearing model are
  /// added from the compiled model when absent.
  nlohmann::json summary = nlohmann::json::object();
  double send_hz = 20.0;          ///< events per second to the browsers, (0, 1000]
  int row_capacity = 8192;        ///< rows the publish queue holds (power of two)
  int telemetry_capacity = 4096;  ///< datagrams the publish queue holds (power of two)
  int window_rows = 12000;        ///< rows kept for a reset and drawn by the page (its window)
  int client_queue = 64;          ///< events queued per browser before it is reset
  int max_clients = 4;            ///< browsers connected to /events at once (more: 503)
  /// Per-connection limits; `workers` is max_clients + 4 whatever it says here (every browser's
  /// stream holds one).
  HttpLimits http;
};

/// Counters since the start (any thread may read them).
struct LiveStats {
  long rows_published = 0;       ///< rows handed to publish
  long rows_dropped = 0;         ///< rows the full queue refused
  long telemetry_published = 0;  ///< datagrams handed to publish
  long telemetry_dropped = 0;    ///< datagrams the full queue refused
  long telemetry_late = 0;       ///< datagrams older than one already sent (plots keep time order)
  long rule_events_published = 0;  ///< 85 deg rule events handed to publish (isRuleEvent)
  long rule_events_dropped = 0;    ///< rule events the full queue refused
  long rows_sent = 0;            ///< rows the pump encoded into events
  long events = 0;               ///< chunk events encoded
  long resets = 0;               ///< reset events sent (new or slow browsers)
  int clients = 0;               ///< browsers connected now
};

class LiveServer {
 public:
  /// Binds `opt.address`:`opt.port` and starts serving. `columns`: the names of a published
  /// row's values, the state CSV's (RunRecorder::columns(): t, the base pose, q_<link>, ...,
  /// and thrust_<thruster> when the model has thrusters: the page's plumes).
  /// Throws fssim::InputError (key --view: the port; --view-address: the address) when it cannot
  /// bind, std::invalid_argument for bad
  /// options or columns the page cannot pose the model from.
  LiveServer(CompiledModelPtr cm, std::vector<std::string> columns, const LiveOptions& opt = {});
  /// stop().
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  int port() const;         ///< the port bound
  std::string url() const;  ///< http://ADDRESS:PORT/

  /// One recorded row (columns().size() values). Never blocks, never allocates.
  void publishRow(std::span<const double> row);
  /// Datagrams the ground station accepted (Simulation::receivedTelemetry()). Same guarantees.
  void publishTelemetry(std::span<const ReceivedTelemetry> received);
  /// A step's firmware command events (Simulation::commandEvents()): the 85 deg rule's
  /// (isRuleEvent, rule_events.hpp) are queued (telemetry_capacity of them), the others ignored.
  /// Same guarantees.
  void publishRuleEvents(std::span<const devices::CommandEvent> events);
  /// Both: a row and the datagrams received since the previous call.
  void publish(std::span<const double> row, std::span<const ReceivedTelemetry> received = {}) {
    publishTelemetry(received);
    publishRow(row);
  }

  /// Encodes and sends what is queued now, on the calling thread (the pump does it `send_hz`
  /// times a second; a run calls it once at its end). Not from the producer's hot loop.
  void flush();
  /// Sends what is queued, then `end`, closes the browsers' streams and stops serving.
  /// Idempotent; publish* after it are dropped.
  void stop();

  const std::vector<std::string>& columns() const;
  LiveStats stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fssim::view
