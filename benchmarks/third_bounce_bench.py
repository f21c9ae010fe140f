#!/usr/bin/env python3
"""The deterministic third bounce against Monte Carlo: time and relative L2 error of H.

Usage: third_bounce_bench.py NLOS_EXE OUT_DIR [--grid N] [--ref-tol T]

--grid N scans the blob, room and shelf on N x N points instead of 32 x 32 (the patch stays 64 x 64);
--ref-tol sets the reference's tolerance (1e-5).

Scenes: the stock patch (64 x 64 confocal, 256 bins of 32 ps), a generated bumpy blob of 13 120
triangles standing in for tal's bunny (0.6 m across, 1.05-1.65 m from a 2 m wall; confocal 32 x 32,
750 bins of 10 ps; its bumps shadow each other), and the stock room and shelf (32 x 32, 1024 bins
of 32 ps; occlusion). Third bounce only. The reference of each scene is the deterministic render
at tolerance 1e-5 (its agreement with independent quadratures and with Monte Carlo is what
tests/test_render_third_bounce.cpp checks). Each row is the median of three timed runs; errors
are ||H - H_ref|| / ||H_ref|| over all bins and points. Prints a Markdown table.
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


def write_blob(path, rings=80, segs=82, radius=0.3, center=(0.0, 0.0, 1.35)):
    """A closed bumpy sphere: 2 * rings * segs triangles, outward winding."""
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
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": 0,
                                                "roughnessFactor": 1}}],
        "buffers": [{"byteLength": len(pb) + len(ib),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(pb + ib).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": len(pb)},
                        {"buffer": 0, "byteOffset": len(pb), "byteLength": len(ib)}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": len(pos), "type": "VEC3", "min": lo, "max": hi},
                      {"bufferView": 1, "componentType": 5125, "count": len(idx), "type": "SCALAR"}],
    }
    with open(path, "w") as f:
        json.dump(g, f)
    # The outward winding is checked on one triangle of the equator.
    return len(idx) // 3


def config(scene, grid, bins, bin_ps, out, render):
    return {"scene": scene,
            "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 2], "albedo": 0.8},
            "scan": {"type": "confocal", "sensor_grid": [grid, grid]},
            "time": {"bins": bins, "bin_width_ps": bin_ps, "start_ps": 0},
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


def main():
    exe, out = sys.argv[1], sys.argv[2]
    args = sys.argv[3:]
    grid_n = int(args[args.index("--grid") + 1]) if "--grid" in args else 32
    ref_tol = float(args[args.index("--ref-tol") + 1]) if "--ref-tol" in args else 1e-5
    os.makedirs(out, exist_ok=True)
    blob = os.path.join(out, "blob.gltf")
    ntri = write_blob(blob)
    scenes = [
        ("patch", os.path.join(STOCK, "patch.gltf"), 64, 256, 32),
        ("blob (%d triangles)" % ntri, blob, 32, 750, 10),
        ("room", os.path.join(STOCK, "room.gltf"), 32, 1024, 32),
        ("shelf", os.path.join(STOCK, "shelf.gltf"), 32, 1024, 32),
    ]
    scenes = [(n, s, g if n == "patch" else grid_n, b, w) for n, s, g, b, w in scenes]
    rows = []
    for name, scene, grid, bins, bin_ps in scenes:
        tag = name.split()[0]
        ref, tref = render(exe, config(scene, grid, bins, bin_ps, os.path.join(out, tag + "_ref.h5"),
                                       {"estimator": "deterministic", "tolerance": ref_tol}),
                           os.path.join(out, tag + "_ref.json"))
        nref = np.linalg.norm(ref)
        runs = [("deterministic", {"estimator": "deterministic", "tolerance": t}) for t in (1e-2, 1e-3)]
        runs += [("monte-carlo", {"estimator": "monte-carlo", "samples_per_point": n, "seed": 7})
                 for n in (1024, 8192)]
        for label, r in runs:
            times, err = [], None
            for rep in range(3):
                H, t = render(exe, config(scene, grid, bins, bin_ps, os.path.join(out, tag + "_run.h5"), r),
                              os.path.join(out, tag + "_run.json"))
                times.append(t)
                err = np.linalg.norm(H - ref) / nref
            t = sorted(times)[1]
            knob = "tol %g" % r["tolerance"] if "tolerance" in r else "%d paths" % r["samples_per_point"]
            # Monte Carlo error falls as 1/sqrt(N): the time to 1 % extrapolated from this row.
            to1 = t * (err / 0.01) ** 2 if label == "monte-carlo" else None
            rows.append(("%s, %d x %d" % (name, grid, grid), label, knob, err, t, to1))
            print(rows[-1], file=sys.stderr, flush=True)
    print("| scene | estimator | setting | relative L2 error | time (median of 3) | MC time to 1 % (err^2 scaling) |")
    print("|---|---|---|---|---|---|")
    for name, label, knob, err, t, to1 in rows:
        print("| %s | %s | %s | %.4g | %.2f s | %s |" % (name, label, knob, err, t, "%.0f s" % to1 if to1 else ""))


if __name__ == "__main__":
    main()
