#!/usr/bin/env bash
# Regenerates the thesis's figures this project reproduces, with their numbers: the Chapter 4 and 5
# analyses (`nlos analyze`) into out/figures/, drawn by reproduction/analyses.py into
# docs/images/repro_*.png and docs/reproduction.md; then the pages rendered and reconstructed by
# reproduction/<topic>.py (Ch. 2 and 3 and the rotating S; the room comparison; the PSF from
# point targets; multibounce light; the rotating patch's gap to the cone) into
# docs/reproduction_<topic>.md. Each figure: the command, our numbers, the
# thesis's value or claim beside them, and whether it holds.
#
# Usage: scripts/figures.sh [--quick|--full]      (NLOS=path/to/nlos to use another build)
#   --quick (default) coarse numerical MTFs (32^3 voxels, 20 cycles/m of path), a small
#           exhaustive layout, the rotating-patch figure (Fig. 5.7) taken from the committed
#           docs/images/visibility_patch.png, and each page's quick mode; about 20 minutes on a
#           2-core machine (1190 s under load: analyses 6 min, ch23 3.5, room 3, psf 2, multibounce
#           2, visibility 3).
#   --full  the analyses' default MTF resolution (64^3 voxels, 45 cycles/m), finer PSF spectra and
#           maps, a denser exhaustive layout, and the rendered rotating-patch experiment
#           (scripts/visibility_experiment.sh lct and fbp) redrawn into visibility_patch.png.
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=quick
for a in "$@"; do
  case "$a" in
    --quick) MODE=quick ;;
    --full) MODE=full ;;
    -h|--help) sed -n 2,16p "$0"; exit 0 ;;
    *) echo "usage: $0 [--quick|--full]" >&2; exit 2 ;;
  esac
done
NLOS=${NLOS:-./build/nlos}
PYTHON=${PYTHON:-/usr/bin/python3}   # Debian's, with numpy and matplotlib
[ -x "$PYTHON" ] || PYTHON=python3
[ -x "$NLOS" ] || { echo "error: $NLOS not found: build first (scripts/build.sh) or set NLOS" >&2; exit 2; }
OUT=out/figures
rm -rf "$OUT"
mkdir -p "$OUT"/{mtf,falloff,illum,features,walls,patches,psf,wdf}
T0=$(date +%s)

if [ "$MODE" = quick ]; then
  MTF=(--n 32 --nu 20); PSF_N=32; MAP=12; EXH=3,3; WDF_N=512
else
  MTF=(--n 64 --nu 45); PSF_N=64; MAP=24; EXH=5,5; WDF_N="512 1024"
fi
log() { echo "[$(( $(date +%s) - T0 )) s] $*" >&2; }
PAGES="ch23 room psf multibounce visibility"

# Fig. 5.3 / 5.9: local MTFs at five points under a 0.5 m aperture (depth and lateral offset vary),
# planar (PRT) and spherical (SRT) on the confocal layout, elliptical (ERT) with one laser at the
# centre; without (Fig. 5.3) and with (Fig. 5.9) the 1/r^2 falloff per leg.
POINTS=("0,0,0.5" "0.15,0,0.5" "0.3,0,0.5" "0,0,1" "0.3,0,1")
for i in "${!POINTS[@]}"; do
  p=${POINTS[$i]}; k=$((i + 1))
  log "Fig. 5.3/5.9: point $k ($p)"
  for fo in "" --falloff; do
    dir=$OUT/mtf; [ -n "$fo" ] && dir=$OUT/falloff
    $NLOS analyze cone --layout confocal --aperture 0.5,0.5 --point "$p" --model planar "${MTF[@]}" $fo --out "$dir/p${k}_planar" >/dev/null
    $NLOS analyze cone --layout confocal --aperture 0.5,0.5 --point "$p" --model spherical "${MTF[@]}" $fo --out "$dir/p${k}_spherical" >/dev/null
    $NLOS analyze cone --layout laser --laser 0,0 --aperture 0.5,0.5 --point "$p" --model elliptical "${MTF[@]}" $fo --out "$dir/p${k}_elliptical" >/dev/null
  done
done

# Fig. 5.10: one point 0.5 m deep, the 0.5 m sensor aperture, several illumination layouts.
log "Fig. 5.10: illumination layouts"
I=$OUT/illum
$NLOS analyze cone --layout laser --laser 0,0 --aperture 0.5,0.5 --point 0,0,0.5 --model elliptical "${MTF[@]}" --out $I/laser1 >/dev/null
$NLOS analyze cone --layout laser --laser -0.2,0,0,0,0.2,0 --aperture 0.5,0.5 --point 0,0,0.5 --model elliptical "${MTF[@]}" --out $I/laser3 >/dev/null
$NLOS analyze cone --layout exhaustive --laser-grid $EXH --aperture 0.5,0.5 --point 0,0,0.5 --model elliptical "${MTF[@]}" --out $I/exhaustive >/dev/null
$NLOS analyze cone --layout confocal --aperture 0.5,0.5 --point 0,0,0.5 --model spherical "${MTF[@]}" --out $I/confocal >/dev/null
for g in 3 5 8; do  # denser laser grids filling the aperture (analytic cones only)
  $NLOS analyze cone --layout exhaustive --laser-grid $g,$g --aperture 0.5,0.5 --point 0,0,0.5 --analytic-only --out $I/grid$g >/dev/null
done
for x in -0.2 0.2; do  # each laser of the row alone: the rotation of the single-laser cone
  $NLOS analyze cone --layout laser --laser $x,0 --aperture 0.5,0.5 --point 0,0,0.5 --analytic-only --out $I/laser_at$x >/dev/null
done

# Fig. 5.4: in-cone spectral energy of the local features under rotation (1 m confocal aperture, 1 m deep).
log "Fig. 5.4: features"
for f in patch edge corner gap curved; do
  $NLOS analyze visibility --layout confocal --aperture 1,1 --feature $f --point 0,0,1 --size 0.1 --spectra 0,60 \
    --out $OUT/features/$f >/dev/null
done

# Fig. 5.6: invisible walls (2D confocal data of walls at angle theta).
log "Fig. 5.6: walls"
$NLOS analyze walls --theta 30 60 100 120 150 --out $OUT/walls/walls >/dev/null

# Fig. 5.1 / 5.8: the three patches: in-cone energy of each at its position, and a rendered
# reconstruction (filtered backprojection, as the thesis's experiments) of the stock scene.
log "Fig. 5.8: three patches"
P=$OUT/patches
N3=-0.5,0,-0.8660254   # yaw 30 deg: both a and c
$NLOS analyze visibility --layout confocal --aperture 1,1 --feature patch --point 0.35,0,0.7 --normal $N3 --size 0.2 --psi 0 --out $P/a >/dev/null
$NLOS analyze visibility --layout confocal --aperture 1,1 --feature patch --point 0,0,1 --normal 0,0,-1 --size 0.2 --psi 0 --out $P/b >/dev/null
$NLOS analyze visibility --layout confocal --aperture 1,1 --feature patch --point -0.35,0,0.7 --normal $N3 --size 0.2 --psi 0 --out $P/c >/dev/null
$NLOS render scenes/stock/three_patches.json -o $P/three_patches.h5 --quiet
$NLOS recon $P/three_patches.h5 --method fbp --quiet -o $P/fbp.h5 --png $P/fbp --z-min 0.4 --z-max 1.3 >/dev/null
rm -f $P/three_patches.h5

# Fig. 4.3 / 4.5: the RSD PSF of a 2 m x 2 m aperture at lambda = 4 cm, five lateral positions at
# 0.5 m and the centre at 1 and 2 m; the Fresnel focusing error with confocal illumination.
log "Fig. 4.3/4.5: PSF and Fresnel error"
$NLOS analyze psf --wavelength 0.04 --aperture 1,1 --depths 0.5 1 2 --offsets 0 0.25 0.5 0.75 1 \
  --image-n $PSF_N --image-step 0.005 --map-depths 4 --map-offsets 4 --out $OUT/psf/psf >/dev/null
$NLOS analyze psf --wavelength 0.04 --aperture 1,1 --depths 0.5 2 --offsets 0 --illumination confocal \
  --image-n 32 --map-depths $MAP --map-offsets $MAP --out $OUT/psf/fresnel >/dev/null

# Fig. 4.2 / 4.4: WDFs of 1D wavefronts, RSD vs Fresnel; confocal vs single-point illumination.
log "Fig. 4.2/4.4: WDF"
# The drawn grid (256 samples, 0.64 m), then wider grids: a row is trusted where both WDF-domain
# operators reproduce direct propagation on its grid.
$NLOS analyze wdf --z 0.15 0.5 1 --out $OUT/wdf/wdf >/dev/null
for n in $WDF_N; do
  $NLOS analyze wdf --z 0.15 0.5 1 --n $n --out $OUT/wdf/wdf_n$n >/dev/null
done

# Fig. 5.7: the cone's prediction for the rotating patch (the layout of
# scripts/visibility_experiment.sh); the rendered experiment in full mode only (quick mode keeps the
# committed figure).
log "Fig. 5.7: rotating patch"
$NLOS analyze visibility --layout confocal --aperture 1,1 --grid 48,48 --point 0,0,0.8 --size 0.2 \
  --psi 0 10 20 30 40 50 60 --out $OUT/rotating_prediction >/dev/null
if [ "$MODE" = full ]; then
  log "Fig. 5.7: rendered rotating patch (lct, fbp)"
  NLOS=$NLOS bash scripts/visibility_experiment.sh lct out/visibility
  NLOS=$NLOS bash scripts/visibility_experiment.sh fbp out/visibility
  cp out/visibility/visibility_lct.json out/visibility/visibility_fbp.json $OUT/
  "$PYTHON" -m reproduction.visibility_figure docs/images/visibility_patch.png \
    fbp=out/visibility/visibility_fbp.json lct=out/visibility/visibility_lct.json
fi

# Chapters 2 and 3, the room comparison, the PSF measured from reconstructions and the
# multibounce scene: one script each (reproduction/<topic>.py), each writing its figures to
# docs/images/repro_<topic>_*.png and its page, copied to docs/reproduction_<topic>.md.
PYDIR=$(cd "$(dirname "$NLOS")" && pwd)/python
for topic in $PAGES; do
  log "page $topic: python3 -m reproduction.$topic --$MODE"
  PYTHONPATH="$PYDIR${PYTHONPATH:+:$PYTHONPATH}" "$PYTHON" -m reproduction.$topic --nlos "$NLOS" --out "$OUT/$topic" --$MODE
  cp "$OUT/$topic/section.md" docs/reproduction_$topic.md
done

T1=$(date +%s)
log "analyses done; drawing"
"$PYTHON" -m reproduction.analyses --mode "$MODE" --out "$OUT" --analysis-seconds $((T1 - T0)) \
  --nlos-version "$($NLOS --version 2>/dev/null || echo unknown)"
log "done"
