#include "fssim/simulation/record_stream.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>
#include <system_error>

#include "fssim/simulation/outputs.hpp"

namespace fssim {

namespace fs = std::filesystem;

std::string incompleteMarker(const Scenario& s) {
  // The summary's keys that do not depend on the run, from the one summary writer.
  const nlohmann::json full = nlohmann::json::parse(summaryJson(s, RunResult{}));
  nlohmann::json j;
  for (const char* k : {"scenario", "scenario_file", "testbed", "testbed_file", "complete",
                        "bearing", "integrator", "timestep", "duration", "seed", "ground_rate_hz",
                        "state_every", "devices", "commands", "input_warnings", "provenance"})
    j[k] = full[k];
  j["error"] =
      "incomplete recording: the process writing it has not stopped cleanly (yet); its CSV "
      "files hold whole rows up to their last flush (docs/TWIN.md, \"The recording\")";
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

RecordStream::RecordStream(const Scenario& s, std::vector<std::string> stale)
    : s_(s), stale_(std::move(stale)) {}

void RecordStream::open(const fs::path& dir, const std::vector<std::string>& columns,
                        const std::vector<NamedText>& own) {
  dir_ = dir;
  fs::create_directories(dir);
  // An older recording's summary goes first: no moment shows it beside the new files.
  std::error_code ec;
  fs::remove(dir / "summary.json", ec);
  writeFileAtomic(dir / kMarker, incompleteMarker(s_));
  for (const char* f : {"state.csv", "telemetry.csv", "captures.csv"}) fs::remove(dir / f, ec);
  for (const std::string& f : stale_) fs::remove(dir / f, ec);
  for (const NamedText& f : own) fs::remove(dir / f.name, ec);
  const auto start = [&](StreamFile& f, const char* name, const std::string& header) {
    f = StreamFile(dir / name);
    f.buffer() += header;
    f.flush();
  };
  if (s_.outputs.state) {
    std::string h;
    appendCsvHeader(h, columns);
    start(state_, "state.csv", h);
  }
  if (s_.outputs.telemetry) start(telemetry_, "telemetry.csv", kTelemetryHeader);
  if (s_.outputs.captures) start(captures_, "captures.csv", capturesHeader(s_.testbed));
  own_.resize(own.size());
  for (std::size_t i = 0; i < own.size(); ++i) start(own_[i], own[i].name.c_str(), own[i].text);
  syncFolder(dir);
  open_ = true;
  last_flush_ = Clock::now();
}

template <class F>
void RecordStream::guarded(F&& f) {
  if (failed()) return;  // rows after a write error are dropped
  try {
    f();
  } catch (const std::exception& e) {
    error_ = e.what();
  }
}

void RecordStream::done(StreamFile& f) {
  guarded([&] { f.flushIfFull(); });
}

void RecordStream::stateRow(std::span<const double> row) {
  if (!s_.outputs.state || failed()) return;
  appendStateRow(state_.buffer(), row);
  done(state_);
}

void RecordStream::telemetryRow(const TelemetryRecord& r) {
  if (!s_.outputs.telemetry || failed()) return;
  appendTelemetryRow(telemetry_.buffer(), s_.testbed, r);
  done(telemetry_);
}

void RecordStream::captureRow(const CaptureRecord& c) {
  if (!s_.outputs.captures || failed()) return;
  appendCaptureRow(captures_.buffer(), c, scratch_);
  done(captures_);
}

void RecordStream::flushIfDue(Clock::time_point now) {
  if (!open_ || now - last_flush_ < kFlushPeriod) return;
  last_flush_ = now;
  guarded([&] {
    for (StreamFile* f : {&state_, &telemetry_, &captures_})
      if (!f->path().empty()) f->flush();
    for (StreamFile& f : own_) f.flush();
  });
}

std::vector<fs::path> RecordStream::finish() {
  std::vector<fs::path> files;
  guarded([&] {
    for (StreamFile* f : {&state_, &telemetry_, &captures_})
      if (!f->path().empty()) {
        f->finish();
        files.push_back(f->path());
      }
    for (StreamFile& f : own_) {
      f.finish();
      files.push_back(f.path());
    }
  });
  return files;
}

void RecordStream::complete() {
  fs::remove(dir_ / kMarker);
  syncFolder(dir_);
}

}  // namespace fssim
