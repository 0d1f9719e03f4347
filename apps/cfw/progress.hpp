// One status line on stderr, rewritten in place while long work runs (cfw run's solve, cfw bench's
// jobs). Drawn only when asked for (no --quiet) and stderr is a terminal, so piped or redirected
// output never holds progress bytes; erased when the work is done.
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <unistd.h>

namespace cfw {

class ProgressLine {
 public:
  explicit ProgressLine(bool wanted) : shown_(wanted && ::isatty(STDERR_FILENO)) {}
  ~ProgressLine() {
    if (written_) std::fputs("\r\033[K", stderr);
  }
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  bool shown() const { return shown_; }
  // Whether a rate-limited update would be drawn now (at most ten a second): lets a caller that
  // updates often skip formatting its text.
  bool due() {
    if (!shown_) return false;
    const std::lock_guard<std::mutex> lock(mutex_);
    return std::chrono::steady_clock::now() - last_ >= kInterval;
  }
  // Redraws the line now. Both are thread-safe.
  void draw(const std::string& text) {
    if (!shown_) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    std::fprintf(stderr, "\r\033[K%s", text.c_str());
    std::fflush(stderr);
    written_ = true;
    last_ = std::chrono::steady_clock::now();
  }

 private:
  static constexpr std::chrono::milliseconds kInterval{100};
  bool shown_;
  bool written_ = false;
  std::chrono::steady_clock::time_point last_{};
  std::mutex mutex_;
};

}  // namespace cfw
