#pragma once
// What a twin does with a LiveServer, for the tests (sim/cli/cmd_twin.cpp, attachLiveView):
// steps a Simulation, records it with the one recorder (RunRecorder, as the twin's), publishes
// every state row it records (its row hook: the recorder's columns, with thrust_<name> when the
// model has thrusters) and, after every step, the datagrams the ground station accepted and the
// firmware's command events (the 85 deg rule's reach the page).

#include <span>
#include <vector>

#include "fssim/scenario/state_samples.hpp"
#include "fssim/simulation/run_recorder.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/view/live_server.hpp"

namespace fssim::test {

class TwinLoop : private RecordSink {
 public:
  /// Records a row every `every` steps; nothing is published until attach().
  TwinLoop(Simulation& sim, int every) : sim_(sim), rec_(sim, options(every, this)) {
    published.columns = rec_.columns();
    rec_.setRowHook([this](std::span<const double> row) {
      if (live_) live_->publishRow(row);
      row_.assign(row.begin(), row.end());
      published.values.insert(published.values.end(), row.begin(), row.end());
      if (live_ && flush_every_ > 0 && published.rows() % flush_every_ == 0) live_->flush();
    });
  }
  /// The recorder's columns: what a LiveServer fed by this loop takes.
  const std::vector<std::string>& columns() const { return rec_.columns(); }
  /// Publishes to `live` from now on (made with columns()).
  void attach(view::LiveServer& live) { live_ = &live; }

  /// Steps until stepIndex() == k_end; the rows at step indices that are multiples of `every`.
  /// `flush_every` > 0: flushes after every that many rows (a server without a pump).
  void stepTo(long k_end, int flush_every = 0) {
    flush_every_ = flush_every;
    while (sim_.stepIndex() < k_end) {
      sim_.updateDevices();
      rec_.afterUpdate(sim_, false);
      const auto rx = sim_.receivedTelemetry();
      if (live_) {
        live_->publishTelemetry(rx);
        live_->publishRuleEvents(sim_.commandEvents());
      }
      telemetry.insert(telemetry.end(), rx.begin(), rx.end());
      sim_.integrate();
    }
  }
  /// The last row recorded.
  const std::vector<double>& lastRow() const { return row_; }

  StateSamples published;                    ///< every row recorded (and published once attached)
  std::vector<ReceivedTelemetry> telemetry;  ///< every datagram received

 private:
  static RecorderOptions options(int every, RecordSink* sink) {
    RecorderOptions o;
    o.state_every = every;
    o.sink = sink;  // rows leave by the hook: the recorder keeps nothing that grows
    return o;
  }
  void stateRow(std::span<const double>) override {}
  void telemetryRow(const TelemetryRecord&) override {}
  void captureRow(const CaptureRecord&) override {}

  Simulation& sim_;
  RunRecorder rec_;
  view::LiveServer* live_ = nullptr;
  int flush_every_ = 0;
  std::vector<double> row_;
};

}  // namespace fssim::test
