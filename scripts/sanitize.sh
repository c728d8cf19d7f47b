#!/usr/bin/env bash
# The API-misuse, reader and surface tests in a build with AddressSanitizer and
# UndefinedBehaviorSanitizer: a misuse that reads freed or out-of-bounds memory, or undefined
# arithmetic, fails its test with a report instead of passing by luck. Builds into
# build-sanitize/ (override with SMURF_SANITIZE_DIR) at -O1 with line tables only, and only
# the test programs it runs (the whole library, core, analytic, iso, volume, mesh, stream,
# scene tests); the examples, benchmarks and line-art tests stay in the main build.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_SANITIZE_DIR:-$root/build-sanitize}"
bash "$root/scripts/setup-debian.sh"
flags="-O1 -g1 -fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=undefined,float-cast-overflow -fno-omit-frame-pointer"
link="-fsanitize=address,undefined"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DSMURF_BUILD_EXAMPLES=OFF -DSMURF_BUILD_BENCH=OFF \
      -DSMURF_BUILD_PYTHON=OFF \
      "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=$link" "-DCMAKE_SHARED_LINKER_FLAGS=$link" \
      "-DCMAKE_MODULE_LINKER_FLAGS=$link" >/dev/null
tests=(core_test math_test implicit_test parametric_test iso_test volume_test mesh_test stream_test scene_test)
cmake --build "$build" -j "$(nproc)" --target "${tests[@]}" smurf_tool
cd "$build"
# The Python module is left out: an interpreter that is not instrumented cannot load it.
# Leak checking is off: Embree and TBB keep their thread pools to the end of the process.
export ASAN_OPTIONS="detect_leaks=0:halt_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# Tests of programs not built here show as *_NOT_BUILT; the package test checks CMake, not memory;
# the hostile-input table runs without its address-space limit, which ASan's shadow memory cannot
# run under (its messages, exit codes and leftover files are still checked).
export SMURF_HOSTILE_NO_LIMIT=1
ctest --output-on-failure -j "$(nproc)" -E "_NOT_BUILT$|^package_|^example_|^doc_" "$@"
