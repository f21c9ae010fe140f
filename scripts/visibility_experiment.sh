#!/usr/bin/env bash
# The rotating-patch experiment of the thesis's Fig. 5.7, end to end: render a 0.2 m patch at
# 0.8 m rotated by psi = 0..60 deg (confocal 48 x 48 on a 1 m wall, 16 ps bins, 66 ps jitter),
# reconstruct each with a method (default lct), and compare the recovered energy E(psi)/E(0) and
# psi_1/2 with the Fourier cone's prediction for the same layout.
# Usage: scripts/visibility_experiment.sh [method] [out-dir]   (needs a build: scripts/build.sh;
# NLOS=path/to/nlos to use another)
set -euo pipefail
cd "$(dirname "$0")/.."
METHOD=${1:-lct}
OUT=${2:-out/visibility}
NLOS=${NLOS:-./build/nlos}
mkdir -p "$OUT"
PSIS="0 10 20 30 40 50 60"
vols=()
for psi in $PSIS; do
  $NLOS scene patch --width 0.2 --height 0.2 --center 0,0,0.8 --yaw "$psi" -o "$OUT/patch$psi.gltf"
  cat > "$OUT/patch$psi.json" <<JSON
{ "scene": "patch$psi.gltf",
  "relay_wall": {"center": [0,0,0], "normal": [0,0,1], "up": [0,1,0], "size": [1,1], "albedo": 0.8},
  "scan": {"type": "confocal", "sensor_grid": [48,48]},
  "time": {"bins": 512, "bin_width_ps": 16, "start_ps": 0},
  "render": {"samples_per_point": 1024, "max_bounces": 3, "seed": 1},
  "sensor": {"jitter_fwhm_ps": 66},
  "output": "patch$psi.h5" }
JSON
  $NLOS render "$OUT/patch$psi.json" --quiet
  # The equal-sampling RSD cameras compute on the wall lattice (2.1 cm here): only the depth range.
  case "$METHOD" in
    rsd|rsd-photo|rsd-fresnel|rsd-transient) lateral=() ;;
    *) lateral=(--x-min -0.15 --x-max 0.15 --y-min -0.15 --y-max 0.15 --voxel 0.01) ;;
  esac
  $NLOS recon "$OUT/patch$psi.h5" --method "$METHOD" --quiet -o "$OUT/vol_${METHOD}_$psi.h5" \
    "${lateral[@]}" --z-min 0.65 --z-max 0.95 --voxel-z 0.01
  vols+=("$OUT/vol_${METHOD}_$psi.h5")
done
$NLOS analyze visibility --layout confocal --aperture 1,1 --grid 48,48 --point 0,0,0.8 --size 0.2 \
  --psi 0 10 20 30 40 50 60 --volumes "${vols[@]}" --out "$OUT/visibility_$METHOD"
