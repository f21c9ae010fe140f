#!/usr/bin/env bash
# RSD with the capture streamed from its file (core/capture_stream.h) against the same capture held
# in memory, and the memory plan's budgets (recon/rsd_plan.h). One process per row (bench_recon), so
# peak memory is the row's own; writes benchmarks/results/stream.csv. The files are written once
# into $DIR (default /tmp/nlos-stream; about 2.5 GiB with the 512^2 x 2048 capture).
# Usage: benchmarks/run_stream.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
DIR=${NLOS_STREAM_DIR:-/tmp/nlos-stream}
OUT=benchmarks/results/stream.csv
B="$BUILD/benchmarks/bench_recon"
mkdir -p "$DIR"
# The captures: bench_recon's synthetic ones as files (contiguous H), a chunked + gzip copy of the
# 256^2 one, and the 512^2 x 2048 capture of benchmarks/chunked_capture.py (chunked, shuffle + gzip).
[ -f "$DIR/c256.h5" ] || "$B" --n 256 --bins 512 --write-capture "$DIR/c256.h5"
[ -f "$DIR/s256.h5" ] || "$B" --n 256 --bins 512 --scan single --write-capture "$DIR/s256.h5"
[ -f "$DIR/e64.h5" ] || "$B" --n 64 --bins 512 --scan exhaustive --write-capture "$DIR/e64.h5"
[ -f "$DIR/c256_gzip.h5" ] || /usr/bin/python3 - "$DIR/c256.h5" "$DIR/c256_gzip.h5" <<'PY'
import sys, h5py
with h5py.File(sys.argv[1], "r") as s, h5py.File(sys.argv[2], "w") as d:
    for k in s:
        if k != "H":
            s.copy(k, d)
    d.create_dataset("H", data=s["H"][()], chunks=(64, 64, 64), shuffle=True, compression="gzip", compression_opts=1)
PY
[ -f "$DIR/chunked512.h5" ] || /usr/bin/python3 benchmarks/chunked_capture.py "$DIR/chunked512.h5"
echo "method,nx,ny,nt,seconds,peak_rss_bytes,capture_bytes,fft_floor_seconds,fft_floor,peak_error_vox,voxels,fft_planning_seconds" > "$OUT"
row() {  # bench_recon arguments; a refusal is a row with its message
  if r=$("$B" "$@" 2>/tmp/bench_stream_err.txt); then echo "$r" | tee -a "$OUT"
  else echo "$*,refused,$(tr ',\n' ';;' < /tmp/bench_stream_err.txt | tail -c 300)" | tee -a "$OUT"; fi
}
for m in rsd rsd-fresnel rsd-perspective rsd-photo; do
  row --method $m --n 256 --bins 512
  row --method $m --n 256 --bins 512 --capture "$DIR/c256.h5"
done
row --method rsd --n 256 --bins 512 --capture "$DIR/c256_gzip.h5"
for mm in 0.45 0.4 0.3; do row --method rsd --n 256 --bins 512 --capture "$DIR/c256.h5" --max-memory $mm; done
row --method fk --n 256 --bins 512
row --method rsd --n 256 --bins 512 --scan single
row --method rsd --n 256 --bins 512 --scan single --capture "$DIR/s256.h5"
row --method rsd --n 256 --bins 512 --scan single --capture "$DIR/s256.h5" --max-memory 0.2
row --method rsd --n 64 --bins 512 --scan exhaustive
row --method rsd --n 64 --bins 512 --scan exhaustive --capture "$DIR/e64.h5"
row --method rsd --n 512 --bins 2048 --capture "$DIR/chunked512.h5"
row --method rsd --n 512 --bins 2048 --capture "$DIR/chunked512.h5" --max-memory 1
row --method rsd --n 512 --bins 2048 --capture "$DIR/chunked512.h5" --max-memory 3
