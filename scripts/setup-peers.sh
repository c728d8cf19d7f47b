#!/usr/bin/env bash
# Installs the optional peer libraries the benchmarks compare against (Debian 12 packages):
# teem's gage (curvature_bench), OpenVDB (iso_bench), CGAL (mesh_curvature_bench) and VTK
# (stream_surface_bench). The library never needs them; re-run scripts/build.sh afterwards
# so that CMake finds them.
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
sudo_cmd=()
[ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends libteem-dev libopenvdb-dev libboost-dev libcgal-dev libvtk9-dev
