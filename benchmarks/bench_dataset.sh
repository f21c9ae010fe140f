#!/usr/bin/env bash
# Dataset throughput on this machine, written to benchmarks/results/dataset.{csv,md,png}:
#  - small: scenes/stock/dataset_bench.json (48 items of letters, patches, compositions, shelves
#    and rooms; 32 x 32 confocal, 1024 samples per point, third bounce, time window fitted per
#    item, photon noise and jitter), items per hour as 1 process x 2 threads, 1 x 1 thread,
#    1 MPI rank x 1 thread, 2 MPI ranks x 1 thread (items over ranks);
#  - large: scenes/stock/dataset_bench_large.json (2 exhaustive 16x16 lasers x 16x16 sensors
#    captures, 256 bins, 1024 samples per laser point) as 1 x 2 threads, 1 x 1 thread, and 2 MPI
#    ranks x 1 thread splitting each capture's scan points (--split-points).
# Every run's captures and scenes are checked byte-identical to the first run of its dataset.
# Run on an otherwise idle machine. Usage: benchmarks/bench_dataset.sh [build-dir] [small-items]
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${1:-build}
ITEMS=${2:-48}
NLOS="$BUILD/nlos"
OUT=$(mktemp -d /tmp/nlos_bench_dataset.XXXXXX)
trap 'rm -rf "$OUT"' EXIT
mkdir -p benchmarks/results
# Open MPI refuses to run as root without these; --oversubscribe lets 2 ranks share fewer slots.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=$(command -v mpirun || true)
HAVE_MPI=no
if [ -n "$MPIRUN" ] && "$NLOS" dataset --help | grep -q -- --split-points && [ "$(grep -s '^NLOS_MPI:BOOL=' "$BUILD/CMakeCache.txt" | cut -d= -f2)" != OFF ]; then
  HAVE_MPI=yes
fi
/usr/bin/python3 - scenes/stock/dataset_bench.json "$OUT/small.json" "$ITEMS" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); c["items"] = int(sys.argv[3]); json.dump(c, open(sys.argv[2], "w"))
PY
cp scenes/stock/dataset_bench_large.json "$OUT/large.json"
CSV=benchmarks/results/dataset.csv
echo "dataset,run,processes,threads_per_process,items,seconds,items_per_hour,identical" > "$CSV"
LOAD=$(cut -d' ' -f1 /proc/loadavg)
declare -A REF
run() {  # dataset name processes threads command...
  local ds=$1 name=$2 procs=$3 threads=$4; shift 4
  local dir="$OUT/$ds-$procs-$threads-$RANDOM"
  local items t0 t1 secs ident=reference iph
  items=$(/usr/bin/python3 -c "import json; print(json.load(open('$OUT/$ds.json'))['items'])")
  t0=$(date +%s.%N)
  "$@" "$OUT/$ds.json" -o "$dir" --threads "$threads" -q
  t1=$(date +%s.%N)
  secs=$(/usr/bin/python3 -c "print(f'{$t1 - $t0:.2f}')")
  if [ -n "${REF[$ds]:-}" ]; then
    ident=yes
    for f in "${REF[$ds]}"/items/*.h5 "${REF[$ds]}"/items/*.gltf; do cmp -s "$f" "$dir/items/$(basename "$f")" || ident=NO; done
  else
    REF[$ds]=$dir
  fi
  iph=$(/usr/bin/python3 -c "print(f'{$items / $secs * 3600:.0f}')")
  echo "$ds,$name,$procs,$threads,$items,$secs,$iph,$ident" | tee -a "$CSV"
}
run small "1 process x 2 threads" 1 2 "$NLOS" dataset
run small "1 process x 1 thread" 1 1 "$NLOS" dataset
if [ $HAVE_MPI = yes ]; then
  run small "1 MPI rank x 1 thread" 1 1 "$MPIRUN" -np 1 "$NLOS" dataset --mpi
  run small "2 MPI ranks x 1 thread (items)" 2 1 "$MPIRUN" -np 2 --oversubscribe "$NLOS" dataset
fi
run large "1 process x 2 threads" 1 2 "$NLOS" dataset
run large "1 process x 1 thread" 1 1 "$NLOS" dataset
if [ $HAVE_MPI = yes ]; then
  run large "2 MPI ranks x 1 thread (scan points)" 2 1 "$MPIRUN" -np 2 --oversubscribe "$NLOS" dataset --split-points
fi
/usr/bin/python3 - "$CSV" "$LOAD" "$(nproc)" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
md = [f"Measured by `benchmarks/bench_dataset.sh` on {sys.argv[3]} cores (load average {sys.argv[2]} at the start).",
      "small: scenes/stock/dataset_bench.json (32x32 confocal items); large: scenes/stock/dataset_bench_large.json "
      "(exhaustive 16x16 x 16x16 captures).", "",
      "| dataset | run | processes x threads | items | wall time (s) | items / hour | speed-up vs 1 x 1 | captures identical |",
      "|---|---|---|---|---|---|---|---|"]
for r in rows:
    base = [float(x["seconds"]) for x in rows if x["dataset"] == r["dataset"] and x["processes"] == "1"
            and x["threads_per_process"] == "1" and "MPI" not in x["run"]]
    sp = f"{base[0] / float(r['seconds']):.2f}" if base else "-"
    md.append(f"| {r['dataset']} | {r['run']} | {r['processes']} x {r['threads_per_process']} | {r['items']} | "
              f"{r['seconds']} | {r['items_per_hour']} | {sp} | {r['identical']} |")
open("benchmarks/results/dataset.md", "w").write("\n".join(md) + "\n")
print("\n".join(md))
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.2))
    for ax, ds in zip(axes, ["small", "large"]):
        rr = [r for r in rows if r["dataset"] == ds][::-1]
        ax.barh([r["run"] for r in rr], [float(r["items_per_hour"]) for r in rr], color="#4477aa")
        ax.set_xlabel(f"items per hour ({ds})")
    fig.tight_layout()
    fig.savefig("benchmarks/results/dataset.png", dpi=120)
except ImportError:
    print("matplotlib missing: no dataset.png")
PY
