#pragma once
// The tiles parallelForPixels runs on, for loops that want a tile at once (the renderer casts a
// tile's rays as one batch).

#include <functional>

#include "smurf/render/parallel.h"

namespace smurf::detail {

// Calls tile(x0, y0, x1, y1) for every square tile [x0, x1) x [y0, y1) of a width x height
// image (16 x 16 pixels, smaller at the right and bottom edges), spread over the worker
// threads as parallelForPixels spreads its pixels, with its progress and exception rules.
void parallelForTiles(int width, int height, const std::function<void(int x0, int y0, int x1, int y1)>& tile,
                      const ParallelOptions& options);

}  // namespace smurf::detail
