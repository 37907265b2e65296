#pragma once
// The live feed's content (live_server.hpp), without threads or sockets: the page data of a live
// page, and the events (chunk, reset) made from published rows and datagrams, in the static
// page's data format. The rows are posed by FramePoser and the columns grouped by the static
// page's plot rules, so a live page draws what `fssim view` would draw of the same rows: with
// the rows' thrust_<name> columns (the recorder's, when the model has thrusters) the frames carry
// the thrust the page draws plumes from, and the events carry the 85 deg rule's events as
// summary.json's `rule_events` (the page marks them as on a static page).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fssim/devices/firmware.hpp"
#include "fssim/model/compiled_model.hpp"
#include "fssim/view/scene.hpp"

namespace fssim::view {

/// A datagram as queued by the producer.
struct LiveDatagram {
  double t_sent = 0.0;  ///< firmware tick [s]
  int link = 0;
  float position = 0.0f, velocity = 0.0f, torque = 0.0f;
};

class LiveFeed {
 public:
  /// Throws std::invalid_argument when `columns` lack t, base_x ... base_qz (in that order) or
  /// a q_<link> of the model.
  LiveFeed(CompiledModelPtr cm, std::vector<std::string> columns, int window_rows);

  const std::vector<std::string>& columns() const { return columns_; }
  int cols() const { return static_cast<int>(columns_.size()); }

  /// The live page's data: format, summary (with testbed and bearing), viewer, scene, live.
  nlohmann::ordered_json pageData(const nlohmann::json& summary, double send_hz) const;

  /// Adds `rows` (n x cols(), row-major) and `datagrams` to the window. Returns true when the
  /// rows start a new run (time went back: a reset simulation): the window then holds only the
  /// new rows and every browser must be reset. Datagrams older than one already taken are
  /// dropped (counted by late()), so the telemetry plots stay in time order. `rule_events`: the
  /// 85 deg rule's events (isRuleEvent; others are ignored); the window keeps those from
  /// kRuleMarkSeconds before its first row on (a mark still showing there), window_rows at most.
  bool add(const std::vector<double>& rows, const std::vector<LiveDatagram>& datagrams,
           const std::vector<devices::CommandEvent>& rule_events = {});
  /// `{frames, plots, rule_events}` of what the last add() took (empty frames when it took no
  /// row; rule_events as summary.json's, ruleEventJson).
  std::string lastChunk();
  /// `{frames, plots, rule_events}` of the whole window (at most about window_rows rows).
  std::string window();

  long late() const { return late_; }
  int windowRows() const { return static_cast<int>(win_rows_.size() / columns_.size()); }

 private:
  std::string encode(const double* rows, int n, const LiveDatagram* dg, int ndg,
                     const devices::CommandEvent* ev, int nev);
  void takeRuleEvents(const std::vector<devices::CommandEvent>& ev, double t_max);
  void trim();

  CompiledModelPtr cm_;
  std::vector<std::string> columns_;
  std::vector<std::string> links_;
  int window_rows_;
  FramePoser poser_;
  std::vector<double> win_rows_;           ///< the window's rows
  std::vector<LiveDatagram> win_dg_;       ///< the window's datagrams
  std::vector<devices::CommandEvent> win_ev_;           ///< the window's rule events
  std::size_t new_rows_ = 0, new_dg_ = 0, new_ev_ = 0;  ///< what the last add() appended
  double last_t_ = -1e300, last_dg_t_ = -1e300;
  long late_ = 0;
  std::string window_cache_;
  bool window_valid_ = false;
};

}  // namespace fssim::view
