#pragma once
// The one parallel loop the components' work goes through (internal; each component that
// includes it links oneTBB itself, so that the core links no thread library): oneTBB in the
// library, plain std::threads when SMURF_STD_THREADS is defined (the ThreadSanitizer build,
// scripts/tsan.sh), where oneTBB's scheduler is not instrumented and its hand-offs between
// threads would show as races.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>

#include <tbb/global_control.h>

#include "large_arrays.h"

#ifdef SMURF_STD_THREADS
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>
#else
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>
#endif

namespace smurf::detail {

#ifndef SMURF_STD_THREADS
// Whether work asked to run on `threads` (0: all) needs an arena of its own: only when the one
// it runs in allows more. Inside parallelInvoke's arena, a loop asking for as many runs in it,
// so that a thread done with one job helps with the other's loop (a nested arena of its own
// would wait for a worker still held by the outer one: on 2 threads the mesh path's strokes
// took twice as long).
inline bool narrowerArena(int threads) { return threads > 0 && tbb::this_task_arena::max_concurrency() > threads; }
#endif

// Calls body(begin, end) for consecutive chunks covering [0, n), chunks of at least `grain`
// items, on `threads` worker threads (0: all of the library's, as setMaxThreads caps them), and
// returns when all are done. The first exception thrown by a chunk is rethrown here (with
// std::threads the chunks not yet started are then skipped).
inline void parallelChunks(std::size_t n, std::size_t grain, int threads,
                           const std::function<void(std::size_t begin, std::size_t end)>& body) {
  if (n == 0) return;
  const std::size_t chunk = std::max<std::size_t>(grain, 1);
  if (n <= chunk) return body(0, n);  // one chunk: on this thread, without the scheduler's set-up
#ifdef SMURF_STD_THREADS
  // Workers take chunks from a shared counter: every hand-off is a thread's start or join or an
  // atomic, all of which ThreadSanitizer sees. setMaxThreads' cap is oneTBB's global_control.
  const std::size_t chunks = (n + chunk - 1) / chunk;
  const std::size_t cap = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  const std::size_t workers = std::min({chunks, cap, threads > 0 ? std::size_t(threads) : std::max<std::size_t>(2, cap)});
  std::atomic<std::size_t> next{0};
  std::mutex errorMutex;
  std::exception_ptr error;
  auto work = [&] {
    for (std::size_t c; (c = next.fetch_add(1)) < chunks;) {
      try {
        body(c * chunk, std::min(n, (c + 1) * chunk));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(errorMutex);
        if (!error) error = std::current_exception();
        next = chunks;
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t i = 1; i < workers; ++i) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
#else
  auto loop = [&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, chunk),
                      [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
  };
  if (narrowerArena(threads)) {
    tbb::task_arena arena(threads);
    arena.execute(loop);
  } else {
    loop();
  }
#endif
}

// v.reserve(n) on memory already faulted in, by every thread, one write a page (then fill it):
// the serial assign, copy or loop that follows runs at memory speed. A fresh page's first touch
// is the dear part of filling an array on a virtual machine (8 us a 4 KiB page here: 2 ms a
// megabyte), and faults on two threads overlap. Arrays of 4 MiB and more are advised for huge
// pages first (reserveLarge). Only the storage past v's elements is written (a vector or a
// string: for a string, its terminating zero is written as zero).
template <class Contiguous>
void reserveFaulted(Contiguous& v, std::size_t n) {
  reserveLarge(v, n);
  using T = typename Contiguous::value_type;
  if (v.size() >= n) return;
  constexpr std::uintptr_t kPage = 4096;
  constexpr std::size_t kPagesPerChunk = 64;
  auto* const from = reinterpret_cast<unsigned char*>(v.data()) + v.size() * sizeof(T);
  auto* const to = reinterpret_cast<unsigned char*>(v.data()) + n * sizeof(T);
  const std::uintptr_t firstPage = reinterpret_cast<std::uintptr_t>(from) / kPage;
  const std::size_t pages = std::size_t((reinterpret_cast<std::uintptr_t>(to) - 1) / kPage - firstPage + 1);
  if (pages <= kPagesPerChunk) return;  // a few pages: not worth a hand-off between threads
  parallelChunks(pages, kPagesPerChunk, 0, [&](std::size_t begin, std::size_t end) {
    for (std::size_t p = begin; p < end; ++p) {
      // The page's first byte, or (in the first page) the first byte past the elements.
      const std::uintptr_t page = (firstPage + p) * kPage, base = reinterpret_cast<std::uintptr_t>(from);
      *reinterpret_cast<volatile unsigned char*>(from + (page > base ? page - base : 0)) = 0;
    }
  });
}

// Runs f and g, at the same time when `threads` (0: all of the library's) allows more than one,
// and returns when both are done; the first exception either throws is rethrown here. Their
// own parallel loops share the threads (oneTBB: work stealing), so that one's serial stretches
// leave no core idle while the other has work. f runs on the calling thread: give it the
// longer serial work, which there allocates from the caller's warm heap (a worker's own
// malloc arena starts on fresh pages: the bunny's tone hatching took 0.022 s on a worker
// against 0.015 s on the calling thread).
inline void parallelInvoke(int threads, const std::function<void()>& f, const std::function<void()>& g) {
  const std::size_t cap = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  if ((threads > 0 ? std::min(std::size_t(threads), cap) : cap) < 2) {
    f();
    g();
    return;
  }
#ifdef SMURF_STD_THREADS
  std::exception_ptr error;
  std::thread other([&] {
    try {
      g();
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    f();
  } catch (...) {
    other.join();
    throw;
  }
  other.join();
  if (error) std::rethrow_exception(error);
#else
  // f on this thread, g handed to a worker (or run here after f if none takes it).
  auto both = [&] {
    tbb::task_group other;
    other.run(g);
    try {
      f();
    } catch (...) {
      try {
        other.wait();
      } catch (...) {  // f's exception came first
      }
      throw;
    }
    other.wait();
  };
  if (narrowerArena(threads)) {
    tbb::task_arena arena(threads);
    arena.execute(both);
  } else {
    both();
  }
#endif
}

// The number of chunks of `size` items parallelNumberedChunks(n, size, ...) makes.
inline std::size_t numberedChunkCount(std::size_t n, std::size_t size) { return (n + size - 1) / size; }

// Calls body(index, begin, end) for the chunks [index * size, min(n, (index + 1) * size)) of
// [0, n), in parallel as parallelChunks. What a chunk finds, kept by its index and gathered in
// index order, is the same whatever the threads (parallelChunks' own pieces depend on them).
inline void parallelNumberedChunks(
    std::size_t n, std::size_t size, int threads,
    const std::function<void(std::size_t index, std::size_t begin, std::size_t end)>& body) {
  parallelChunks(numberedChunkCount(n, size), 1, threads, [&](std::size_t first, std::size_t last) {
    for (std::size_t c = first; c < last; ++c) body(c, c * size, std::min(n, (c + 1) * size));
  });
}

// How many threads parallelChunks(n, grain, threads, ...) runs on when n has enough chunks: the
// caller's `threads` (0: all) within setMaxThreads' cap.
inline int workerCount(int threads) {
  const std::size_t cap = tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  return int(threads > 0 ? std::min(std::size_t(threads), cap) : cap);
}

}  // namespace smurf::detail
