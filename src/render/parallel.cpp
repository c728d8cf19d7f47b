#include "smurf/render/parallel.h"

#include <tbb/blocked_range2d.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>

namespace smurf {
namespace {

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

}  // namespace

void parallelForPixels(int width, int height, const std::function<void(int x, int y)>& pixel,
                       const ParallelOptions& options) {
  if (width <= 0 || height <= 0) return;
  ProgressBar progress(options.progress, options.label, long(width) * height);
  auto body = [&] {
    constexpr int kTile = 16;
    tbb::parallel_for(tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
                      [&](const tbb::blocked_range2d<int>& r) {
                        for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
                          for (int x = r.cols().begin(); x < r.cols().end(); ++x) pixel(x, y);
                        }
                        progress.add(long(r.rows().size()) * long(r.cols().size()));
                      });
  };
  if (options.threads > 0) {
    tbb::task_arena arena(options.threads);
    arena.execute(body);
  } else {
    body();
  }
}

}  // namespace smurf
