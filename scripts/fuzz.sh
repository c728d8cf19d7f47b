#!/usr/bin/env bash
# Fuzzes the mesh readers for a while (default 300 s) with libFuzzer, AddressSanitizer and
# UndefinedBehaviorSanitizer. Needs clang++ and its runtime (Debian: clang, libclang-rt-14-dev
# or the clang package's own). Crashing inputs are written to build-fuzz/ (crash-*); the seed
# corpus is the project's test meshes and the data meshes' headers.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-300}"
out="$root/build-fuzz"
mkdir -p "$out/corpus"
glm_include="$(dirname "$(dirname "$(find /usr/include -name glm.hpp -path '*glm/glm.hpp' | head -1)")")"
clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$root/include" -I"$glm_include" \
  "$root/tests/fuzz/mesh_reader_fuzz.cpp" "$root/src/mesh/mesh_io.cpp" "$root/src/mesh/vertex_faces.cpp" "$root/src/core/vec.cpp" \
  -o "$out/mesh_reader_fuzz"
# Seeds: small valid files of each format (first byte: 0 obj, 1 ply, 2 off, 3 stl).
printf '\0v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4/1/1\nf 1 3 4\n' > "$out/corpus/obj"
printf '\1ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$out/corpus/ply"
printf '\2OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n4 0 3 2 1\n' > "$out/corpus/off"
printf '\3solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' > "$out/corpus/stl"
cd "$out"
./mesh_reader_fuzz -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=2048 -timeout=10 corpus
