#!/usr/bin/env python3
"""Call overhead of nlos.recon(): a 64 x 64 capture reconstructed from Python vs in the CLI's process.

For each method, `repeats` times, the CLI and a fresh Python process alternately, in alternating
order (CLI first on even runs, Python first on odd ones), so that drift of the machine and whatever
the previous process left behind (its freed memory, the page cache) hit both alike:
  CLI     `nlos recon cap.h5 --method M -o vol.h5 --quiet`, a fresh process; its time is the
          method's run time the CLI itself records in the volume (info.run_time_s): the
          reconstruction in the CLI's process, without process start, reading and writing;
  Python, fresh process   a new `python3` that imports nlos, reads the capture (untimed) and
          times its first nlos.recon(cap, M) (perf_counter): the same cold process as the CLI's
          (first-touch page faults, FFTW wisdom read from the file), plus everything the binding
          does - keyword parsing, the worker thread, the GIL hand-off, the CLI's prologue
          (threads, FFT policy) and info fields;
  Python, warm            nlos.recon(cap, M) again and again in this process (a notebook's case),
          after the fresh runs, so that this process's own threads and memory are idle while the
          fresh processes run;
  in-call overhead        per warm call, its wall time less the method's own run_time_s.
The overhead is median(Python fresh) / median(CLI) - 1, and the same of the minima (what the runs
cost when nothing else disturbed them, the better estimate on a shared machine). All use one FFTW
wisdom file, filled by a warm-up run of each method first, so nobody measures FFT plans during the
timed runs.

    PYTHONPATH=build/python python3 python/bench/call_overhead.py [--nlos build/nlos] [--repeats 7]
        [--methods rsd,lct,...] [--json out.json] [--null]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.abspath(os.path.join(HERE, "..", ".."))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--nlos", default=None, help="the nlos executable (default: beside the imported module)")
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--methods", default="rsd,rsd-fresnel,rsd-perspective,rsd-photo,bp,fbp,lct,fk,pf-lct",
                    help="comma-separated (rsd-transient, 12 s a run at 64 x 64, is left out by default)")
    ap.add_argument("--config", default=os.path.join(SOURCE, "scenes", "stock", "letter4.json"),
                    help="capture config to render (default: the stock letter 4, 64 x 64 confocal, 512 bins)")
    ap.add_argument("--json", help="also write the figures here")
    ap.add_argument("--null", action="store_true",
                    help="the null experiment: the CLI against itself in the fresh Python's place (the same "
                         "schedule), so the overheads and intervals show what the machine's noise alone gives")
    a = ap.parse_args()

    work = tempfile.mkdtemp(prefix="nlos-bench-")
    # One wisdom file for both sides, set before the module first plans an FFT.
    os.environ.setdefault("NLOS_FFTW_WISDOM", os.path.join(work, "fftw3f.wisdom"))
    import nlos
    exe = a.nlos or os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(nlos.__file__)))),
                                 "nlos")
    cap_path = os.path.join(work, "capture.h5")
    cap = nlos.render(a.config, output=cap_path)
    cap = nlos.read_capture(cap_path)  # as the CLI reads it
    methods = [m for m in a.methods.split(",") if m]
    vol_path = os.path.join(work, "vol.h5")

    def cli(m):
        subprocess.run([exe, "recon", cap_path, "--method", m, "-o", vol_path, "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        return run_time(vol_path)

    def py(m):
        t0 = time.perf_counter()
        v = nlos.recon(cap, m)
        return time.perf_counter() - t0, v.info["run_time_s"]

    fresh_code = ("import json, sys, time, nlos\n"
                  "cap = nlos.read_capture(sys.argv[1])\n"
                  "t0 = time.perf_counter()\n"
                  "v = nlos.recon(cap, sys.argv[2])\n"
                  "print(json.dumps([time.perf_counter() - t0, v.info['run_time_s']]))\n")

    def py_fresh(m):
        if a.null:
            t = cli(m)
            return [t, t]
        out = subprocess.run([sys.executable, "-c", fresh_code, cap_path, m], check=True, capture_output=True,
                             text=True, env=os.environ).stdout
        return json.loads(out)  # [wall time of the call, the method's own run_time_s]

    rows = []
    print(f"capture {cap.shape}, {a.repeats} runs each, machine: {os.cpu_count()} cores, {platform()}")
    print(f"load average at start: {load()}")
    print("seconds (median / minimum of the runs); overheads relative to the CLI's time of the method, "
          "[95 % bootstrap interval of the median's]")
    print(f"{'method':16s} {'CLI':>15s} {'Py fresh':>15s} {'overhead':>15s} {'95 % interval':>16s} {'(method)':>8s} "
          f"{'Py warm':>8s} "
          f"{'in-call':>16s}")
    for m in methods:
        cli(m)  # warm-up: FFT plans into the wisdom file, page cache
        py(m)
        c, f, fr, p, inner, runs = [], [], [], [], [], []
        for i in range(a.repeats):
            if i % 2 == 0:
                c.append(cli(m))
            wall, run = py_fresh(m)
            f.append(wall)
            fr.append(run)
            if i % 2 == 1:
                c.append(cli(m))
        for _ in range(a.repeats):
            wall, run = py(m)
            p.append(wall)
            runs.append(run)
            inner.append(wall - run)
        med = statistics.median
        mc, mf, mp = med(c), med(f), med(p)
        row = dict(method=m, cli_method_s=mc, python_fresh_s=mf, python_warm_s=mp, cli_min_s=min(c),
                   python_fresh_min_s=min(f), overhead_fresh=mf / mc - 1, overhead_fresh_min=min(f) / min(c) - 1,
                   overhead_warm=mp / mc - 1, python_in_call_overhead_ms=1e3 * med(inner),
                   python_in_call_overhead=med(inner) / med(runs),
                   python_fresh_method_s=med(fr), python_fresh_in_call_ms=1e3 * med([w - r for w, r in zip(f, fr)]),
                   cli_runs=c, python_fresh_runs=f, python_fresh_method_runs=fr, python_warm_runs=p,
                   python_warm_method_runs=runs)
        row["overhead_fresh_ci95"] = bootstrap_ci([(c, f)])
        rows.append(row)
        lo, hi = row["overhead_fresh_ci95"]
        print(f"{m:16s} {mc:7.4f}/{min(c):7.4f} {mf:7.4f}/{min(f):7.4f} {100 * row['overhead_fresh']:6.1f}%/"
              f"{100 * row['overhead_fresh_min']:6.1f}% [{100 * lo:+5.1f}, {100 * hi:+5.1f}]% "
              f"{row['python_fresh_method_s']:8.4f} {mp:8.4f} {row['python_in_call_overhead_ms']:6.2f} ms "
              f"{100 * row['python_in_call_overhead']:5.2f}%")
    tc, tf, tcm, tfm = (sum(r[k] for r in rows) for k in ("cli_method_s", "python_fresh_s", "cli_min_s",
                                                          "python_fresh_min_s"))
    lo, hi = bootstrap_ci([(r["cli_runs"], r["python_fresh_runs"]) for r in rows])
    print(f"{'all':16s} {tc:7.4f}/{tcm:7.4f} {tf:7.4f}/{tfm:7.4f} {100 * (tf / tc - 1):6.1f}%/"
          f"{100 * (tfm / tcm - 1):6.1f}% [{100 * lo:+5.1f}, {100 * hi:+5.1f}]%")
    print(f"load average at end: {load()}")
    print("CLI: the method's own time in `nlos recon` (info.run_time_s); Py fresh: nlos.recon() in a new process, "
          "wall time of the call, and (method) the method's own time in it; Py warm: the same call repeated in one process; in-call: what a warm call adds "
          "to the method's own time (wall - info.run_time_s), in ms and relative to it")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(dict(capture_shape=list(cap.shape), repeats=a.repeats, rows=rows, machine=platform(),
                           cores=os.cpu_count()), f, indent=1)


def bootstrap_ci(pairs, draws=4000, seed=1):
    """95 % bootstrap interval of sum(median(python)) / sum(median(cli)) - 1 over the methods in
    `pairs` (each (cli_runs, python_runs)), each list resampled with replacement on its own."""
    import random
    rnd = random.Random(seed)
    med = statistics.median
    out = []
    for _ in range(draws):
        sc = sf = 0.0
        for c, f in pairs:
            sc += med(rnd.choices(c, k=len(c)))
            sf += med(rnd.choices(f, k=len(f)))
        out.append(sf / sc - 1)
    out.sort()
    return out[int(0.025 * draws)], out[int(0.975 * draws) - 1]


def run_time(vol_path):
    """The method's run time the CLI recorded in the volume, read with h5py when it is there, so that
    this process does no HDF5 probe of its own between the timed processes (core/hdf5_probe_process.cpp:
    under NLOS_H5PROBE=fork that probe is a fork of this process, with its warm-up's memory)."""
    try:
        import h5py
    except ImportError:
        import nlos
        return nlos.read_volume(vol_path).info["run_time_s"]
    with h5py.File(vol_path, "r") as f:
        info = f["info"][()]
    return json.loads(info.decode() if isinstance(info, bytes) else info)["run_time_s"]


def load():
    try:
        with open("/proc/loadavg") as f:
            return " ".join(f.read().split()[:3])
    except OSError:
        return "?"

def platform():
    import platform as p
    try:
        with open("/proc/cpuinfo") as f:
            model = next((l.split(":", 1)[1].strip() for l in f if l.startswith("model name")), "?")
    except OSError:
        model = "?"
    return f"{model}, {p.system()} {p.release()}, Python {p.python_version()}"


if __name__ == "__main__":
    sys.exit(main())
