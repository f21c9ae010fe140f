#!/usr/bin/env python3
"""Start-up cost of the front ends, and which shared libraries each kind of run loads.

  /usr/bin/python3 benchmarks/startup.py [--build build] [--runs 7]

Prints the median (and range) of --runs wall times of `nlos --version` and of
`python3 -c "import nlos"` (Debian's python3, PYTHONPATH=<build>/python), the number of shared
libraries `ldd` lists for the executable and the extension, and for a scene -> render -> recon run,
the same recon writing --png/--exr images, and `python3 -c "import nlos; nlos.recon(...)"`, whether
OpenImageIO or MPI was loaded (the loader's own record, LD_DEBUG=files). Writes nothing outside a
temporary folder. The figures in benchmarks/README.md ("Start-up") are this script's output.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
ap.add_argument("--build", default=os.path.join(ROOT, "build"))
ap.add_argument("--runs", type=int, default=7)
ap.add_argument("--python", default="/usr/bin/python3")
args = ap.parse_args()
BUILD = os.path.abspath(args.build)
NLOS = os.path.join(BUILD, "nlos")
ENV = dict(os.environ, PYTHONPATH=os.path.join(BUILD, "python"), NLOS_FFT_PLANNER="estimate")


def timed(cmds):
    """Wall times of each command, --runs rounds of all of them in turn (so that a change in the
    machine's load falls on every command alike): per command (median, min, max) in seconds."""
    ts = [[] for _ in cmds]
    for _ in range(args.runs):
        for k, cmd in enumerate(cmds):
            t = time.perf_counter()
            subprocess.run(cmd, env=ENV, check=True, stdout=subprocess.DEVNULL)
            ts[k].append(time.perf_counter() - t)
    return [(statistics.median(t), min(t), max(t)) for t in ts]


def loaded(cmd, cwd):
    """The shared objects the dynamic loader opened for cmd (LD_DEBUG=files), by file name."""
    env = dict(ENV, LD_DEBUG="files")
    p = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"startup.py: {' '.join(cmd)} failed ({p.returncode})")
    names = set()
    for line in p.stderr.splitlines():
        if "file=" in line:
            names.add(os.path.basename(line.split("file=")[1].split()[0].rstrip(";")))
    return names


def heavy(names):
    return {"OpenImageIO": any("OpenImageIO" in n for n in names), "MPI": any("libmpi" in n for n in names)}


def ldd_count(path):
    return len([l for l in subprocess.run(["ldd", path], capture_output=True, text=True).stdout.splitlines() if l.strip()])


ext = [os.path.join(BUILD, "python", "nlos", f) for f in os.listdir(os.path.join(BUILD, "python", "nlos"))
       if f.startswith("_nlos") and f.endswith(".so")][0]
(v, vlo, vhi), (i, ilo, ihi), (n, nlo, nhi) = timed(
    [[NLOS, "--version"], [args.python, "-c", "import nlos"], [args.python, "-c", "import numpy"]])
print(f"nlos --version: median {v * 1e3:.1f} ms of {args.runs} (range {vlo * 1e3:.1f}-{vhi * 1e3:.1f})")
print(f"{args.python} -c 'import nlos': median {i:.3f} s of {args.runs} (range {ilo:.3f}-{ihi:.3f})")
print(f"{args.python} -c 'import numpy': median {n:.3f} s of {args.runs} (range {nlo:.3f}-{nhi:.3f})")
print(f"load average at the end: {os.getloadavg()[0]:.1f}")
print(f"ldd nlos: {ldd_count(NLOS)} libraries; ldd {os.path.basename(ext)}: {ldd_count(ext)}")

with tempfile.TemporaryDirectory() as d:
    subprocess.run([NLOS, "scene", "patch", "--width", "0.3", "--height", "0.3", "--center", "0,0,0.6", "-o",
                    "patch.gltf"], cwd=d, env=ENV, check=True)
    with open(os.path.join(d, "capture.json"), "w") as f:
        f.write('{"scene": "patch.gltf", "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0],'
                ' "size": [1, 1], "albedo": 0.8}, "scan": {"type": "confocal", "sensor_grid": [16, 16]},'
                ' "time": {"bins": 128, "bin_width_ps": 32}, "render": {"samples_per_point": 64, "seed": 1},'
                ' "output": "capture.h5"}')
    runs = [
        ("nlos --version", [NLOS, "--version"]),
        ("nlos render", [NLOS, "render", "capture.json", "--quiet"]),
        ("nlos recon (volume only)", [NLOS, "recon", "capture.h5", "--method", "lct", "-o", "v.h5", "--quiet"]),
        ("nlos info", [NLOS, "info", "capture.h5"]),
        ("nlos recon --png --exr", [NLOS, "recon", "capture.h5", "--method", "lct", "-o", "v2.h5", "--png", "img",
                                    "--exr", "img", "--quiet"]),
        ("nlos dataset (serial)", [NLOS, "dataset", os.path.join(ROOT, "examples", "dataset_small.json"), "-o", "ds",
                                   "--limit", "1", "--quiet"]),
        ("python: import nlos; nlos.recon", [args.python, "-c", "import nlos; nlos.recon('capture.h5', 'lct', quiet=True)"]),
    ]
    for label, cmd in runs:
        names = loaded(cmd, d)
        h = heavy(names)
        print(f"{label}: {len(names)} shared objects opened; OpenImageIO {'loaded' if h['OpenImageIO'] else 'not loaded'}, "
              f"MPI {'loaded' if h['MPI'] else 'not loaded'}")
