#!/bin/sh
# Regenerates the stock scenes in scenes/stock/ with the nlos binary.
# Usage: scenes/make_stock.sh [path/to/nlos]   (default: build/nlos beside this source tree)
# The capture configs (*.json) are written by hand; this script only writes the .gltf files.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
nlos=${1:-"$here/../build/nlos"}
out="$here/stock"
[ -x "$nlos" ] || { echo "error: $nlos is not an executable nlos binary" >&2; exit 2; }
mkdir -p "$out"
"$nlos" scene text --text 4 --height 0.5 --stroke_width 0.06 --center 0,0,0.8 -o "$out/letter4.gltf"
"$nlos" scene text --text 44i --height 0.35 --stroke_width 0.045 --spacing 0.07 --center 0,0,1.0 -o "$out/44i.gltf"
"$nlos" scene text --text NLOS --height 0.3 --stroke_width 0.04 --spacing 0.06 --center 0,0,1.0 -o "$out/NLOS.gltf"
"$nlos" scene text --text S --height 0.4 --stroke_width 0.05 --center 0,0,0.8 -o "$out/S.gltf"
"$nlos" scene bars --center 0,0,0.8 -o "$out/bars.gltf"
"$nlos" scene three_patches -o "$out/three_patches.gltf"
"$nlos" scene room --near 0.5 --far 2.5 -o "$out/room.gltf"
"$nlos" scene shelf -o "$out/shelf.gltf"
"$nlos" scene patch --width 0.2 --height 0.2 --center 0,0,0.8 -o "$out/patch.gltf"
