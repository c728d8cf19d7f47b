#include "smurf/render/parallel.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <memory>
#include <mutex>
#include <string>

#include "../core/parallel_chunks.h"
#include "../core/progress.h"
#include "parallel_tiles.h"
#include "smurf/core/error.h"

namespace smurf {

namespace {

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

void detail::parallelForTiles(int width, int height, const std::function<void(int x0, int y0, int x1, int y1)>& tile,
                              const ParallelOptions& options) {
  if (width <= 0 || height <= 0) return;
  detail::ProgressBar progress(options.progress, options.label, long(width) * height);
  constexpr int kTile = 16;  // square tiles, row by row
  const int tilesX = (width + kTile - 1) / kTile, tilesY = (height + kTile - 1) / kTile;
  detail::parallelChunks(std::size_t(tilesX) * tilesY, 1, options.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t) {
      const int x0 = int(t % tilesX) * kTile, y0 = int(t / tilesX) * kTile;
      const int x1 = std::min(width, x0 + kTile), y1 = std::min(height, y0 + kTile);
      tile(x0, y0, x1, y1);
      progress.add(long(x1 - x0) * (y1 - y0));
    }
  });
}

void parallelForPixels(int width, int height, const std::function<void(int x, int y)>& pixel,
                       const ParallelOptions& options) {
  detail::parallelForTiles(
      width, height,
      [&](int x0, int y0, int x1, int y1) {
        for (int y = y0; y < y1; ++y) {
          for (int x = x0; x < x1; ++x) pixel(x, y);
        }
      },
      options);
}

void parallelFor(std::size_t n, const std::function<void(std::size_t i)>& item, const ParallelOptions& options) {
  if (n == 0) return;
  detail::ProgressBar progress(options.progress, options.label, long(n));
  detail::parallelChunks(n, 1, options.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) item(i);
    progress.add(long(end - begin));
  });
}

}  // namespace smurf
