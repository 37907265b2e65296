// The live feed's page data and events (live_feed.hpp).
#include "view/live_feed.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fssim/render/render_job.hpp"
#include "fssim/simulation/rule_events.hpp"
#include "fssim/util/csv.hpp"
#include "fssim/view/plots.hpp"
#include "view/data_json.hpp"

namespace fssim::view {

namespace {

using ojson = nlohmann::ordered_json;

const char* kPoseColumns[8] = {"t",       "base_x",  "base_y",  "base_z",
                               "base_qw", "base_qx", "base_qy", "base_qz"};

void checkColumns(const std::vector<std::string>& c, const Testbed& tb) {
  const auto at = [&](const std::string& n) {
    return static_cast<long>(std::find(c.begin(), c.end(), n) - c.begin());
  };
  const long x = at("base_x");
  for (int k = 0; k < 8; ++k) {
    const long want = k == 0 ? at("t") : x + k - 1;
    if (want >= static_cast<long>(c.size()) || c[static_cast<std::size_t>(want)] != kPoseColumns[k])
      throw std::invalid_argument(std::string("live feed: the columns need t and base_x, base_y, "
                                              "base_z, base_qw, base_qx, base_qy, base_qz in "
                                              "this order (StateSampler::columns()); ") +
                                  kPoseColumns[k] + " is missing or out of place");
  }
  for (const Link& L : tb.links)
    if (at("q_" + L.name) == static_cast<long>(c.size()))
      throw std::invalid_argument("live feed: no column q_" + L.name + " for the model's link " +
                                  L.name);
}

// The rows as the CSV reader gives a file's: every column a number.
CsvTable tableOf(const std::vector<std::string>& columns, const double* rows, int n) {
  CsvTable t;
  t.file = "live feed";
  t.header = columns;
  t.values.assign(rows, rows + static_cast<std::size_t>(n) * columns.size());
  t.texts.assign(columns.size(), {});
  t.typed = true;
  for (int r = 0; r < n; ++r) t.lines.push_back(r + 1);
  return t;
}

// The datagrams as telemetry.csv's accepted rows.
CsvTable telemetryTable(const LiveDatagram* dg, int n, const std::vector<std::string>& links) {
  CsvTable t;
  t.file = "live telemetry";
  t.header = {"t", "link", "position", "velocity", "torque", "accepted"};
  t.texts.assign(t.header.size(), {});
  t.typed = true;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < n; ++i) {
    const LiveDatagram& d = dg[i];
    for (double v : {d.t_sent, nan, static_cast<double>(d.position),
                     static_cast<double>(d.velocity), static_cast<double>(d.torque), 1.0})
      t.values.push_back(v);
    t.texts[1].push_back(links.at(static_cast<std::size_t>(d.link)));
    t.lines.push_back(i + 1);
  }
  return t;
}

}  // namespace

LiveFeed::LiveFeed(CompiledModelPtr cm, std::vector<std::string> columns, int window_rows)
    : cm_(std::move(cm)),
      columns_(std::move(columns)),
      window_rows_(std::max(2, window_rows)),
      poser_(*cm_) {
  checkColumns(columns_, cm_->testbed());
  for (const Link& L : cm_->testbed().links) links_.push_back(L.name);
}

ojson LiveFeed::pageData(const nlohmann::json& summary, double send_hz) const {
  ojson s = summary.is_object() ? ojson(summary) : ojson::object();
  if (!s.contains("testbed")) s["testbed"] = cm_->testbed().name;
  if (!s.contains("bearing")) s["bearing"] = toString(cm_->options().bearing);
  ojson data;
  data["format"] = "fssim-view/1";
  data["summary"] = s;
  data["viewer"] = {{"fssim", FSSIM_VERSION}, {"mujoco", mj_versionString()}, {"feed", "live"}};
  data["notices"] = ojson::array();
  data["scene"] = sceneJson(*cm_);
  data["live"] = {{"events", "events"}, {"window_rows", window_rows_}, {"send_hz", send_hz}};
  return data;
}

bool LiveFeed::add(const std::vector<double>& rows, const std::vector<LiveDatagram>& dg,
                   const std::vector<devices::CommandEvent>& rule_events) {
  const std::size_t w = columns_.size(), n = rows.size() / w;
  bool restart = false;
  // A row before the newest one: the simulation started again; the window restarts there.
  std::size_t first = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const double t = rows[r * w];
    if (t < (r == 0 ? last_t_ : rows[(r - 1) * w])) {
      restart = true;
      first = r;
    }
  }
  if (restart) {
    win_rows_.clear();
    win_dg_.clear();
    win_ev_.clear();
    last_dg_t_ = -1e300;
  }
  win_rows_.insert(win_rows_.end(), rows.begin() + static_cast<long>(first * w), rows.end());
  new_rows_ = n - first;
  if (n > 0) last_t_ = rows[(n - 1) * w];
  new_dg_ = 0;
  for (const LiveDatagram& d : dg) {
    if (d.link < 0 || d.link >= static_cast<int>(links_.size()) || d.t_sent < last_dg_t_) {
      ++late_;
      continue;
    }
    last_dg_t_ = d.t_sent;
    win_dg_.push_back(d);
    ++new_dg_;
  }
  // After a restart, events at times beyond the new run's newest row are the old run's.
  takeRuleEvents(rule_events, restart ? last_t_ : std::numeric_limits<double>::infinity());
  if (new_rows_ > 0 || new_dg_ > 0 || new_ev_ > 0 || restart) window_valid_ = false;
  trim();
  return restart;
}

// The rule's events of the model's links; window_rows of them at most (the oldest go first).
void LiveFeed::takeRuleEvents(const std::vector<devices::CommandEvent>& ev, double t_max) {
  new_ev_ = 0;
  for (const devices::CommandEvent& e : ev) {
    if (!isRuleEvent(e) || e.link < 0 || e.link >= static_cast<int>(links_.size()) ||
        e.t > t_max)
      continue;
    win_ev_.push_back(e);
    ++new_ev_;
  }
  const std::size_t max = static_cast<std::size_t>(window_rows_);
  if (win_ev_.size() <= max + max / 4) return;
  win_ev_.erase(win_ev_.begin(), win_ev_.end() - static_cast<long>(max));
  new_ev_ = std::min(new_ev_, max);
}

// Keeps about window_rows rows (trimmed by a quarter at a time) and the datagrams of their span.
void LiveFeed::trim() {
  const std::size_t w = columns_.size(), n = win_rows_.size() / w;
  const std::size_t max = static_cast<std::size_t>(window_rows_);
  if (n <= max + max / 4) return;
  const std::size_t drop = n - max;
  win_rows_.erase(win_rows_.begin(), win_rows_.begin() + static_cast<long>(drop * w));
  const double t0 = win_rows_[0];
  const auto keep = std::find_if(win_dg_.begin(), win_dg_.end(),
                                 [&](const LiveDatagram& d) { return d.t_sent >= t0; });
  win_dg_.erase(win_dg_.begin(), keep);
  // A rule mark shows kRuleMarkSeconds after its event: the events still showing at t0 stay.
  const auto keep_ev = std::find_if(win_ev_.begin(), win_ev_.end(),
                                    [&](const auto& e) { return e.t >= t0 - kRuleMarkSeconds; });
  win_ev_.erase(win_ev_.begin(), keep_ev);
  new_ev_ = std::min(new_ev_, win_ev_.size());
}

std::string LiveFeed::encode(const double* rows, int n, const LiveDatagram* dg, int ndg,
                             const devices::CommandEvent* ev, int nev) {
  FrameSet f = poser_.emptyFrames();
  ojson plots = ojson::array();
  if (n > 0) {
    StateSamples batch;
    batch.columns = columns_;
    batch.values.assign(rows, rows + static_cast<std::size_t>(n) * columns_.size());
    const StateTable table = stateTableOf(batch, cm_->testbed(), "live feed");
    std::vector<int> all(static_cast<std::size_t>(n));
    for (int r = 0; r < n; ++r) all[static_cast<std::size_t>(r)] = r;
    poser_.append(table, all, nullptr, &f);
    for (const Plot& p : groupColumns(tableOf(columns_, rows, n), statePlotRules(), ""))
      plots.push_back(plotJson(p));
  }
  for (const Plot& p : telemetryPlots(telemetryTable(dg, ndg, links_), links_))
    plots.push_back(plotJson(p));
  ojson rule_events = ojson::array();
  for (int i = 0; i < nev; ++i) rule_events.push_back(ojson(ruleEventJson(cm_->testbed(), ev[i])));
  const ojson chunk = {
      {"frames", framesJson(f, n)}, {"plots", plots}, {"rule_events", rule_events}};
  return chunk.dump();
}

std::string LiveFeed::lastChunk() {
  const std::size_t w = columns_.size(), n = win_rows_.size() / w;
  const std::size_t r0 = n - std::min(n, new_rows_),
                    d0 = win_dg_.size() - std::min(win_dg_.size(), new_dg_),
                    e0 = win_ev_.size() - std::min(win_ev_.size(), new_ev_);
  return encode(win_rows_.data() + r0 * w, static_cast<int>(n - r0), win_dg_.data() + d0,
                static_cast<int>(win_dg_.size() - d0), win_ev_.data() + e0,
                static_cast<int>(win_ev_.size() - e0));
}

std::string LiveFeed::window() {
  if (!window_valid_) {
    window_cache_ =
        encode(win_rows_.data(), windowRows(), win_dg_.data(), static_cast<int>(win_dg_.size()),
               win_ev_.data(), static_cast<int>(win_ev_.size()));
    window_valid_ = true;
  }
  return window_cache_;
}

}  // namespace fssim::view
