#!/usr/bin/env python3
"""Error against time of the two estimators of the third bounce: deterministic and Monte Carlo.

Usage: third_bounce_bench.py NLOS_EXE OUT_DIR [--scenes a,b,...] [--grid N] [--plot FILE.png]

Scenes (third bounce only, confocal, relay wall 2 m x 2 m at z = 0):
- patch: the stock patch, 64 x 64 points, 256 bins of 32 ps;
- blob: a generated closed bumpy sphere of 12 956 triangles standing in for tal's bunny (0.6 m
  across, 1.05-1.65 m from the wall; its bumps shadow each other), 32 x 32, 750 bins of 10 ps from
  2.0 m of path;
- glossy: the same blob, metallic 1, roughness 0.5 (GGX);
- room, shelf: the stock scenes (occlusion), 32 x 32, 1024 bins of 32 ps.

For each scene the reference is the deterministic render at tolerance 1e-3 (1e-4 for the patch).
It is checked against the two largest Monte Carlo renders by the bias-corrected error: for
independent a, b with mean m, |ref - m|^2 - |a - b|^2 / 4 estimates |ref - truth|^2 (its standard
deviation from the fourth moment of (a - b) / 2). Errors are ||H - ref|| / ||ref|| over every bin
and point. Monte Carlo's error falls as 1/sqrt(N) (benchmarks/README.md, "Monte Carlo at many
paths"), so its time to 1 % is t (err / 0.01)^2 from its largest run. One timed run a row (whole
process, --threads 2). Prints a Markdown table; --plot draws error against time.
"""
import base64
import json
import math
import os
import struct
import subprocess
import sys
import time

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
STOCK = os.path.join(HERE, "..", "scenes", "stock")
C_MM_PER_PS = 0.299792458


def write_blob(path, rings=80, segs=82, radius=0.3, center=(0.0, 0.0, 1.35), metallic=0.0, roughness=1.0):
    """A closed bumpy sphere: 2 * rings * segs - 2 * segs triangles, outward winding."""
    pos = []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segs):
            ph = 2 * math.pi * j / segs
            r = radius * (1 + 0.22 * math.sin(5 * th) * math.cos(4 * ph) + 0.08 * math.cos(9 * ph) * math.sin(th))
            pos.append((center[0] + r * math.sin(th) * math.cos(ph), center[1] + r * math.cos(th),
                        center[2] + r * math.sin(th) * math.sin(ph)))
    idx = []
    for i in range(rings):
        for j in range(segs):
            a, b = i * segs + j, i * segs + (j + 1) % segs
            c, d = a + segs, b + segs
            if i > 0:
                idx += [a, b, c]
            if i < rings - 1:
                idx += [b, d, c]
    pb = b"".join(struct.pack("<3f", *p) for p in pos)
    ib = b"".join(struct.pack("<I", k) for k in idx)
    lo = [min(p[k] for p in pos) for k in range(3)]
    hi = [max(p[k] for p in pos) for k in range(3)]
    g = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"name": "blob", "mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": metallic,
                                                "roughnessFactor": roughness}}],
        "buffers": [{"byteLength": len(pb) + len(ib),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(pb + ib).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pb)},
                        {"buffer": 0, "byteOffset": len(pb), "byteLength": len(ib)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
                      {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
    }
    with open(path, "w") as f:
        json.dump(g, f)
    return len(idx) // 3


def config(scene, grid, bins, bin_ps, start_ps, out, render):
    return {"scene": scene,
            "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 2], "albedo": 0.8},
            "scan": {"type": "confocal", "sensor_grid": [grid, grid]},
            "time": {"bins": bins, "bin_width_ps": bin_ps, "start_ps": start_ps},
            "render": dict(render, max_bounces=3), "output": out}


def render(exe, cfg, path, threads=2):
    with open(path, "w") as f:
        json.dump(cfg, f)
    t0 = time.time()
    subprocess.run([exe, "render", path, "--quiet", "--threads", str(threads)], check=True)
    wall = time.time() - t0
    with h5py.File(cfg["output"], "r") as f:
        H = np.asarray(f["H"], dtype=np.float64)
    return H, wall


def bias_corrected(ref, a, b):
    """sqrt of the bias-corrected |ref - truth|^2 / |m|^2 and its standard deviation (relative)."""
    m = 0.5 * (a + b)
    v = (a - b) ** 2 / 4
    e2 = float(np.sum((ref - m) ** 2 - v))
    sd = 2 * math.sqrt(float(np.sum(v * v)) / 3)
    n2 = float(np.sum(m * m))
    return e2 / n2, sd / n2


def scenes(out, grid):
    blob = os.path.join(out, "blob.gltf")
    ntri = write_blob(blob)
    glossy = os.path.join(out, "glossy.gltf")
    write_blob(glossy, metallic=1.0, roughness=0.5)
    start = 2000.0 / C_MM_PER_PS  # 2.0 m of path
    return {
        "patch": ("patch (stock), 64 x 64", os.path.join(STOCK, "patch.gltf"), 64, 256, 32, 0, 1e-4),
        "blob": ("blob (%d triangles), %d x %d" % (ntri, grid, grid), blob, grid, 750, 10, start, 1e-3),
        "glossy": ("glossy blob (GGX, roughness 0.5), %d x %d" % (grid, grid), glossy, grid, 750, 10, start, 1e-3),
        "room": ("room (stock), %d x %d" % (grid, grid), os.path.join(STOCK, "room.gltf"), grid, 1024, 32, 0, 1e-3),
        "shelf": ("shelf (stock), %d x %d" % (grid, grid), os.path.join(STOCK, "shelf.gltf"), grid, 1024, 32, 0, 1e-3),
    }


def main():
    exe, out = sys.argv[1], sys.argv[2]
    args = sys.argv[3:]
    opt = lambda k, d: args[args.index(k) + 1] if k in args else d
    grid = int(opt("--grid", 32))
    which = opt("--scenes", "patch,blob,glossy,room,shelf").split(",")
    plot = opt("--plot", None)
    os.makedirs(out, exist_ok=True)
    table = scenes(out, grid)
    rows, curves = [], {}
    for key in which:
        label, scene, g, bins, bin_ps, start, ref_tol = table[key]
        run = lambda r, tag: render(exe, config(scene, g, bins, bin_ps, start, os.path.join(out, key + tag + ".h5"), r),
                                    os.path.join(out, key + tag + ".json"))
        ref, tref = run({"estimator": "deterministic", "tolerance": ref_tol}, "_ref")
        nref = np.linalg.norm(ref)
        det = []
        for tol in (0.1, 0.03, 0.01, 1e-3):
            if tol <= ref_tol:
                continue
            H, t = run({"estimator": "deterministic", "tolerance": tol}, "_det")
            det.append((tol, np.linalg.norm(H - ref) / nref, t))
        mc = []
        for n in (1024, 8192, 65536):
            H, t = run({"estimator": "monte-carlo", "samples_per_point": n, "seed": 1}, "_mc")
            mc.append((n, np.linalg.norm(H - ref) / nref, t, H))
        H2, _ = run({"estimator": "monte-carlo", "samples_per_point": mc[-1][0], "seed": 2}, "_mc2")
        e2, sd = bias_corrected(ref, mc[-1][3], H2)
        n_last, err_last, t_last, _ = mc[-1]
        to1 = t_last * (err_last / 0.01) ** 2
        for tol, err, t in det:
            rows.append((label, "deterministic", "tolerance %g" % tol, err, t, ""))
        for n, err, t, _ in mc:
            rows.append((label, "monte-carlo", "%d paths" % n, err, t, ""))
        default = [d for d in det if d[0] == 0.01][0]
        rows.append((label, "**default vs MC to 1 %**", "ref: bias-corrected err^2 %.1e +- %.1e" % (e2, sd),
                     default[1], default[2], "MC to 1 %%: %.0f s (%.0fx)" % (to1, to1 / default[2])))
        curves[label] = ([(t, e) for _, e, t in det], [(t, e) for _, e, t, _ in mc])
        print(rows[-1], file=sys.stderr, flush=True)
    print("| scene | estimator | setting | relative L2 error | time | |")
    print("|---|---|---|---|---|---|")
    for label, est, knob, err, t, note in rows:
        print("| %s | %s | %s | %.3g | %.2f s | %s |" % (label, est, knob, err, t, note))
    if plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for k, (label, (d, m)) in enumerate(curves.items()):
            col = "C%d" % k
            ax.loglog([x for x, _ in d], [y for _, y in d], "o-", color=col, label=label.split(",")[0] + ", deterministic")
            ax.loglog([x for x, _ in m], [y for _, y in m], "s--", color=col, mfc="none",
                      label=label.split(",")[0] + ", Monte Carlo")
        ax.axhline(0.01, color="0.6", lw=0.8)
        ax.set_xlabel("time, s (whole process, 2 threads)")
        ax.set_ylabel("relative L2 error of H")
        ax.set_title("Third bounce: error against time")
        ax.legend(fontsize=7, ncol=2)
        fig.tight_layout()
        fig.savefig(plot, dpi=110)


if __name__ == "__main__":
    main()
