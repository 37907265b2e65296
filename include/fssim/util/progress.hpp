#pragma once
/// @file progress.hpp
/// @brief A one-line progress bar on stderr, drawn only when stderr is a terminal, so logs and
/// pipes stay clean.

#include <chrono>
#include <cstddef>
#include <string>

namespace fssim {

/// True when stderr is a terminal.
bool stderrIsTerminal();

/// The remaining time of a progress line into `out` (no allocation): "ETA 0:42", "ETA 12:05",
/// "ETA 1:02:03" past an hour, "ETA --:--" when unknown (no rate yet, or not finite); at most
/// 99999 hours. Returns `out`.
const char* formatEta(double remaining_seconds, char* out, std::size_t size);

/// "label [#########-----------]  45%  135/300  61.2/s  ETA 0:42". Redrawn at most every
/// 100 ms; the ETA is (total - done) / rate at the mean rate so far; update() does not allocate.
class ProgressBar {
 public:
  ProgressBar(std::string label, long total, bool enabled = stderrIsTerminal());
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(long done);
  /// Draws the final state and ends the line (also done by the destructor).
  void finish();
  bool enabled() const { return enabled_; }

 private:
  void draw(long done);
  std::string label_;
  long total_;
  bool enabled_;
  bool finished_ = false;
  long done_ = 0;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace fssim
