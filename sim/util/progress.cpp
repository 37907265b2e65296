#include "fssim/util/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace fssim {

namespace {
constexpr auto kRedrawPeriod = std::chrono::milliseconds(100);
constexpr int kBarWidth = 30;
}  // namespace

bool stderrIsTerminal() { return ::isatty(STDERR_FILENO) == 1; }

ProgressBar::ProgressBar(std::string label, long total, bool enabled)
    : label_(std::move(label)),
      total_(std::max(total, 1L)),
      enabled_(enabled),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - kRedrawPeriod) {}

ProgressBar::~ProgressBar() { finish(); }

void ProgressBar::update(long done) {
  done_ = done;
  if (!enabled_ || finished_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawPeriod) return;
  last_draw_ = now;
  draw(done);
}

void ProgressBar::finish() {
  if (finished_) return;
  finished_ = true;
  if (!enabled_) return;
  draw(done_);
  std::fputc('\n', stderr);
}

void ProgressBar::draw(long done) {
  const double frac = std::clamp(static_cast<double>(done) / static_cast<double>(total_), 0.0, 1.0);
  const int filled = static_cast<int>(frac * kBarWidth + 0.5);
  char bar[kBarWidth + 1];
  for (int i = 0; i < kBarWidth; ++i) bar[i] = i < filled ? '#' : '-';
  bar[kBarWidth] = '\0';
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  // Time left at the rate so far, once something is done.
  char eta[32] = "";
  if (rate > 0 && done < total_) {
    const long s = std::lround(static_cast<double>(total_ - done) / rate);
    std::snprintf(eta, sizeof eta, "  ETA %ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  }
  std::fprintf(stderr, "\r%s [%s] %3d%%  %ld/%ld  %.1f/s%-16s", label_.c_str(), bar,
               static_cast<int>(frac * 100.0 + 0.5), done, total_, rate, eta);
  std::fflush(stderr);
}

}  // namespace fssim
