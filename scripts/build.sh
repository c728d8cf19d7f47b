#!/usr/bin/env bash
# Installs what is missing (Debian 12), configures and builds smurf with its tests, examples
# and tools in one tree: build/ (override with SMURF_BUILD_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_BUILD_DIR:-$root/build}"
bash "$root/scripts/setup-debian.sh"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)"
