#!/usr/bin/env python3
"""The method table (the thesis's Tables 2.1-2.3 in kind): every stock scene rendered with its stock
config, reconstructed by every method, scored against the renderer's ground truth.
Writes benchmarks/results/method_table.csv and method_table.md.
Usage: benchmarks/method_table.py [build-dir] [out-dir]   (Debian's python3)"""
import csv
import json

import h5py
import yaml
import os
import re
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BUILD = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build")
OUT = sys.argv[2] if len(sys.argv) > 2 else os.path.join(ROOT, "out", "method_table")
NLOS = os.path.join(BUILD, "nlos")
SCENES = ["letter4", "44i", "NLOS", "S", "bars", "three_patches", "room", "shelf"]
METHODS = ["rsd", "rsd-fresnel", "rsd-photo", "lct", "fk", "pf-lct"]
SLOW = ["bp", "fbp"]          # O(voxels x wall points): only on the 32 x 32 scans
os.makedirs(OUT, exist_ok=True)


def planning_seconds(vol):
    """FFTW planner time of the recon run that wrote `vol` (its info's fft_planning_seconds)."""
    with h5py.File(vol, "r") as f:
        raw = f["info"][()]
    info = yaml.safe_load(raw.decode() if isinstance(raw, bytes) else str(raw)) or {}
    return float(info.get("fft_planning_seconds", 0.0))


def run(args):
    r = subprocess.run([NLOS, *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: {r.stderr.strip()}")
    return r.stdout + r.stderr


rows = []
for scene in SCENES:
    cap = os.path.join(OUT, f"{scene}.h5")
    log = run(["render", os.path.join(ROOT, "scenes", "stock", f"{scene}.json"), "-o", cap, "--quiet"])
    grid = re.search(r"H shape: (\d+) (\d+) (\d+)", run(["info", cap]))
    nt, nx = int(grid.group(1)), int(grid.group(2))
    methods = METHODS + (SLOW if nx <= 32 else [])
    for m in methods:
        vol = os.path.join(OUT, f"{scene}_{m}.h5")
        try:
            txt = run(["recon", cap, "--method", m, "-o", vol, "--quiet"])
        except RuntimeError as e:
            rows.append({"scene": scene, "method": m, "error": str(e)})
            continue
        t = re.search(r"\(method ([0-9.]+) (ms|s|min)\)", txt)
        secs = float(t.group(1)) * {"ms": 1e-3, "s": 1.0, "min": 60.0}[t.group(2)]
        secs -= planning_seconds(vol)  # a shape new to the machine measures its FFT plans once (core/fft.h)
        mem = re.search(r"peak memory ([0-9.]+) (MiB|GiB)", txt)
        mib = float(mem.group(1)) * (1024 if mem.group(2) == "GiB" else 1)
        run(["analyze", "metrics", "--volume", vol, "--ground-truth", cap, "--out", os.path.join(OUT, f"{scene}_{m}_metrics")])
        met = json.load(open(os.path.join(OUT, f"{scene}_{m}_metrics.json")))
        rows.append({"scene": scene, "method": m, "wall": f"{nx}x{nx}", "bins": nt, "seconds": round(secs, 3),
                     "peak_mib": round(mib, 1), "depth_rmse_cm": round(100 * met["depth"]["rmse_m"], 2),
                     "depth_mae_cm": round(100 * met["depth"]["mae_m"], 2),
                     "depth_coverage": round(met["depth"]["coverage"], 3),
                     "psnr_db": round(met["front_projection"]["psnr_db"], 2),
                     "ssim": round(met["front_projection"]["ssim"], 3),
                     "shape_iou": round(met["front_projection"]["shape_iou"], 3), "error": ""})
        print(rows[-1], flush=True)

keys = ["scene", "method", "wall", "bins", "seconds", "peak_mib", "depth_rmse_cm", "depth_mae_cm", "depth_coverage",
        "psnr_db", "ssim", "shape_iou", "error"]
with open(os.path.join(ROOT, "benchmarks", "results", "method_table.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys)
    w.writeheader()
    for r in rows:
        w.writerow({k: r.get(k, "") for k in keys})
with open(os.path.join(ROOT, "benchmarks", "results", "method_table.md"), "w") as f:
    f.write("| scene | method | wall | bins | time (s) | peak (MiB) | depth RMSE (cm) | depth MAD (cm) | coverage | PSNR (dB) | SSIM | shape IoU |\n")
    f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        if r.get("error"):
            f.write(f"| {r['scene']} | {r['method']} | failed: {r['error']} ||||||||||\n")
        else:
            f.write("| {scene} | {method} | {wall} | {bins} | {seconds} | {peak_mib} | {depth_rmse_cm} | {depth_mae_cm} | "
                    "{depth_coverage} | {psnr_db} | {ssim} | {shape_iou} |\n".format(**r))
