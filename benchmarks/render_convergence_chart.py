#!/usr/bin/python3
"""Renderer error against time as samples grow, per first-vertex estimator (render.first_vertex:
mis, area, direction) and per scan type (confocal, single laser, exhaustive), on the stock patch
scene (0.2 m patch 0.8 m from a 1 m wall, 32 ps bins). Error = ||H - H_ref|| / ||H_ref|| over
every bin and wall point, H_ref a render of the same scan with the mis estimator, another seed and
16x the largest sample count (its own noise is about a quarter of the smallest mis error drawn,
and it adds in quadrature, so the curves flatten by at most ~3 % there). Time = the renderer's own
tracing time; every point is the median over repeats with independent seeds.
Writes benchmarks/results/render_convergence.{csv,md,png}.
Usage: benchmarks/render_convergence_chart.py [--quick | --full] [--build DIR]"""
import os
import statistics

import numpy as np

import chartlib as cl
from chartlib import plt

opt = cl.Options()
if opt.quick:
    SPPS, REPEATS, GRID, EXH = [64, 256, 1024], 1, 16, ([4, 4], [8, 8])
else:
    SPPS, REPEATS, GRID, EXH = [64, 256, 1024, 4096], 3, 32, ([4, 4], [16, 16])
ESTIMATORS = ["mis", "area", "direction"]
base = cl.stock_config("patch")
SCANS = {
    "confocal": {"type": "confocal", "sensor_grid": [GRID, GRID]},
    "single": {"type": "single", "sensor_grid": [GRID, GRID], "laser_points": [[0.0, 0.0, 0.0]]},
    "exhaustive": {"type": "exhaustive", "sensor_grid": EXH[1], "laser_grid": EXH[0]},
}


def cfg_for(scan, fv, spp):
    c = cl.with_changes(base, render={"samples_per_point": spp, "first_vertex": fv, "estimator": "monte-carlo"})
    c["scan"] = dict(SCANS[scan])
    return c


rows = []
for scan in SCANS:
    ref_path = os.path.join(opt.work, f"ref_{scan}.h5")
    ref_spp = 16 * SPPS[-1]
    ref_secs = cl.render(opt, cfg_for(scan, "mis", ref_spp), ref_path, seed=1000)
    ref = cl.load_h(ref_path).ravel()
    ref_norm = np.linalg.norm(ref)
    print(f"[{opt.elapsed():5.0f} s] reference {scan}: {ref_spp} spp in {ref_secs:.2f} s", flush=True)
    for fv in ESTIMATORS:
        for spp in SPPS:
            errs, secs = [], []
            for rep in range(REPEATS):
                p = os.path.join(opt.work, f"{scan}_{fv}_{spp}.h5")
                secs.append(cl.render(opt, cfg_for(scan, fv, spp), p, seed=1 + rep))
                errs.append(float(np.linalg.norm(cl.load_h(p).ravel() - ref) / ref_norm))
            rows.append({"scan": scan, "estimator": fv, "spp": spp, "seconds": statistics.median(secs),
                         "rel_error": statistics.median(errs), "repeats": REPEATS, "ref_spp": ref_spp})
            print(f"[{opt.elapsed():5.0f} s] {scan} {fv} {spp}: {rows[-1]['seconds']:.3f} s, "
                  f"error {rows[-1]['rel_error']:.4f}", flush=True)

cl.write_csv("render_convergence", rows, ["scan", "estimator", "spp", "repeats", "seconds", "rel_error", "ref_spp"])
for r in rows:
    r["scan, first vertex"] = f"{r['scan']}, {r['estimator']}"
cl.write_pivot("render_convergence", rows, "scan, first vertex", "spp",
               lambda r: f"{r['rel_error']:.3g} ({cl.fmt(r['seconds'])} s)",
               f"Stock patch scene, {opt.mode} mode, median of {REPEATS} seeds; reference: mis, 16x the largest count. "
               "Columns: paths per point; cells: relative L2 error (tracing time).")

fig, axes = plt.subplots(1, 3, figsize=(14, 4.8), sharey=True)
colors = {"mis": "C0", "area": "C1", "direction": "C2"}
for ax, scan in zip(axes, SCANS):
    for fv in ESTIMATORS:
        pts = [r for r in rows if r["scan"] == scan and r["estimator"] == fv]
        ax.loglog([r["seconds"] for r in pts], [r["rel_error"] for r in pts], "o-", color=colors[fv], label=fv)
    mis = [r for r in rows if r["scan"] == scan and r["estimator"] == "mis"]
    t0, e0 = mis[0]["seconds"], mis[0]["rel_error"]
    ts = np.array([t0, mis[-1]["seconds"] * 2])
    ax.loglog(ts, e0 * (ts / t0) ** -0.5, "k:", lw=1, label="slope -1/2 (Monte Carlo)")
    sh = SCANS[scan]
    geom = f"{sh['sensor_grid'][0]}x{sh['sensor_grid'][1]} sensors" + (
        f", {sh['laser_grid'][0]}x{sh['laser_grid'][1]} lasers" if "laser_grid" in sh else "")
    ax.set_title(f"{scan} ({geom})")
    ax.set_xlabel("tracing time (s, log)")
    ax.grid(True, which="both", alpha=0.3)
axes[0].set_ylabel("relative L2 error vs reference (log)")
axes[0].legend(fontsize=8)
fig.suptitle(f"Renderer convergence per estimator and scan type (patch scene, {SPPS[0]}..{SPPS[-1]} paths per point)")
cl.footer(fig, opt)
fig.tight_layout(rect=(0, 0.02, 1, 0.95))
cl.save(fig, "render_convergence")
print(f"render_convergence: {len(rows)} rows in {opt.elapsed():.0f} s")
