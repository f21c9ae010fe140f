#!/usr/bin/env bash
# Times every reconstruction method on synthetic captures of 64x64x512, 256x256x512 and 512x512x2048,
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
# "<n> <bins> <method> [extra bench_recon options]". The 64^2 rows report the median of 10 runs in
# one process (the targets are medians; peak memory is that process's). Direct backprojection
# (--direct) is O(voxels x wall points): 64^2 and 128^2 only. At 512^2 x 2048 (the size of the public
# f-k captures) lct and fk need more memory than the machine has and refuse before any work.
ROWS=(
  "64 512 rsd --repeat 10" "64 512 rsd --scan single --repeat 10" "64 512 rsd-fresnel --repeat 10"
  "64 512 rsd-photo --repeat 10" "64 512 rsd-perspective --repeat 10" "64 512 rsd-transient --frames 64 --repeat 3"
  "64 512 lct --repeat 10" "64 512 fk --repeat 10" "64 512 pf-lct --repeat 10" "64 512 bp --repeat 10"
  "64 512 fbp --repeat 10" "64 512 bp --direct" "64 512 fbp --direct"
  "256 512 rsd" "256 512 rsd --frequency-block 61" "256 512 rsd --scan single" "256 512 lct" "256 512 fk"
  "256 512 rsd-fresnel" "256 512 pf-lct" "256 512 rsd-photo" "256 512 rsd-perspective"
  "256 512 rsd-transient --frames 32" "256 512 bp" "256 512 fbp"
  "128 512 bp --direct"
  "512 2048 rsd" "512 2048 lct" "512 2048 fk"
)
echo "$HEAD" > "$OUT"
echo "$HEAD" > "$COLD"
for r in "${ROWS[@]}"; do
  read -r n bins m extra <<< "$r"
  # shellcheck disable=SC2086
  if row=$("$BUILD/benchmarks/bench_recon" --method "$m" --n "$n" --bins "$bins" $extra 2>/tmp/bench_recon_err.txt); then
    if awk -F, '{exit !($12 > 0.05 && $12 > 0.05 * $5)}' <<< "$row"; then
      echo "$row" >> "$COLD"
      echo "(cold plans: $row)"
      # shellcheck disable=SC2086
      row=$("$BUILD/benchmarks/bench_recon" --method "$m" --n "$n" --bins "$bins" $extra 2>/dev/null)
    fi
    echo "$row" | tee -a "$OUT"
  else
    # A refusal (exit 2, e.g. not enough memory) is a row too, with its message.
    msg=$(tr ',\n' ';;' < /tmp/bench_recon_err.txt | tail -c 300)
    echo "$m $extra,$n,$n,$bins,refused,,,,$msg,,," | tee -a "$OUT"
  fi
done
