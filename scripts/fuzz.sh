#!/usr/bin/env bash
# Fuzzes the file readers for a while (default 300 s each) with libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer: `mesh` (OBJ, PLY, OFF, STL), `volume` (NRRD, NIfTI,
# MetaImage, VTK legacy, VTK XML .vti/.vts/.vtp, PLOT3D) or `all` (the default), one after the other.
#   bash scripts/fuzz.sh [seconds] [mesh|volume|all]
# Needs clang++ and its runtime (Debian: clang, libclang-rt-14-dev or the clang package's own).
# Crashing inputs are written to build-fuzz/ (crash-*); the seed corpora are small valid files
# of each format (data/formats/ for the volume readers).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-300}"
which="${2:-all}"
out="$root/build-fuzz"
mkdir -p "$out/corpus" "$out/volume-corpus"
glm_include="$(dirname "$(dirname "$(find /usr/include -name glm.hpp -path '*glm/glm.hpp' | head -1)")")"
fuzz_mesh() {
  clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$root/include" -I"$glm_include" \
    "$root/tests/fuzz/mesh_reader_fuzz.cpp" "$root/src/mesh/mesh_io.cpp" "$root/src/mesh/vertex_faces.cpp" "$root/src/core/vec.cpp" \
    -o "$out/mesh_reader_fuzz"
  # Seeds: small valid files of each format (first byte: 0 obj, 1 ply, 2 off, 3 stl).
  printf '\0v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4/1/1\nf 1 3 4\n' > "$out/corpus/obj"
  printf '\1ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$out/corpus/ply"
  printf '\2OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n4 0 3 2 1\n' > "$out/corpus/off"
  printf '\3solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' > "$out/corpus/stl"
  (cd "$out" && ./mesh_reader_fuzz -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=2048 -timeout=10 corpus)
}

fuzz_volume() {
  clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$root/include" -I"$glm_include" "$root/tests/fuzz/volume_reader_fuzz.cpp" \
    "$root"/src/core/{reader_util,vtk_xml,poly_data,atomic_write,vec,bounds}.cpp \
    "$root"/src/volume/{scal_vol_data,readers,grid_util,nifti,metaimage,vtk_xml,dicom,vect_vol_data,vector_readers}.cpp \
    -lz -lexpat -o "$out/volume_reader_fuzz"
  # Seeds: the first byte picks the reader (0 nrrd, 1 nii, 2 nii.gz, 3 mha, 4 vtk, 5 vti,
  # 6 vts, 7 vtp, 8 PLOT3D: the second byte splits the rest into grid and Q file), the rest is
  # a valid file of it.
  printf '\0NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678' > "$out/volume-corpus/nrrd"
  printf '\4# vtk DataFile Version 3.0\nv\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n' > "$out/volume-corpus/vtk"
  # PLOT3D, big-endian 2x2x2: the grid (padded with 81 zero bytes, which the reader accepts, so
  # that split byte 128 cuts exactly there) and a Q file of positive densities.
  python3 -c 'import struct, sys
xyz = struct.pack(">3i", 2, 2, 2) + struct.pack(">24f", *[float(i % 2) for i in range(24)]) + bytes(81)
q = struct.pack(">3i", 2, 2, 2) + struct.pack(">4f", 0.5, 0, 1e6, 0) + struct.pack(">40f", *([1.0] * 8 + [0.1 * i for i in range(32)]))
sys.stdout.buffer.write(bytes([8, 128]) + xyz + q)' > "$out/volume-corpus/plot3d"
  for f in "$root"/data/formats/*; do
    case "$f" in
      *.nii) tag='\1' ;; *.nii.gz) tag='\2' ;; *.mha) tag='\3' ;; *.vti) tag='\5' ;; *.vts) tag='\6' ;; *.vtp) tag='\7' ;;
      *) continue ;;
    esac
    { printf "$tag"; cat "$f"; } > "$out/volume-corpus/$(basename "$f")"
  done
  (cd "$out" && ./volume_reader_fuzz -max_total_time="$seconds" -max_len=8192 -rss_limit_mb=2048 -timeout=10 volume-corpus)
}

case "$which" in
  mesh) fuzz_mesh ;;
  volume) fuzz_volume ;;
  all) fuzz_mesh && fuzz_volume ;;
  *) echo "fuzz.sh: expected mesh, volume or all, got '$which'" >&2; exit 2 ;;
esac
