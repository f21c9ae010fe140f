#!/usr/bin/env bash
# Regenerates every chart of benchmarks/README.md (speed against accuracy, renderer convergence,
# stability sweeps, scaling, parsimony, real-like captures, pf-lct's views against its wavelength) into
# benchmarks/results/ and refreshes the README's generated tables. --quick: small sizes, a smoke
# test of a few minutes; --full: the published charts (results/; quick mode writes
# results/quick/). Writes charts_timing.md there with each script's wall time.
# Usage: benchmarks/run_charts.sh [--quick | --full] [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
MODE=${1:---quick}
case "$MODE" in --quick|--full) ;; *) echo "usage: $0 [--quick | --full] [build-dir]" >&2; exit 2 ;; esac
BUILD=$(realpath "${2:-build}")
PY=/usr/bin/python3
[ -x "$BUILD/nlos" ] && [ -x "$BUILD/benchmarks/bench_sweep" ] && [ -x "$BUILD/benchmarks/bench_recon" ] || {
  echo "error: build nlos, bench_sweep and bench_recon in $BUILD first" >&2; exit 1; }
# quick results go to results/quick/ so a smoke test never overwrites the published charts
if [ "$MODE" = --quick ]; then RES=benchmarks/results/quick; else RES=benchmarks/results; fi
mkdir -p "$RES"
TIMING=$RES/charts_timing.md
{
  echo "Mode \`$MODE\`, $(nproc) cores, $(date -u '+%Y-%m-%d %H:%M UTC'), load average at start: $(cut -d' ' -f1-3 /proc/loadavg)."
  echo
  echo "| script | wall time (s) |"
  echo "|---|---|"
} > "$TIMING.tmp"
total=0
failed=0
for s in pareto_chart render_convergence_chart stability_chart scaling_chart parsimony_chart reallike_chart; do
  t0=$(date +%s)
  echo "== $s $MODE"
  status=""
  $PY "benchmarks/$s.py" "$MODE" --build "$BUILD" || { status=" (failed)"; failed=1; }
  dt=$(( $(date +%s) - t0 ))
  total=$(( total + dt ))
  echo "| $s.py$status | $dt |" >> "$TIMING.tmp"
done
# pf-lct's views against wavelength and noise (Python module; skipped in a build without it)
if [ -f "$BUILD/python/nlos/__init__.py" ]; then
  t0=$(date +%s)
  echo "== pflct_wavelength_views"
  status=""
  PYTHONPATH="$BUILD/python" $PY benchmarks/pflct_wavelength_views.py --out "$RES/pflct_wavelength_views.png" ||
    { status=" (failed)"; failed=1; }
  dt=$(( $(date +%s) - t0 ))
  total=$(( total + dt ))
  echo "| pflct_wavelength_views.py$status | $dt |" >> "$TIMING.tmp"
fi
echo "| total | $total |" >> "$TIMING.tmp"
mv "$TIMING.tmp" "$TIMING"
$PY benchmarks/update_readme.py
echo "run_charts: $total s"
exit $failed
