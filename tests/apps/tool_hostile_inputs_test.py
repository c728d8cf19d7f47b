#!/usr/bin/env python3
"""Hostile inputs through the `smurf` tool, as a table (issue #19): each case is a small file that
lies (huge claimed sizes, bombs, truncation, wrong types, bad numbers) or an option out of range.
Each must end with a clear message naming the file and the field (or the option), exit code 1
(2 for usage errors), no output file left behind, and peak memory bounded: the tool runs under
an address-space limit (ulimit -v), and its peak resident size must stay below a small multiple of
what the input can honestly need.

Usage: tool_hostile_inputs_test.py SMURF_TOOL OUT_DIR [CASE ...]
With SMURF_HOSTILE_NO_LIMIT=1 (the sanitizer build, whose shadow memory cannot run under an
address-space limit) the limit and the memory caps are left out; everything else is checked.
"""

import gzip
import os
import re
import resource
import struct
import subprocess
import sys
import zlib

TOOL, OUT = sys.argv[1], sys.argv[2]
ONLY = set(sys.argv[3:])
LIMIT = 1200 * 1024 * 1024  # address space: what a bomb may reach before it must fail
NO_LIMIT = os.environ.get("SMURF_HOSTILE_NO_LIMIT") == "1"
LIMITED = "(under the limit) "  # a message piece that holds only under the address-space limit
os.makedirs(OUT, exist_ok=True)


def path(name):
    return os.path.join(OUT, name)


def write(name, data):
    with open(path(name), "wb") as f:
        f.write(data)
    return path(name)


def gzip_of_zeros(total):
    z = zlib.compressobj(9, zlib.DEFLATED, 31)
    chunk = bytes(1 << 24)
    parts = [z.compress(chunk) for _ in range(total >> 24)]
    return b"".join(parts) + z.flush()


def zlib_of_zeros(total):
    z = zlib.compressobj(9)
    chunk = bytes(1 << 24)
    return b"".join(z.compress(chunk) for _ in range(total >> 24)) + z.flush()


def nifti1(dims, datatype=2, bitpix=8, vox_offset=352.0, extra=b""):
    h = bytearray(348)
    struct.pack_into("<i", h, 0, 348)
    struct.pack_into("<8h", h, 40, *([len(dims)] + list(dims) + [1] * (7 - len(dims))))
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<8f", h, 76, 1, 1, 1, 1, 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, vox_offset)
    struct.pack_into("<f", h, 112, 1.0)  # scl_slope
    h[344:348] = b"n+1\0"
    return bytes(h) + b"\0\0\0\0" + extra


def render_volume(f, *more):
    return ["render", "--volume", f, "--iso", "0.5", "--size", "32x32", "--no-progress", "-o", path("out.png"), *more]


# name -> (arguments, exit code, message pieces (regular expressions, all must match), RSS cap MB)
CASES = {}


def case(name, args, code, pieces, rss_mb=300):
    CASES[name] = (args, code, pieces, rss_mb)


def build_cases():
    # --- volumes ---
    f = write("bomb.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 1024\nencoding: gzip\n\n"
              + gzip_of_zeros(768 << 20))
    # Under the limit the inflation runs out of memory; without it (the sanitizer build) the data
    # ends first.
    case("nrrd_gzip_bomb", render_volume(f), 1,
         [r"bomb\.nrrd': data: ", LIMITED + r"out of memory after inflating \d+ of the 17179869184 bytes the sizes claim"],
         rss_mb=1200)
    f = write("short_raw.nrrd", b"NRRD0004\ntype: float\ndimension: 3\nsizes: 4096 4096 1024\nendian: little\nencoding: raw\n\n" + bytes(1024))
    case("nrrd_raw_claims_64GiB", render_volume(f), 1, [r"short_raw\.nrrd'", r"(sizes|data)", r"68719476736"])
    f = write("hex.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 0x4 4 4\nencoding: raw\n\n" + bytes(64))
    case("nrrd_hex_size", render_volume(f), 1, [r"hex\.nrrd'", r"sizes"])
    f = write("trunc.nrrd", b"NRRD0004\ntype: short\ndimension: 3\nsizes: 8 8 8\nendian: little\nencoding: gzip\n\n" + gzip.compress(os.urandom(1024))[:300])
    case("nrrd_truncated_gzip", render_volume(f), 1, [r"trunc\.nrrd'", r"data"])
    f = write("huge.nii", nifti1([4096, 4096, 4096]))
    case("nifti_claims_64GiB", render_volume(f), 1, [r"huge\.nii'", r"dim\[1\.\.3\]: grid: more than 2\^34 samples"])
    f = write("short.nii.gz", gzip.compress(nifti1([2048, 2048, 2048]) + bytes(1 << 20)))
    case("nifti_gz_short", render_volume(f), 1, [r"short\.nii\.gz'", r"data"])
    f = write("badtype.nii", nifti1([4, 4, 4], datatype=1536, bitpix=128) + bytes(64 * 16))
    case("nifti_float128", render_volume(f), 1, [r"badtype\.nii'", r"datatype"])
    f = write("bomb.mha", b"ObjectType = Image\nNDims = 3\nDimSize = 4096 4096 1024\nElementType = MET_UCHAR\n"
              b"CompressedData = True\nElementDataFile = LOCAL\n" + zlib_of_zeros(256 << 20))
    case("metaimage_zlib_claims_16GiB", render_volume(f), 1, [r"bomb\.mha'", r"(DimSize|data)"], rss_mb=1200)
    f = write("huge.vti", b'<?xml version="1.0"?>\n<VTKFile type="ImageData" version="1.0" byte_order="LittleEndian">'
              b'<ImageData WholeExtent="0 4095 0 4095 0 4095" Origin="0 0 0" Spacing="1 1 1">'
              b'<Piece Extent="0 4095 0 4095 0 4095"><PointData Scalars="v">'
              b'<DataArray type="Float32" Name="v" format="ascii">0 1 2 3</DataArray>'
              b'</PointData></Piece></ImageData></VTKFile>\n')
    case("vti_extent_claims_256GiB", render_volume(f), 1, [r"huge\.vti'", r"(ImageData|Extent)"])
    f = write("huge.vtk", b"# vtk DataFile Version 3.0\nx\nBINARY\nDATASET STRUCTURED_POINTS\nDIMENSIONS 4096 4096 4096\n"
              b"ORIGIN 0 0 0\nSPACING 1 1 1\nPOINT_DATA 68719476736\nSCALARS v float 1\nLOOKUP_TABLE default\n" + bytes(4096))
    case("vtk_legacy_claims_256GiB", render_volume(f), 1, [r"huge\.vtk'", r"DIMENSIONS"])
    f = write("lobster.raw", bytes(1000))
    case("raw_shorter_than_its_size", ["render", "--volume", f, "--raw", "64x64x64:uint8:little:1,1,1", "--iso", "1",
                                       "--size", "32x32", "--no-progress", "-o", path("out.png")], 1,
         [r"lobster\.raw'", r"262144"])
    # --- meshes ---
    f = write("huge.ply", b"ply\nformat binary_little_endian 1.0\nelement vertex 50000000\nproperty float x\n"
              b"property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
              + os.urandom(1 << 20))
    case("ply_claims_50M_vertices", ["render", "--mesh", f, "--size", "32x32", "--no-progress", "-o", path("out.png")], 1,
         [r"huge\.ply'", r"vertex"])
    f = write("huge.off", b"OFF\n1000000000 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    case("off_claims_1e9_vertices", ["render", "--mesh", f, "--size", "32x32", "--no-progress", "-o", path("out.png")], 1,
         [r"huge\.off'", r"vert"])
    f = write("nan.obj", b"v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n")
    case("obj_nan_coordinate", ["render", "--mesh", f, "--size", "32x32", "--no-progress", "-o", path("out.png")], 1,
         [r"nan\.obj'", r"(line 2|coordinate|finite)"])
    # --- scene files ---
    f = write("radius.json", b'{"surfaces": [{"type": "sphere", "radius": 1e400}]}')
    case("scene_number_beyond_double", ["render", f, "--no-progress", "-o", path("out.png")], 1, [r"radius\.json'", r"1e400|range"])
    f = write("dup.json", b'{"surfaces": [{"type": "sphere", "radius": 1, "radius": 2}]}')
    case("scene_duplicate_key", ["render", f, "--no-progress", "-o", path("out.png")], 1, [r"dup\.json'", r"radius", r"(duplicate|twice)"])
    case("scene_is_a_directory", ["render", OUT, "--no-progress", "-o", path("out.png")], 1, [re.escape(OUT), r"director"])
    write("x.nrrd", b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: raw\n\n" + bytes(64))
    f = write("isos.json", ('{"surfaces": [{"type": "volume", "file": "x.nrrd", "iso": [' + ",".join(["1"] * 10000) + "]}]}").encode())
    case("scene_too_many_isovalues", ["render", f, "--no-progress", "-o", path("out.png")], 1, [r"isos\.json'", r"surfaces\[0\]\.iso: at most"])
    f = write("seeds.json", b'{"surfaces": [{"type": "stream", "flow": "abc", "seed": [[1, 1, 1], [2, 1, 1]], '
              b'"time": 1, "seeds": 100000000}]}')
    case("scene_too_many_seeds", ["render", f, "--no-progress", "-o", path("out.png")], 1, [r"seeds\.json'", r"surfaces\[0\]\.seeds"])
    os.makedirs(path("empty_series"), exist_ok=True)
    write("empty_series/notes.txt", b"not a DICOM file")
    case("volume_folder_without_dicom", render_volume(path("empty_series")), 1, [r"empty_series", r"DICOM"])
    # --- options ---
    case("unknown_surface", ["render", "--surface", "klein", "--no-progress", "-o", path("out.png")], 2,
         [r"unknown surface 'klein'"])
    case("negative_width", ["lineart", "--surface", "torus", "--width", "-1", "-o", path("out.svg")], 2, [r"--width"])
    # Refused before the volume is read: its file does not even exist.
    case("spacing_below_the_pen", ["lineart", "--volume", path("missing.nrrd"), "--iso", "1", "--tone", "--spacing", "0.5,24",
                                   "-o", path("out.svg")], 2, [r"tone\.even\.minSpacing", r"pen's width"])
    case("tone_curve_not_numbers", ["lineart", "--surface", "torus", "--tone", "--tone-curve", "0.2,dark", "-o", path("out.svg")],
         2, [r"--tone-curve", r"two finite numbers"])
    case("output_folder_missing", ["render", "--surface", "torus", "--no-progress", "-o", path("no/such/out.png")], 1,
         [r"out\.png", r"does not exist"])
    case("threads_out_of_range", ["render", "--surface", "torus", "-j", "100000", "-o", path("out.png")], 2, [r"--threads"])
    case("image_too_large", ["render", "--surface", "torus", "--size", "200000x200000", "--no-progress", "-o", path("out.png")],
         2, [r"--size"])
    os.makedirs(path("dir.png"), exist_ok=True)
    case("output_is_a_directory", ["render", "--surface", "torus", "--size", "16x16", "--no-progress", "-o", path("dir.png")],
         1, [r"dir\.png", r"is a directory"], rss_mb=60)
    case("seeds_out_of_range", ["render", "--stream", "abc", "--seed", "1,1,1:2,1,1", "--seeds", "100000000",
                                "-o", path("out.png")], 2, [r"--seeds"])


def run(name):
    args, code, pieces, rss_mb = CASES[name]
    outputs = [path("out.png"), path("out.svg")]
    for out_file in outputs:
        if os.path.exists(out_file):
            os.remove(out_file)

    def limit():
        resource.setrlimit(resource.RLIMIT_AS, (LIMIT, LIMIT))

    p = subprocess.Popen([TOOL, *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                         preexec_fn=None if NO_LIMIT else limit)
    _, status, usage = os.wait4(p.pid, 0)
    err = p.stderr.read().decode(errors="replace").strip()
    p.stderr.close()
    rc = os.waitstatus_to_exitcode(status)
    rss = usage.ru_maxrss / 1024  # MB
    problems = []
    if rc != code:
        problems.append(f"exit code {rc}, expected {code}")
    for piece in pieces:
        if piece.startswith(LIMITED):
            if NO_LIMIT:
                continue
            piece = piece[len(LIMITED):]
        if not re.search(piece, err):
            problems.append(f"message lacks /{piece}/")
    if any(os.path.exists(out_file) for out_file in outputs) or any(n.startswith(".") for n in os.listdir(OUT)):
        problems.append("an output (or temporary) file was left behind")
    if rss > rss_mb and not NO_LIMIT:
        problems.append(f"peak memory {rss:.0f} MB > {rss_mb} MB")
    print(f"{'FAIL' if problems else 'ok  '} {name}: exit {rc}, {rss:.0f} MB: {err[:300]}")
    for problem in problems:
        print(f"     {problem}")
    return not problems


def main():
    build_cases()
    names = [n for n in CASES if not ONLY or n in ONLY]
    failed = [n for n in names if not run(n)]
    print(f"{len(names) - len(failed)} of {len(names)} hostile inputs handled")
    sys.exit(1 if failed else 0)


main()
