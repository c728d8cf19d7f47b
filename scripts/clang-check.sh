#!/usr/bin/env bash
# The library, the tool and the tests built with Clang instead of GCC, and the tests run:
# what GCC accepts and Clang does not (or answers differently) fails here. Builds into
# build-clang/ (override with SMURF_CLANG_DIR); the examples and benchmarks stay with GCC.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_CLANG_DIR:-$root/build-clang}"
bash "$root/scripts/setup-debian.sh"
if ! command -v clang++ >/dev/null; then
  echo "smurf clang check: installing clang" >&2
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  export DEBIAN_FRONTEND=noninteractive
  "${sudo_cmd[@]}" apt-get update -q
  "${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends clang
fi
CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DSMURF_BUILD_EXAMPLES=OFF \
      -DSMURF_BUILD_BENCH=OFF -DSMURF_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"
cd "$build"
# The package test installs and builds outside projects with the default compiler: it checks
# CMake, which the GCC run covers.
ctest --output-on-failure -j "$(nproc)" -E "^package_" "$@"
