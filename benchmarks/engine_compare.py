#!/usr/bin/env python3
"""Two builds of nlos, the same captures: how far apart are their volumes? Used to compare the
spectral RSD engine with the sampled-kernel engine it replaced (and the light-cone bp / fbp with
direct integration): every stock scene rendered with its stock config (by the new build), LCT's
real "S U" capture when present, each method run by both builds, and per (scene, method) the
relative l2 difference of the volumes (each normalised to its maximum), the distance between their
brightest voxels (voxels), and both builds' depth RMSE and front-view SSIM from `nlos analyze
metrics` against the renderer's ground truth.
Writes <out>/engine_compare.csv and .md.
Usage: benchmarks/engine_compare.py OLD_BUILD NEW_BUILD [out-dir] [--methods m1,m2,...]
       (Debian's python3; OLD_BUILD e.g. a `git worktree` of the earlier commit, built)"""
import csv
import json
import os
import subprocess
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
opts = dict(a[2:].split("=", 1) for a in sys.argv[1:] if a.startswith("--") and "=" in a)
OLD, NEW = (os.path.join(a, "nlos") for a in args[:2])
OUT = args[2] if len(args) > 2 else os.path.join(ROOT, "out", "engine_compare")
METHODS = opts.get("methods", "rsd,rsd-fresnel,rsd-photo,rsd-perspective,bp,fbp").split(",")
SCENES = ["letter4", "44i", "NLOS", "S", "bars", "three_patches", "room", "shelf"]
SU = os.path.join(os.path.dirname(ROOT), "shared", "data", "data_s_u.mat")
os.makedirs(OUT, exist_ok=True)


def run(exe, argv):
    r = subprocess.run([exe, *argv], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{os.path.basename(exe)} {' '.join(argv)}: {r.stderr.strip()}")
    return r.stdout + r.stderr


def metrics(vol, cap, tag):
    out = os.path.join(OUT, tag)
    run(NEW, ["analyze", "metrics", "--volume", vol, "--ground-truth", cap, "--out", out])
    with open(out + ".json") as f:
        m = json.load(f)
    rmse = m["depth"]["rmse_m"]
    return (100 * rmse if isinstance(rmse, (int, float)) else float("nan")), m["front_projection"]["ssim"]


captures = []
for scene in SCENES:
    cap = os.path.join(OUT, f"{scene}.h5")
    if not os.path.exists(cap):
        run(NEW, ["render", os.path.join(ROOT, "scenes", "stock", f"{scene}.json"), "-o", cap, "--quiet"])
    captures.append((scene, cap, []))
if os.path.exists(SU):
    captures.append(("S U (real)", SU, ["--downsample-t", "4", "--max-bins", "512", "--skip-bins", "150"]))

rows = []
for scene, cap, extra in captures:
    nx = int(run(NEW, ["info", cap]).split("H shape:")[1].split()[1]) if scene != "S U (real)" else 64
    for m in METHODS:
        if m in ("bp", "fbp") and nx > 32 and scene != "S U (real)":
            continue  # direct integration (the old build's only bp) takes minutes at 64^2
        vols = {}
        try:
            for tag, exe in (("old", OLD), ("new", NEW)):
                v = os.path.join(OUT, f"{scene.split()[0]}_{m}_{tag}.h5")
                run(exe, ["recon", cap, "--method", m, "-o", v, "--quiet", *extra])
                vols[tag] = v
        except RuntimeError as e:
            rows.append({"scene": scene, "method": m, "note": str(e)[:200]})
            continue
        a = h5py.File(vols["old"], "r")["volume"][()].astype(np.float64)
        b = h5py.File(vols["new"], "r")["volume"][()].astype(np.float64)
        if a.shape != b.shape:
            rows.append({"scene": scene, "method": m, "note": f"shapes differ {a.shape} {b.shape}"})
            continue
        an, bn = a / a.max(), b / b.max()
        rel = float(np.linalg.norm(an - bn) / np.linalg.norm(an))
        pa = np.array(np.unravel_index(np.argmax(a), a.shape)[-3:])
        pb = np.array(np.unravel_index(np.argmax(b), b.shape)[-3:])
        row = {"scene": scene, "method": m, "rel_l2": rel, "peak_shift_vox": float(np.linalg.norm(pa - pb))}
        if scene != "S U (real)":
            row["depth_rmse_old_cm"], row["ssim_old"] = metrics(vols["old"], cap, f"{scene}_{m}_old_metrics")
            row["depth_rmse_new_cm"], row["ssim_new"] = metrics(vols["new"], cap, f"{scene}_{m}_new_metrics")
        rows.append(row)
        print(row, flush=True)

keys = ["scene", "method", "rel_l2", "peak_shift_vox", "depth_rmse_old_cm", "depth_rmse_new_cm", "ssim_old",
        "ssim_new", "note"]
with open(os.path.join(OUT, "engine_compare.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys)
    w.writeheader()
    for r in rows:
        w.writerow(r)


def fmt(v, p=3):
    return "" if v is None else (f"{v:.{p}f}" if isinstance(v, float) else str(v))


with open(os.path.join(OUT, "engine_compare.md"), "w") as f:
    f.write("| scene | method | rel. l2 (normalised) | peak shift (voxels) | depth RMSE old / new (cm) | SSIM old / new | note |\n")
    f.write("|---|---|---|---|---|---|---|\n")
    for r in rows:
        f.write(f"| {r['scene']} | {r['method']} | {fmt(r.get('rel_l2'))} | {fmt(r.get('peak_shift_vox'), 1)} | "
                f"{fmt(r.get('depth_rmse_old_cm'), 2)} / {fmt(r.get('depth_rmse_new_cm'), 2)} | "
                f"{fmt(r.get('ssim_old'))} / {fmt(r.get('ssim_new'))} | {r.get('note', '')} |\n")
print("wrote", os.path.join(OUT, "engine_compare.md"))
