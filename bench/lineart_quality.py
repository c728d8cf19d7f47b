#!/usr/bin/env python3
"""Stroke quality of `smurf lineart` on every dataset of ../shared/data it can draw (the meshes,
the scalar volumes' iso-surfaces) and on built-in analytic surfaces.

usage: bench/lineart_quality.py [SMURF_TOOL] [DATA_DIR] [STATS_TOOL] [--only NAME ...]
  defaults: build/bin/smurf, ../shared/data, DATA_DIR/../tools/lineart_stats.py
  (the project's own data/: build/bin/smurf data ../shared/tools/lineart_stats.py)

Each input is drawn at 1000 x 1000 with otherwise default settings, four ways:
  tone  --tone: tone-driven, evenly spaced hatching along the minimum-curvature direction,
        the curvature field at the drawing's scale (meshes: the vertex field smoothed;
        volumes: the volume blurred);
  max   the same across the form (--tone-direction max: the maximum-curvature direction);
  raw   --tone --field-scale 0: the same strokes on the estimator's own curvature field;
  rule  the paper's length rule (the default placement).
Printed per input and way, the numbers of lineart_stats.py (its header defines them): stroke
turning per 10 px (median, p90), strokes under 10 px, spacing CV, outline polylines under
20 px, the hatching strokes, the tone error (`--tone-error`: the mean absolute error of the ink
of 16 x 16 pixel tiles on the surface against the tone drawn for, with the tool's default
shading), and the tool's wall time without that measurement.
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

args = [a for a in sys.argv[1:]]
only = []
if "--only" in args:
    only = args[args.index("--only") + 1:]
    args = args[:args.index("--only")]
tool = args[0] if len(args) > 0 else "build/bin/smurf"
data = args[1] if len(args) > 1 else "../shared/data"
stats = args[2] if len(args) > 2 else os.path.join(data, "..", "tools", "lineart_stats.py")

meshes = sorted(f for f in os.listdir(os.path.join(data, "meshes")) if f.endswith((".ply", ".off", ".obj", ".stl")))
inputs = [(m, [os.path.join(data, "meshes", m)]) for m in meshes]
vol = os.path.join(data, "volumes")
volumes = [
    ("tooth iso 120", "tooth_103x94x161_uint8.raw", ["--raw", "103x94x161:uint8", "--iso", "120"]),
    ("CT head iso 1150", "cthead_256x256x113_uint16be.raw",
     ["--raw", "256x256x113:uint16:big:1,1,2", "--iso", "1150", "--kernel", "bspline", "--view", "0,1,0", "--up", "0,0,-1"]),
    ("lobster iso 50", "lobster_301x324x56_uint8.raw", ["--raw", "301x324x56:uint8:little:1,1,1.4", "--iso", "50"]),
    ("walnut iso 9000", "walnut_128x96x114_uint16.raw",
     ["--raw", "128x96x114:uint16:little:0.015625,0.015625,0.015625", "--iso", "9000"]),
    ("neghip iso 40", "neghip_64x64x64_uint8.raw", ["--raw", "64x64x64:uint8", "--iso", "40"]),
    ("hydrogen iso 20", "hydrogen_atom_128x128x128_uint8.raw", ["--raw", "128x128x128:uint8", "--iso", "20"]),
    ("nucleon iso 100", "nucleon.nrrd", ["--iso", "100"]),
    # The data that ships with the project (data/): run as bench/lineart_quality.py build/bin/smurf data
    # ../shared/tools/lineart_stats.py.
    ("skull iso 2.9", "skull_64.nii.gz", ["--iso", "2.9", "--kernel", "bspline"]),
    ("brain iso 45", "colin27_brain.nii.gz", ["--iso", "45"]),
    ("heart iso 100", "heart.vti", ["--iso", "100"]),
]
inputs += [(name, ["--volume", os.path.join(vol, f)] + extra) for name, f, extra in volumes if os.path.exists(os.path.join(vol, f))]
inputs += [(f"{s} (analytic)", ["--surface", s]) for s in ("ellipsoid", "torus", "tanglecube")]
if only:
    inputs = [(n, a) for n, a in inputs if any(o in n for o in only)]

print("smurf lineart INPUT --size 1000x1000 [--tone [--tone-direction max | --field-scale 0]]; numbers of lineart_stats.py")
print(f"{'input':<24} {'way':>5} {'turn med':>9} {'turn p90':>9} {'<10 px':>7} {'spacing CV':>11} "
      f"{'outl <20px':>11} {'strokes':>8} {'tone err':>9} {'seconds':>8}")
with tempfile.TemporaryDirectory() as tmp:
    for name, source in inputs:
        for label, extra in (("tone", ["--tone"]), ("max", ["--tone", "--tone-direction", "max"]),
                             ("raw", ["--tone", "--field-scale", "0"]), ("rule", [])):
            svg = os.path.join(tmp, "out.svg")
            start = time.monotonic()
            run = subprocess.run([tool, "lineart"] + source + ["--size", "1000x1000", "--no-progress", "--tone-error",
                                                               "--timing", "-o", svg] + extra,
                                 check=True, capture_output=True, text=True)
            # The tool's wall time without the tone error's own phase (one more ray per pixel).
            seconds = time.monotonic() - start - float(re.search(r"tone error ([0-9.]+)\n", run.stderr).group(1))
            tone_error = float(re.search(r"tone error ([0-9.]+), bias", run.stderr).group(1))
            s = json.loads(subprocess.run([sys.executable, stats, svg], check=True, capture_output=True,
                                          text=True).stdout)
            def get(key, fmt):
                return format(s[key], fmt) if key in s else "-"
            print(f"{name:<24} {label:>5} {get('turn_per10px_median', '.1f'):>9} {get('turn_per10px_p90', '.1f'):>9} "
                  f"{get('frac_lt10px', '.2f'):>7} {get('nn_dist_cv', '.2f'):>11} {get('outline_frac_lt20px', '.2f'):>11} "
                  f"{s['hatch_strokes']:>8} {tone_error:>9.3f} {seconds:>8.2f}", flush=True)
