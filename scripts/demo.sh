#!/usr/bin/env bash
# The main job: installs what is missing, builds smurf, and renders the demo images of the
# built-in surfaces into out/demo/ (override with SMURF_DEMO_DIR).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SMURF_BUILD_DIR:-$root/build}"
out="${SMURF_DEMO_DIR:-$root/out/demo}"
bash "$root/scripts/build.sh"
mkdir -p "$out"
tool="$build/bin/smurf"
for surface in $("$tool" surfaces); do
  "$tool" render --surface "$surface" --mode shaded --size 640x480 -o "$out/$surface-shaded.png"
done
for surface in torus tanglecube ellipsoid enneper saddle; do
  "$tool" render --surface "$surface" --mode curvature --curvature mean --size 640x480 \
    -o "$out/$surface-mean-curvature.png"
  "$tool" render --surface "$surface" --mode curvature --curvature gaussian --size 640x480 \
    -o "$out/$surface-gaussian-curvature.png"
done
for surface in torus tanglecube parametric-torus; do
  "$tool" render --surface "$surface" --mode contour --size 640x480 -o "$out/$surface-contour.png"
done
"$build/bin/fig9_contours" "$out/fig9_contours.png"
# The sample data that ships in data/ (data/README.md: what each file is, its source and licence).
samples="$root/data"
"$build/bin/fig7_curvature_crosses" "$out/skull-curvature-crosses.png" "$samples/volumes/skull_64.nii.gz" 2.9
"$build/bin/transparent_layers" "$out/brain-transparent-layers.png" "$samples/volumes/colin27_brain.nii.gz" 45 100
"$build/bin/fig9_contours" "$out/heart-contours.png" "$samples/volumes/heart.vti" 100
"$tool" render "$root/docs/scenes/brain_layers.json" -o "$out/scene-brain-layers.png"
"$tool" render --volume "$samples/volumes/skull_64.nii.gz" --iso 2.9 --kernel bspline --mode curvature \
  --size 640x640 -o "$out/skull-mean-curvature.png"
"$tool" render --mesh "$samples/meshes/bunny_res3.ply" --mode contour --view 0,0,-1 --up 0,1,0 \
  --size 640x640 -o "$out/bunny-res3-contour.png"
"$tool" curvature "$samples/meshes/armadillo.off" -o "$out/armadillo-curvature.csv" --timing
"$tool" lineart "$samples/meshes/armadillo.off" --view 0,0,1 -o "$out/armadillo-lineart.svg"
"$tool" lineart "$samples/meshes/armadillo.off" --view 0,0,1 --tone -o "$out/armadillo-lineart-tone.png"
"$tool" lineart --volume "$samples/volumes/skull_64.nii.gz" --iso 2.9 --kernel bspline --tone \
  -o "$out/skull-lineart-tone.png"
"$tool" render --stream "$samples/vectors/disk_out_ref.vti" --seed 0.5,0,1:4.5,0,1 --time 2 --no-refine \
  --view 1,0.6,-0.5 --up 0,0,1 --size 640x640 -o "$out/disk-stream-surface.png"
# The developers' datasets of ../shared/data, when present.
data="${SMURF_DATA_DIR:-$root/../shared/data}"
if [ -d "$data/volumes" ]; then
  lobster="$data/volumes/lobster_301x324x56_uint8.raw"
  "$build/bin/fig9_contours" "$out/fig8_lobster_contours.png" "$lobster" 50 301x324x56:uint8:little:1,1,1.4
  "$build/bin/fig7_curvature_crosses" "$out/fig7_curvature_crosses.png" \
    "$data/volumes/cthead_256x256x113_uint16be.raw" 1150 256x256x113:uint16:big:1,1,2
  "$build/bin/transparent_layers" "$out/transparent_layers.png" "$data/volumes/tooth_103x94x161_uint8.raw" 120 215 \
    103x94x161:uint8
  for mode in contour curvature; do
    "$tool" render --mesh "$data/meshes/bunny.ply" --mode "$mode" --view 0,0,-1 --up 0,1,0 \
      --size 640x640 -o "$out/bunny-$mode.png"
  done
  "$tool" render "$root/docs/scenes/lobster.json" -o "$out/scene-lobster.png"
  "$tool" curvature "$data/meshes/bunny.ply" -o "$out/bunny-curvature.csv" --timing
  "$tool" lineart "$data/meshes/bunny.ply" -o "$out/bunny-lineart.png"
  "$tool" lineart "$data/meshes/bunny.ply" -o "$out/bunny-lineart.svg"
  "$tool" lineart "$data/meshes/bunny.ply" --tone --light 1,1,1 --strokes 20000 --silhouette-weight 0 \
    -o "$out/bunny-lineart-tone.png"
  "$tool" lineart --volume "$lobster" --raw 301x324x56:uint8:little:1,1,1.4 --iso 50 --kernel bspline \
    --view 0,0,1 --up 0,-1,0 --strokes 20000 --light -1,-1,-1 -o "$out/lobster-lineart.png"
  "$tool" render --volume "$lobster" --raw 301x324x56:uint8:little:1,1,1.4 --iso 50 \
    --view 0,0,1 --up 0,-1,0 --size 640x640 -o "$out/lobster-shaded.png"
  "$tool" render --volume "$data/volumes/tooth_103x94x161_uint8.raw" --raw 103x94x161:uint8 \
    --iso 120 --kernel bspline --mode curvature --view 1,0.4,-0.3 --up 0,0,1 \
    --size 640x640 -o "$out/tooth-mean-curvature.png"
fi
flows=("$samples")
if [ -d "$data/vectors" ]; then flows+=("$data"); fi
"$build/bin/stream_surfaces" "$out" "${flows[@]}"
"$build/bin/curvature_colors" "$out"
"$build/bin/fig10_gaussian_curvature" "$out/fig10_gaussian_curvature.png"
"$build/bin/fig11_curvature_lines" "$out/fig11_curvature_lines.png"
"$tool" render --stream lorenz --seed -2,-2,20:2,2,20 --time 0.9 --mode contour --view -0.3,1,-0.4 \
  --size 640x480 -o "$out/lorenz-stream-surface.png"
"$tool" render "$root/docs/scenes/stream_helicoid.json" -o "$out/scene-stream-helicoid.png"
echo "smurf demo: $(ls "$out"/*.png | wc -l) images and $(ls "$out"/*.csv 2>/dev/null | wc -l) curvature tables in $out"
