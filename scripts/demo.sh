#!/usr/bin/env bash
# Installs what is missing, builds, and runs the main job on a stock scene:
# render the letter "4" (confocal, 64 x 64), reconstruct it with phasor-field RSD, LCT and f-k,
# and write volumes and images into ./out.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
mkdir -p out
NLOS=./build/nlos
$NLOS render scenes/stock/letter4.json -o out/letter4.h5
$NLOS info out/letter4.h5
for m in rsd lct fk; do
  $NLOS recon out/letter4.h5 --method "$m" -o "out/letter4_$m.h5" --png "out/letter4_$m"
done
echo "demo: images in out/letter4_{rsd,lct,fk}_{front,top,side,depth}.png"
