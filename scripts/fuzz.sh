#!/usr/bin/env bash
# Fuzzes the file readers for a while (default 300 s each) with libFuzzer, AddressSanitizer
# and UndefinedBehaviorSanitizer: `mesh` (OBJ, PLY, OFF, STL), `volume` (NRRD attached and
# detached, NIfTI, MetaImage, VTK legacy, VTK XML .vti/.vts/.vtp, PLOT3D, raw, DICOM series
# through GDCM when libgdcm-dev is installed and OpenVDB grids when libopenvdb-dev is; neither
# library is instrumented), `scene` (JSON
# scene files, every surface type built) or `all` (the default), one after the other.
#   bash scripts/fuzz.sh [seconds] [mesh|volume|scene|all]
# Needs clang++ and its runtime (Debian: clang, libclang-rt-14-dev or the clang package's own).
# Crashing inputs are written to build-fuzz/ (crash-*). The seed corpora are small valid files
# of each format (data/formats/ for the volume readers) and, where ../shared/data exists, the
# beginnings of the real datasets (their headers and first samples: real headers' variety).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
seconds="${1:-300}"
which="${2:-all}"
out="$root/build-fuzz"
shared="$root/../shared/data"
mkdir -p "$out/corpus" "$out/volume-corpus"
# seed TAG FILE NAME DIR: the tag byte(s) (printf escapes) and the first 6000 bytes of FILE.
seed() { { printf "$1"; head -c 6000 "$2"; } > "$4/$3"; }
glm_include="$(dirname "$(dirname "$(find /usr/include -name glm.hpp -path '*glm/glm.hpp' | head -1)")")"
fuzz_mesh() {
  clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
    -I"$root/include" -I"$glm_include" \
    "$root/tests/fuzz/mesh_reader_fuzz.cpp" "$root/src/mesh/mesh_io.cpp" "$root/src/mesh/vertex_faces.cpp" \
    "$root"/src/core/{vec,bounds,reader_util,large_arrays,vtk_xml,poly_data,atomic_write}.cpp -lz -lexpat \
    -o "$out/mesh_reader_fuzz"
  # Seeds: small valid files of each format (first byte: 0 obj, 1 ply, 2 off, 3 stl).
  printf '\0v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 2 3 4/1/1\nf 1 3 4\n' > "$out/corpus/obj"
  printf '\1ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$out/corpus/ply"
  printf '\2OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n4 0 3 2 1\n' > "$out/corpus/off"
  printf '\3solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' > "$out/corpus/stl"
  for f in "$shared"/meshes/*.ply "$shared"/meshes/*.off; do
    [ -f "$f" ] || continue
    case "$f" in *.ply) seed '\1' "$f" "real-$(basename "$f")" "$out/corpus" ;; *.off) seed '\2' "$f" "real-$(basename "$f")" "$out/corpus" ;; esac
  done
  (cd "$out" && ./mesh_reader_fuzz -max_total_time="$seconds" -max_len=16384 -rss_limit_mb=2048 -timeout=10 corpus)
}

fuzz_volume() {
  local gdcm=()
  if [ -d /usr/include/gdcm-3.0 ]; then
    gdcm=(-DSMURF_HAVE_GDCM -I/usr/include/gdcm-3.0 -lgdcmMSFF -lgdcmDSED -lgdcmDICT -lgdcmIOD -lgdcmCommon)
  else
    echo "fuzz.sh: GDCM not installed (libgdcm-dev): DICOM series are not fuzzed" >&2
  fi
  local vdb=()
  if [ -f /usr/include/openvdb/openvdb.h ]; then
    vdb=(-DSMURF_HAVE_OPENVDB -lopenvdb -lImath-3_1)
  else
    echo "fuzz.sh: OpenVDB not installed (libopenvdb-dev): .vdb grids are not fuzzed" >&2
  fi
  # SMURF_STD_THREADS: the block table's parallel loop on std::thread, not (uninstrumented) TBB
  # (which still gives the thread cap: -ltbb).
  clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -DSMURF_STD_THREADS \
    -I"$root/include" -I"$glm_include" "$root/tests/fuzz/volume_reader_fuzz.cpp" \
    "$root"/src/core/{reader_util,large_arrays,vtk_xml,poly_data,atomic_write,vec,bounds}.cpp \
    "$root"/src/volume/{scal_vol_data,readers,grid_util,nifti,metaimage,vtk_xml,dicom,child_process,vdb,vect_vol_data,vector_readers}.cpp \
    "${gdcm[@]}" "${vdb[@]}" -lz -lexpat -ltbb -o "$out/volume_reader_fuzz"
  # Seeds: the first byte picks the reader (0 nrrd, 1 nii, 2 nii.gz, 3 mha, 4 vtk, 5 vti,
  # 6 vts, 7 vtp, 8 PLOT3D, 9 detached NRRD, 10 raw: for these three the second byte splits the
  # rest into two files; 11 VTK legacy vectors; 12 a DICOM series, 13 an OpenVDB grid), the rest
  # is a valid file of it.
  printf '\0NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n\n12345678' > "$out/volume-corpus/nrrd"
  printf '\4# vtk DataFile Version 3.0\nv\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nSCALARS s float\nLOOKUP_TABLE default\n1 2 3 4 5 6 7 8\n' > "$out/volume-corpus/vtk"
  # PLOT3D, big-endian 2x2x2: the grid (padded with 81 zero bytes, which the reader accepts, so
  # that split byte 128 cuts exactly there) and a Q file of positive densities.
  python3 -c 'import struct, sys
xyz = struct.pack(">3i", 2, 2, 2) + struct.pack(">24f", *[float(i % 2) for i in range(24)]) + bytes(81)
q = struct.pack(">3i", 2, 2, 2) + struct.pack(">4f", 0.5, 0, 1e6, 0) + struct.pack(">40f", *([1.0] * 8 + [0.1 * i for i in range(32)]))
sys.stdout.buffer.write(bytes([8, 128]) + xyz + q)' > "$out/volume-corpus/plot3d"
  # A detached NRRD (split byte 233: the header's 84 bytes, then its data file input.data) and a
  # raw volume (split byte 128: its 16-byte layout, then 16 bytes of data).
  printf '\11\351NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: input.data\n\n12345678' \
    > "$out/volume-corpus/nhdr"
  printf '\12\200%s' '2x2x2:uint16:big0123456789abcdef' > "$out/volume-corpus/raw"
  # VTK legacy vectors (11) and a gzip NRRD.
  printf '\13# vtk DataFile Version 3.0\nv\nASCII\nDATASET STRUCTURED_POINTS\nDIMENSIONS 2 2 2\nPOINT_DATA 8\nVECTORS v float\n1 0 0 1 0 0 1 0 0 1 0 0 0 1 0 0 1 0 0 1 0 0 1 0\n' \
    > "$out/volume-corpus/vtk-vectors"
  python3 -c 'import gzip, sys
sys.stdout.buffer.write(b"\0NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: gzip\n\n" + gzip.compress(bytes(range(16))))' \
    > "$out/volume-corpus/nrrd-gzip"
  for f in "$root"/data/formats/*; do
    case "$f" in
      *.nii) tag='\1' ;; *.nii.gz) tag='\2' ;; *.mha) tag='\3' ;; *.vti) tag='\5' ;; *.vts) tag='\6' ;; *.vtp) tag='\7' ;;
      *.vdb) tag='\15' ;;
      *) continue ;;
    esac
    { printf "$tag"; cat "$f"; } > "$out/volume-corpus/$(basename "$f")"
  done
  # DICOM (12): the first two slices of each series in data/formats/ (first one's length in two
  # bytes). The real datasets: nucleon's detached NRRD (its data file renamed to input.data, as
  # the target names it), the VTK legacy and PLOT3D flows, the raw volumes (their layout from
  # their names), each cut to its first bytes.
  python3 - "$root/data/formats" "$shared" "$out/volume-corpus" <<'PY'
import pathlib, re, struct, sys
formats, shared, corpus = map(pathlib.Path, sys.argv[1:])
cut = 3000
for series in sorted(formats.glob("dicom_*")):
    files = sorted(series.iterdir())[:2]  # a multi-frame image is one file (the second left empty)
    one = files[0].read_bytes()
    two = files[1].read_bytes() if len(files) > 1 else b""
    (corpus / series.name).write_bytes(bytes([12]) + struct.pack("<H", len(one)) + one + two)
def split(tag, first, second):  # formats 8 and 9: the second byte says where the first file ends
    rest = first + second
    for k in range(1, 256):
        if len(rest) * k // 255 == len(first):
            return bytes([tag, k]) + rest
    return None
if shared.is_dir():
    v, f = shared / "volumes", shared / "vectors"
    if (v / "nucleon.nrrd").exists():
        header = re.sub(rb"datafile: .*", b"datafile: input.data", (v / "nucleon.nrrd").read_bytes())
        data = (v / "nucleon.raw").read_bytes()[: cut]
        for extra in range(255):  # shorten the data until a split byte falls on the header's end
            s = split(9, header, data[: cut - extra])
            if s: (corpus / "real-nucleon").write_bytes(s); break
    for name in ("carotid.vtk", "office.binary.vtk"):
        if (f / name).exists():
            (corpus / ("real-" + name)).write_bytes(bytes([11]) + (f / name).read_bytes()[:cut])
    for grid in ("bluntfin", "comb"):
        xyz, q = f / (grid + "xyz.bin"), f / (grid + "q.bin")
        if xyz.exists() and q.exists():
            for extra in range(255):
                s = split(8, xyz.read_bytes()[: 2000 - extra], q.read_bytes()[:1000])
                if s: (corpus / ("real-" + grid)).write_bytes(s); break
    for raw in sorted(v.glob("*.raw")):
        m = re.search(r"_(\d+)x(\d+)x(\d+)_(u?int\d+)(be)?\.raw$", raw.name)
        if not m: continue
        layout = f"{m[1]}x{m[2]}x{m[3]}:{m[4]}" + (":big" if m[5] else "")
        body = raw.read_bytes()[:cut]
        rest = layout.encode() + body
        for k in range(1, 256):
            if len(rest) * k // 255 == len(layout):
                (corpus / ("real-" + raw.stem)).write_bytes(bytes([10, k]) + rest); break
PY
  (cd "$out" && LSAN_OPTIONS="suppressions=$root/scripts/fuzz_lsan.supp" \
    ./volume_reader_fuzz -max_total_time="$seconds" -max_len=8192 -rss_limit_mb=2048 -timeout=10 volume-corpus)
}

# Scene files through loadScene: the whole library, instrumented for the fuzzer, in a static Clang
# build (build-fuzz/scene-build). Seeds: the scenes of docs/scenes/ with their files replaced by
# the small ones the target writes next to its input (ball.nrrd, tetra.off, flow.vtk).
fuzz_scene() {
  local b="$out/scene-build" flags="-O1 -g -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
  CXX=clang++ cmake -S "$root" -B "$b" -DCMAKE_BUILD_TYPE=Fuzz -DBUILD_SHARED_LIBS=OFF -DSMURF_FUZZ=ON \
        -DSMURF_BUILD_EXAMPLES=OFF -DSMURF_BUILD_BENCH=OFF -DSMURF_BUILD_PYTHON=OFF -DSMURF_BUILD_TOOL=OFF \
        "-DCMAKE_CXX_FLAGS=$flags" "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined" >/dev/null
  cmake --build "$b" -j "$(nproc)" --target scene_fuzz
  mkdir -p "$out/scene-corpus"
  for f in "$root"/docs/scenes/*.json; do
    sed -E -e 's#"file": "[^"]*\.(raw|nrrd)"#"file": "ball.nrrd"#' -e 's#"raw": "[^"]*", ##' \
           -e 's#"file": "[^"]*\.(ply|off|obj)"#"file": "tetra.off"#' "$f" > "$out/scene-corpus/$(basename "$f")"
  done
  printf '{"surfaces": [{"type": "mesh", "file": "tetra.off", "scale": 2}, {"type": "stream", "field": "flow.vtk", '\
'"seed": [[0, 0.2, 0.2], [0, 0.8, 0.8]], "time": 0.5, "seeds": 4}], "camera": {"view": [1, 0, 0]}}' \
    > "$out/scene-corpus/mesh_stream.json"
  (cd "$out" && "$b/bin/scene_fuzz" -max_total_time="$seconds" -max_len=4096 -rss_limit_mb=2048 -timeout=20 scene-corpus)
}

case "$which" in
  mesh) fuzz_mesh ;;
  volume) fuzz_volume ;;
  scene) fuzz_scene ;;
  all) fuzz_mesh && fuzz_volume && fuzz_scene ;;
  *) echo "fuzz.sh: expected mesh, volume, scene or all, got '$which'" >&2; exit 2 ;;
esac
