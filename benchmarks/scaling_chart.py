#!/usr/bin/python3
"""Scaling: run time and peak memory against problem size N for every method (bench_recon: a
synthetic confocal capture of three points, wall N x N, N bins, one process per run so the peak
memory is the method's own; the wall grows with N at a fixed 4.8 mm spacing = half a 32 ps bin, so
the auto volume is N x N x ~N voxels for every method), on log axes with the expected slopes
(N^3 log N for the FFT methods and the light-cone bp, N^5 for direct integration) drawn through each method's largest
point; and the renderer's time against scene triangles (the stock scenes, one scan) and against
scan points (letter 4, 8^2..128^2 wall points, fixed paths per point). Medians over repeats.
Writes benchmarks/results/scaling.{csv,md,png} and scaling_render.{csv,md}.
Usage: benchmarks/scaling_chart.py [--quick | --full] [--build DIR]"""
import json
import math
import os
import statistics

import numpy as np

import chartlib as cl
from chartlib import plt

opt = cl.Options()
Q = opt.quick
if Q:
    NS, REPEATS, BUDGET = [16, 32, 64], 1, 60
    MAXN = {}
else:
    NS, REPEATS, BUDGET = [16, 32, 64, 128, 192], 3, 240
    MAXN = {}
SPACING = 0.0048  # m: half the 32 ps bin's path length, the confocal depth step
BENCH = os.path.join(opt.build, "benchmarks", "bench_recon")
KEYS = ["method", "n", "status", "seconds", "peak_mib", "voxels", "repeats", "error"]

rows = []
for label, _ in cl.METHODS:
    method = "fbp" if label.startswith("fbp") else label
    for n in NS:
        if n > MAXN.get(label, 10 ** 9):
            rows.append({"method": label, "n": n, "status": "skipped", "error": "not run at this size"})
            continue
        cmd = [BENCH, "--method", method, "--n", str(n), "--bins", str(n), "--wall-size", str(n * SPACING),
               "--threads", str(opt.threads)]
        if method == "fbp":
            cmd += ["--filter", label.split("-")[1]]
        secs, mems, status, err, vox = [], [], "ok", "", None
        for _ in range(REPEATS):
            if sum(secs) > 10:  # a slow size is timed once or twice, not three times
                break
            rc, txt = cl.run(cmd, timeout=BUDGET)
            if rc is None:
                status, err = "timeout", f"over the {BUDGET} s budget"
                break
            if rc != 0:
                status, err = "failed", (txt.strip().splitlines() or [f"exit {rc}"])[-1]
                break
            # the CSV row (stderr, after it, may hold notes such as a plan measurement's)
            f = [ln for ln in txt.strip().splitlines() if ln.count(",") >= 11][-1].split(",")
            secs.append(float(f[4]) - float(f[11]))  # less FFTW planning (one-time per shape, core/fft.h)
            mems.append(float(f[5]) / 2**20)
            vox = int(f[10])
        row = {"method": label, "n": n, "status": status, "error": err, "repeats": len(secs),
               "seconds": statistics.median(secs) if secs else (BUDGET if status == "timeout" else float("nan")),
               "peak_mib": statistics.median(mems) if mems else float("nan"), "voxels": vox}
        rows.append(row)
        print(f"[{opt.elapsed():5.0f} s] {label} N={n}: {status} {cl.fmt(row['seconds'])} s "
              f"{cl.fmt(row['peak_mib'])} MiB {vox} voxels {err}", flush=True)
        if status != "ok":  # larger sizes would fail too
            for m in NS[NS.index(n) + 1:]:
                rows.append({"method": label, "n": m, "status": "skipped", "error": f"{status} at N={n}"})
            break

cl.write_csv("scaling", rows, KEYS)
cl.write_pivot("scaling", rows, "method", "n", lambda r: f"{cl.fmt(r['seconds'])} s / {r['peak_mib']:.0f} MiB",
               "Columns: N; cells: method time / peak memory of the process. "
               f"Synthetic confocal capture, wall N x N at {SPACING * 1000} mm, N bins of 32 ps. {opt.mode} mode, "
               f"median of {REPEATS} run(s) a size (fewer once the runs took 10 s), one process a run.")

# Renderer: time against triangles (stock scenes) and against scan points (letter 4).
rrows = []
RSPP = 1024 if Q else 4096
scenes = ["patch", "letter4", "44i", "NLOS", "bars", "three_patches", "shelf", "room"]


def triangles(gltf):
    g = json.load(open(gltf))
    n = 0
    for mesh in g["meshes"]:
        for p in mesh["primitives"]:
            n += g["accessors"][p["indices"]]["count"] // 3 if "indices" in p else \
                g["accessors"][p["attributes"]["POSITION"]]["count"] // 3
    return n


for sc in scenes:
    cfg = cl.with_changes(cl.stock_config(sc), scan={"sensor_grid": [32, 32]}, time={"bins": 512, "bin_width_ps": 32},
                          render={"samples_per_point": RSPP})
    p = os.path.join(opt.work, f"tri_{sc}.h5")
    t = statistics.median([cl.render(opt, cfg, p, seed=1 + r) for r in range(REPEATS)])
    rrows.append({"test": "triangles", "scene": sc, "triangles": triangles(cfg["scene"]), "points": 1024,
                  "spp": RSPP, "seconds": t})
    print(f"[{opt.elapsed():5.0f} s] render {sc}: {rrows[-1]['triangles']} triangles {t:.3f} s", flush=True)
for n in ([8, 16, 32, 64] if Q else [8, 16, 32, 64, 128]):
    cfg = cl.with_changes(cl.stock_config("letter4"), scan={"sensor_grid": [n, n]}, render={"samples_per_point": RSPP})
    p = os.path.join(opt.work, f"pts_{n}.h5")
    t = statistics.median([cl.render(opt, cfg, p, seed=1 + r) for r in range(REPEATS)])
    rrows.append({"test": "scan_points", "scene": "letter4", "triangles": triangles(cfg["scene"]), "points": n * n,
                  "spp": RSPP, "seconds": t})
    print(f"[{opt.elapsed():5.0f} s] render letter4 {n}^2: {t:.3f} s", flush=True)
cl.write_csv("scaling_render", rrows, ["test", "scene", "triangles", "points", "spp", "seconds"])
cl.write_md("scaling_render", rrows, [("test", "test"), ("scene", "scene"), ("triangles", "triangles"),
                                      ("points", "scan points"), ("spp", "paths / point"), ("seconds", "tracing (s)")],
            f"Renderer tracing time, confocal, 512 bins of 32 ps, {RSPP} paths per point. {opt.mode} mode.")

fig, axes = plt.subplots(1, 4, figsize=(19, 4.8))
for ax, key, ylab in [(axes[0], "seconds", "method time (s)"), (axes[1], "peak_mib", "peak memory (MiB)")]:
    bad = []
    for label, _ in cl.METHODS:
        c, mk = cl.STYLE[label]
        pts = [r for r in rows if r["method"] == label and r["status"] == "ok"]
        bad += [(r["n"], f"{label} N={r['n']} {r['status']}") for r in rows
                if r["method"] == label and r["status"] not in ("ok", "skipped")]
        if not pts:
            continue
        ax.loglog([r["n"] for r in pts], [r[key] for r in pts], marker=mk, color=c, label=label)
        if key == "seconds" and len(pts) >= 2:
            n1, t1 = pts[-1]["n"], pts[-1]["seconds"]
            ns = np.array([pts[0]["n"], n1], dtype=float)
            if label in cl.SLOW:
                ax.loglog(ns, t1 * (ns / n1) ** 5, color=c, ls=":", lw=0.8)
            else:
                ax.loglog(ns, t1 * (ns / n1) ** 3 * np.log(ns) / math.log(n1), color=c, ls=":", lw=0.8)
    ax.set_xlabel("N (wall N x N, N bins, ~N^3 voxels)")
    ax.set_ylabel(ylab)
    ax.grid(True, which="both", alpha=0.3)
    cl.mark_failures(ax, [b[0] for b in bad], [b[1] for b in bad])
axes[0].plot([], [], "k:", lw=0.8, label="expected: N^3 log N (FFT; bp, fbp through the light cone)")
axes[0].legend(fontsize=6, ncol=2)
axes[0].set_title("reconstruction time")
axes[1].set_title("peak memory (whole process, includes the capture)")
tri = sorted([r for r in rrows if r["test"] == "triangles"], key=lambda r: r["triangles"])
axes[2].loglog([r["triangles"] for r in tri], [r["seconds"] for r in tri], "o")
for r in tri:
    axes[2].annotate(r["scene"], (r["triangles"], r["seconds"]), fontsize=7, xytext=(3, 3), textcoords="offset points")
axes[2].set_xlabel("hidden-scene triangles (stock scenes)")
axes[2].set_ylabel("tracing time (s)")
axes[2].set_title(f"render: 32^2 confocal, {RSPP} paths/point")
axes[2].grid(True, which="both", alpha=0.3)
sp = [r for r in rrows if r["test"] == "scan_points"]
x = np.array([r["points"] for r in sp], dtype=float)
axes[3].loglog(x, [r["seconds"] for r in sp], "o-", label="letter 4")
axes[3].loglog(x, sp[-1]["seconds"] * x / x[-1], "k:", lw=0.8, label="slope 1")
axes[3].set_xlabel("scan points")
axes[3].set_title(f"render: letter 4, {RSPP} paths/point")
axes[3].legend(fontsize=7)
axes[3].grid(True, which="both", alpha=0.3)
fig.suptitle("Scaling with problem size")
cl.footer(fig, opt, ("Skipped sizes: " + ", ".join(f"{m} above N={n}" for m, n in MAXN.items())) if MAXN else
          "Every method at every size")
fig.tight_layout(rect=(0, 0.03, 1, 0.94))
cl.save(fig, "scaling")
print(f"scaling: {opt.elapsed():.0f} s")
