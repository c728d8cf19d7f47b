#!/usr/bin/env python3
"""Stroke quality of `smurf lineart --tone` on the meshes of ../shared/data, with the curvature
field strokes follow taken at the default scale and as the estimator gives it (--field-scale 0),
and with the silhouettes along mesh edges instead of smooth (--edge-silhouettes).

usage: bench/lineart_quality.py [SMURF_TOOL] [DATA_DIR] [STATS_TOOL]
  defaults: build/bin/smurf, ../shared/data, ../shared/tools/lineart_stats.py

Prints, per mesh and variant, the numbers of lineart_stats.py (its header defines them):
stroke turning per 10 px (median, p90), strokes under 10 px, spacing CV, outlines under
20 px, and the tool's wall time, for 1000 x 1000 pictures with otherwise default settings.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

tool = sys.argv[1] if len(sys.argv) > 1 else "build/bin/smurf"
data = sys.argv[2] if len(sys.argv) > 2 else "../shared/data"
stats = sys.argv[3] if len(sys.argv) > 3 else os.path.join(data, "..", "tools", "lineart_stats.py")
meshes = sorted(f for f in os.listdir(os.path.join(data, "meshes")) if f.endswith((".ply", ".off", ".obj", ".stl")))

print("smurf lineart MESH --tone --size 1000x1000 [--field-scale 0 | --edge-silhouettes]; numbers of lineart_stats.py")
print(f"{'mesh':<15} {'field':>9} {'turn med':>9} {'turn p90':>9} {'<10 px':>7} {'spacing CV':>11} "
      f"{'outl <20px':>11} {'strokes':>8} {'seconds':>8}")
with tempfile.TemporaryDirectory() as tmp:
    for mesh in meshes:
        for label, extra in (("default", []), ("raw", ["--field-scale", "0"]), ("edges", ["--edge-silhouettes"])):
            svg = os.path.join(tmp, "out.svg")
            start = time.monotonic()
            subprocess.run([tool, "lineart", os.path.join(data, "meshes", mesh), "--tone", "--size", "1000x1000",
                            "--no-progress", "-o", svg] + extra, check=True, capture_output=True)
            seconds = time.monotonic() - start
            s = json.loads(subprocess.run([sys.executable, stats, svg], check=True, capture_output=True,
                                          text=True).stdout)
            print(f"{mesh:<15} {label:>9} {s['turn_per10px_median']:>9.1f} {s['turn_per10px_p90']:>9.1f} "
                  f"{s['frac_lt10px']:>7.2f} {s['nn_dist_cv']:>11.2f} {s['outline_frac_lt20px']:>11.2f} "
                  f"{s['hatch_strokes']:>8} {seconds:>8.2f}", flush=True)
