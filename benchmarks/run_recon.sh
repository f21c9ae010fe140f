#!/usr/bin/env bash
# Times every reconstruction method on synthetic confocal captures of 64x64x512 and 256x256x512,
# one process per (method, size) so peak memory is the method's own. Writes
# benchmarks/results/recon.csv. Usage: benchmarks/run_recon.sh [build-dir] [methods...]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
shift || true
METHODS=${*:-"rsd lct fk rsd-fresnel pf-lct rsd-photo rsd-perspective fbp bp"}
OUT=benchmarks/results/recon.csv
echo "method,nx,ny,nt,seconds,peak_rss_bytes,capture_bytes,fft_floor_seconds,fft_floor,peak_error_vox,voxels" > "$OUT"
for n in 64 256; do
  for m in $METHODS; do
    # direct backprojection is O(voxels x wall points): only at the small size
    if [ "$m" = bp ] || [ "$m" = fbp ]; then [ "$n" -gt 64 ] && continue; fi
    if row=$("$BUILD/benchmarks/bench_recon" --method "$m" --n "$n" --bins 512 2>/dev/null); then
      echo "$row" | tee -a "$OUT"
    else
      echo "$m,$n,$n,512,failed,,,,,," | tee -a "$OUT"
    fi
  done
done
