#!/usr/bin/env bash
# A gzip NRRD whose header claims 16 GiB and whose 0.75 MB of data inflate to 768 MiB, read
# by `smurf render` under a 1.2 GB address-space limit: the reader must end with a clear error
# naming the file and the field (exit 1, no output file), not an abort (issue #19 item 3).
# Usage: tool_memory_limit_test.sh SMURF_TOOL OUT_DIR
set -euo pipefail
tool=$1 out=$2
rm -rf "$out" && mkdir -p "$out"
python3 - "$out/bomb.nrrd" <<'PY'
import sys, zlib
header = b"NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4096 4096 1024\nencoding: gzip\n\n"
z = zlib.compressobj(9, zlib.DEFLATED, 31)
zeros = bytes(1 << 26)
data = b"".join(z.compress(zeros) for _ in range(12)) + z.flush()
open(sys.argv[1], "wb").write(header + data)
PY
set +e
err=$( (ulimit -v 1200000; "$tool" render --volume "$out/bomb.nrrd" --iso 0.5 --size 64x64 --no-progress \
        -o "$out/out.png") 2>&1 >/dev/null)
rc=$?
set -e
echo "exit $rc: $err"
[[ $rc -eq 1 ]] || { echo "FAIL: expected exit code 1"; exit 1; }
[[ $err == *"bomb.nrrd': data: out of memory after inflating"*"of the 17179869184 bytes the sizes claim"* ]] ||
  { echo "FAIL: the message does not name the file, the field and the sizes"; exit 1; }
[[ ! -e $out/out.png ]] || { echo "FAIL: an output file was left behind"; exit 1; }
