#!/usr/bin/env bash
# The tests that run work on many threads, in a build with ThreadSanitizer: a data race in the
# library's parallel loops (rendering, line art, outlines, mesh curvature, curvature fields,
# shared surfaces queried from many threads) fails its test with a report.
# oneTBB's scheduler is not instrumented, so its hand-offs between threads look like races
# (109 reports in session 8, all inside oneTBB, none with one worker); this build therefore runs
# the library's parallel loops on plain std::threads (SMURF_STD_THREADS: src/core/parallel_chunks.h),
# whose starts, joins and atomics ThreadSanitizer sees, so that a report here is about smurf.
# Embree's BVH builder still runs on oneTBB inside Embree; scripts/tsan.supp says why its
# allocations are not tracked.
# Builds into build-tsan/ (override with SMURF_TSAN_DIR) at -O1 with line tables.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_TSAN_DIR:-$root/build-tsan}"
bash "$root/scripts/setup-debian.sh"
flags="-O1 -g1 -fsanitize=thread -DSMURF_STD_THREADS"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Tsan -DSMURF_BUILD_EXAMPLES=OFF -DSMURF_BUILD_BENCH=OFF \
      -DSMURF_BUILD_PYTHON=OFF "-DCMAKE_CXX_FLAGS=$flags" \
      "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=thread" "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=thread" \
      "-DCMAKE_MODULE_LINKER_FLAGS=-fsanitize=thread" >/dev/null
tests=(core_test render_test mesh_curvature_test npr_test)
cmake --build "$build" -j "$(nproc)" --target "${tests[@]}" stream_test
cd "$build"
export SMURF_DATA_DIR="${SMURF_DATA_DIR:-$root/../shared/data}"
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$root/scripts/tsan.supp"
# All of their tests (the library's own thread tests among them: Threads.*, Parallel.*, the
# renderer's, line art's and the curvature estimators' on several threads).
for t in "${tests[@]}"; do
  echo "== $t under ThreadSanitizer"
  "./bin/$t" --gtest_brief=1
done
# Of the stream tests, the stream surface's strips (built lazily by whichever thread needs one).
echo "== stream_test (FlowPatches.*) under ThreadSanitizer"
./bin/stream_test --gtest_brief=1 --gtest_filter='FlowPatches.*'

