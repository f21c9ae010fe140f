#!/usr/bin/env bash
# Runs the renderer and reconstruction benchmarks on an otherwise idle machine and writes
# benchmarks/results/{render.csv,render.txt,recon.csv}. Usage: benchmarks/run_all.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
mkdir -p benchmarks/results
"$BUILD/benchmarks/bench_render" --csv benchmarks/results/render.csv --max-spp 16384 | tee benchmarks/results/render.txt
benchmarks/run_recon.sh "$BUILD"
