#include "smurf/render/parallel.h"

#include <tbb/blocked_range2d.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <memory>
#include <mutex>
#include <string>

#include "../core/progress.h"
#include "smurf/core/error.h"

namespace smurf {

namespace {

// Runs `body` on `threads` worker threads (0: TBB's default, all cores).
template <class Body>
void inArena(int threads, const Body& body) {
  if (threads > 0) {
    tbb::task_arena arena(threads);
    arena.execute(body);
  } else {
    body();
  }
}

std::mutex capMutex;
std::unique_ptr<tbb::global_control> cap;  // the setMaxThreads cap, if any
int capThreads = 0;

}  // namespace

void setMaxThreads(int n) {
  if (n < 0 || n > 4096) {
    throw InvalidArgument("setMaxThreads: expected 0 (all cores) to 4096 threads, got " + std::to_string(n));
  }
  const std::lock_guard<std::mutex> lock(capMutex);
  cap.reset();
  if (n > 0) cap = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, std::size_t(n));
  capThreads = n;
}

int maxThreads() {
  const std::lock_guard<std::mutex> lock(capMutex);
  return capThreads;
}

void parallelForPixels(int width, int height, const std::function<void(int x, int y)>& pixel,
                       const ParallelOptions& options) {
  if (width <= 0 || height <= 0) return;
  detail::ProgressBar progress(options.progress, options.label, long(width) * height);
  inArena(options.threads, [&] {
    constexpr int kTile = 16;
    tbb::parallel_for(tbb::blocked_range2d<int>(0, height, kTile, 0, width, kTile),
                      [&](const tbb::blocked_range2d<int>& r) {
                        for (int y = r.rows().begin(); y < r.rows().end(); ++y) {
                          for (int x = r.cols().begin(); x < r.cols().end(); ++x) pixel(x, y);
                        }
                        progress.add(long(r.rows().size()) * long(r.cols().size()));
                      });
  });
}

void parallelFor(std::size_t n, const std::function<void(std::size_t i)>& item, const ParallelOptions& options) {
  if (n == 0) return;
  detail::ProgressBar progress(options.progress, options.label, long(n));
  inArena(options.threads, [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i) item(i);
      progress.add(long(r.size()));
    });
  });
}

}  // namespace smurf
