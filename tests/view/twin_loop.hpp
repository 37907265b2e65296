#pragma once
// What a twin does with a LiveServer, for the tests: steps a Simulation and, as the runner records
// (fssim/simulation/runner.hpp), publishes the datagrams the ground station accepted at every
// step and a state row every `every` steps (docs/VIEWER.md, "Live").

#include <vector>

#include "fssim/scenario/state_samples.hpp"
#include "fssim/simulation/simulation.hpp"
#include "fssim/simulation/state_sampler.hpp"
#include "fssim/view/live_server.hpp"

namespace fssim::test {

class TwinLoop {
 public:
  TwinLoop(Simulation& sim, view::LiveServer& live, int every)
      : sim_(sim), live_(live), sampler_(sim.model()), row_(sampler_.cols()), every_(every) {
    published.columns = sampler_.columns();
  }

  /// Steps until stepIndex() == k_end; the rows at step indices that are multiples of `every`.
  /// `flush_every` > 0: flushes after every that many rows (a server without a pump).
  void stepTo(long k_end, int flush_every = 0) {
    while (sim_.stepIndex() < k_end) {
      sim_.updateDevices();
      const auto rx = sim_.receivedTelemetry();
      live_.publishTelemetry(rx);
      telemetry.insert(telemetry.end(), rx.begin(), rx.end());
      if (sim_.stepIndex() % every_ == 0) {
        sampler_.sample(sim_.mj(), sim_.data(), sim_.time(), sim_.outputTorques().data(),
                        row_.data());
        live_.publishRow(row_);
        published.values.insert(published.values.end(), row_.begin(), row_.end());
        if (flush_every > 0 && published.rows() % flush_every == 0) live_.flush();
      }
      sim_.integrate();
    }
  }
  /// The last row published.
  const std::vector<double>& lastRow() const { return row_; }

  StateSamples published;                    ///< every row published
  std::vector<ReceivedTelemetry> telemetry;  ///< every datagram published

 private:
  Simulation& sim_;
  view::LiveServer& live_;
  StateSampler sampler_;
  std::vector<double> row_;
  int every_;
};

}  // namespace fssim::test
