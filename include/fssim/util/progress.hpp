#pragma once
/// @file progress.hpp
/// @brief A one-line progress bar on stderr, drawn only when stderr is a terminal, so logs and
/// pipes stay clean.

#include <chrono>
#include <string>

namespace fssim {

/// True when stderr is a terminal.
bool stderrIsTerminal();

/// "label [#########-----------]  45%  135/300  61.2/s  ETA 0:00:02". Redrawn at most every 100 ms;
/// update() does not allocate.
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
