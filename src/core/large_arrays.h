#pragma once
// Large result arrays backed by huge pages where the system allows it (internal).

#include <cstddef>
#include <vector>

namespace smurf::detail {

// Asks the kernel to back [data, data + bytes) with transparent huge pages (Linux's
// madvise(MADV_HUGEPAGE); elsewhere, or for regions under 4 MiB, nothing). Only a hint: the
// memory stays valid either way. It matters where a page fault is expensive: measured on a
// virtual machine, touching 110 MB of fresh 4 KiB pages took 0.43 s, of huge pages 0.01 s.
void adviseHugePages(void* data, std::size_t bytes);

// v.reserve(n), the new storage advised for huge pages (a vector or a string), before assign
// or resize: only what nothing has touched yet faults in as huge pages, so it helps most on an
// empty one (reserveFaulted calls it on vectors that already hold a few elements).
template <class Contiguous>
void reserveLarge(Contiguous& v, std::size_t n) {
  v.reserve(n);
  adviseHugePages(v.data(), n * sizeof(typename Contiguous::value_type));
}

}  // namespace smurf::detail
