#pragma once
// A terminal progress bar shared by the renderer and the line-art tracer (internal).

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace smurf::detail {

// A one-line progress bar on stderr, drawn only when stderr is a terminal and the work has
// run for more than half a second (short renders stay silent).
class ProgressBar {
 public:
  ProgressBar(bool enabled, std::string label, long total)
      : enabled_(enabled && ::isatty(STDERR_FILENO)), label_(std::move(label)), total_(total),
        start_(std::chrono::steady_clock::now()) {}
  ~ProgressBar() {
    if (drawn_) std::fprintf(stderr, "\r%s [%s] 100%%\n", label_.c_str(), std::string(30, '#').c_str());
  }
  void add(long n) {
    if (!enabled_) return;
    const long done = done_ += n;
    const int percent = int(100 * done / total_);
    if (percent == last_.load(std::memory_order_relaxed)) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 0.5) return;
    std::unique_lock lock(mutex_, std::try_to_lock);
    if (!lock || percent <= last_) return;
    last_ = percent;
    drawn_ = true;
    const int bars = percent * 30 / 100;
    std::fprintf(stderr, "\r%s [%s%s] %3d%%", label_.c_str(), std::string(bars, '#').c_str(),
                 std::string(30 - bars, ' ').c_str(), percent);
    std::fflush(stderr);
  }

 private:
  bool enabled_;
  std::string label_;
  long total_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<long> done_{0};
  std::atomic<int> last_{-1};
  std::mutex mutex_;
  bool drawn_ = false;
};

}  // namespace smurf::detail
