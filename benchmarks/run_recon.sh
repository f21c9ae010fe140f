#!/usr/bin/env bash
# Times every reconstruction method on synthetic confocal captures of 64x64x512 and 256x256x512,
# one process per row so peak memory is the method's own. Writes benchmarks/results/recon.csv.
# FFT plans come from the wisdom file (core/fft.h). A row whose run spent over 5 % of its time planning
# (a shape new to this machine) is written to results/recon_cold.csv and run again for recon.csv.
# Usage: benchmarks/run_recon.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
OUT=benchmarks/results/recon.csv
COLD=benchmarks/results/recon_cold.csv
HEAD="method,nx,ny,nt,seconds,peak_rss_bytes,capture_bytes,fft_floor_seconds,fft_floor,peak_error_vox,voxels,fft_planning_seconds"
# "<n> <method> [extra bench_recon options]"; direct backprojection is O(voxels x wall points): 64
# and 128 (13 minutes) only.
ROWS=(
  "64 rsd" "64 lct" "64 fk" "64 rsd-fresnel" "64 pf-lct" "64 rsd-photo" "64 rsd-perspective"
  "64 rsd-transient --frames 64" "64 fbp" "64 bp"
  "256 rsd" "256 rsd --frequency-block 8" "256 rsd --frequency-block 8 --sections 4" "256 lct" "256 fk"
  "256 rsd-fresnel" "256 pf-lct" "256 rsd-photo" "256 rsd-perspective" "256 rsd-transient --frames 32"
  "128 bp"
)
echo "$HEAD" > "$OUT"
echo "$HEAD" > "$COLD"
for r in "${ROWS[@]}"; do
  read -r n m extra <<< "$r"
  # shellcheck disable=SC2086
  if row=$("$BUILD/benchmarks/bench_recon" --method "$m" --n "$n" --bins 512 $extra 2>/dev/null); then
    if awk -F, '{exit !($12 > 0.05 && $12 > 0.05 * $5)}' <<< "$row"; then
      echo "$row" >> "$COLD"
      echo "(cold plans: $row)"
      # shellcheck disable=SC2086
      row=$("$BUILD/benchmarks/bench_recon" --method "$m" --n "$n" --bins 512 $extra 2>/dev/null)
    fi
    echo "$row" | tee -a "$OUT"
  else
    echo "$m $extra,$n,$n,512,failed,,,,,,," | tee -a "$OUT"
  fi
done
