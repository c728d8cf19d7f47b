#!/usr/bin/env bash
# The test suite in a build with AddressSanitizer and UndefinedBehaviorSanitizer: a misuse
# that reads freed or out-of-bounds memory, or undefined arithmetic, fails its test with a
# report instead of passing by luck. Builds into build-sanitize/ (override with
# SMURF_SANITIZE_DIR); the examples and benchmarks are left out, the tests all run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_SANITIZE_DIR:-$root/build-sanitize}"
bash "$root/scripts/setup-debian.sh"
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSMURF_BUILD_EXAMPLES=OFF -DSMURF_BUILD_BENCH=OFF \
      "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" \
      "-DCMAKE_SHARED_LINKER_FLAGS=-fsanitize=address,undefined" "-DCMAKE_MODULE_LINKER_FLAGS=-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
# Leak checking is off: Embree and TBB keep their thread pools to the end of the process.
# The package test installs and builds an outside project: it checks CMake, not memory.
export ASAN_OPTIONS="detect_leaks=0:abort_on_error=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --output-on-failure -j "$(nproc)" -E "^package_" "$@"
