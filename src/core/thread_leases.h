#pragma once
// One SurfaceLease per worker thread for the length of one algorithm call (render, lineArt,
// outlineStrokes): the points those loops make then count their references on their own
// thread's lease instead of all on the surface's one control block (159 ns a point each on
// two threads against 11 alone; docs/benchmarks.md).

#include <tbb/enumerable_thread_specific.h>

#include <atomic>
#include <cstdint>

#include "smurf/core/smurf.h"

namespace smurf::detail {

class ThreadLeases {
 public:
  explicit ThreadLeases(const Smurf& surface)
      : id_(nextId()), leases_([&surface] { return SurfaceLease(surface); }) {}
  ThreadLeases(const ThreadLeases&) = delete;
  ThreadLeases& operator=(const ThreadLeases&) = delete;

  /// This thread's lease. A thread-local slot remembers the last one a thread asked for, by
  /// a process-wide unique id (never an address, which a later object could reuse).
  const SurfaceLease& local() const {
    thread_local Slot slot;
    if (slot.id != id_) slot = Slot{id_, &leases_.local()};
    return *slot.lease;
  }

 private:
  struct Slot {
    std::uint64_t id = 0;
    const SurfaceLease* lease = nullptr;
  };
  static std::uint64_t nextId() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }
  std::uint64_t id_;
  mutable tbb::enumerable_thread_specific<SurfaceLease> leases_;
};

}  // namespace smurf::detail
