#pragma once
/// @file
/// Parallel per-pixel loops (oneTBB) with an optional progress bar.

#include <cstddef>
#include <functional>
#include <string>

namespace smurf {

/// Options of a parallel image loop.
struct ParallelOptions {
  /// Worker threads; 0 means all cores.
  int threads = 0;
  /// Show a progress bar on stderr when the loop runs longer than half a second and stderr
  /// is a terminal.
  bool progress = false;
  /// Text before the progress bar.
  std::string label = "rendering";
};

/// Caps the worker threads of every parallel loop in this process at n: the library's
/// (rendering, line art, mesh curvature, the Python module's batch queries) and any other
/// oneTBB user's; ParallelOptions::threads may ask for fewer, not more. 0 lifts the cap (all
/// cores). For many processes on one machine, so that they do not oversubscribe it. Throws
/// InvalidArgument for n < 0 or n > 4096.
void setMaxThreads(int n);
/// The cap setMaxThreads set, or 0 for none.
int maxThreads();

/// Calls `pixel(x, y)` for every pixel of a width x height image, in square tiles spread
/// over the worker threads. `pixel` must be safe to call concurrently for different pixels.
/// Exceptions thrown by `pixel` propagate to the caller (the first one wins).
void parallelForPixels(int width, int height, const std::function<void(int x, int y)>& pixel,
                       const ParallelOptions& options = {});

/// Calls `item(i)` for every i in [0, n), in chunks spread over the worker threads (in no
/// particular order), with the same threads, progress and exception rules.
void parallelFor(std::size_t n, const std::function<void(std::size_t i)>& item,
                 const ParallelOptions& options = {});

}  // namespace smurf
