#!/usr/bin/env python3
"""Dataset throughput of the default estimator against Monte Carlo at the same error.

Usage: third_bounce_dataset.py NLOS_EXE OUT_DIR [--items N] [--paths N]

A `models` dataset (docs/dataset.md) of three generated bumpy meshes of 12-13k triangles (the size
of tal's bunny), 0.5 m across at 0.9-1.3 m, confocal 64 x 64, 512 bins of 32 ps, third bounce,
no sensor noise. It is made twice with the same seed, so the items hold the same scenes: with
the default estimator (auto: the deterministic third bounce) and with render.estimator
"monte-carlo" at --paths paths a point (4096). Each Monte Carlo item's relative L2 error is
measured against the default item of the same scene (whose own error, ~1e-4 on these meshes
(third_bounce_bench.py), is negligible beside it), and its time to 1 % is its render time x
(err / 0.01)^2 (Monte Carlo's error falls as 1/sqrt(N): benchmarks/README.md). Items per hour
= 3600 / the mean item time. Prints a Markdown table.
"""
import json
import os
import shutil
import subprocess
import sys
import time

import h5py
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from third_bounce_bench import write_blob  # noqa: E402


def dataset(exe, cfg_path, out_dir):
    if os.path.isdir(out_dir):
        shutil.rmtree(out_dir)
    t0 = time.time()
    subprocess.run([exe, "dataset", cfg_path, "-o", out_dir, "-q", "--threads", "2"], check=True)
    wall = time.time() - t0
    rows = [json.loads(l) for l in open(os.path.join(out_dir, "manifest.jsonl"))]
    return rows, wall


def main():
    exe, out = sys.argv[1], sys.argv[2]
    args = sys.argv[3:]
    items = int(args[args.index("--items") + 1]) if "--items" in args else 4
    paths = int(args[args.index("--paths") + 1]) if "--paths" in args else 4096
    os.makedirs(os.path.join(out, "models"), exist_ok=True)
    ntri = [write_blob(os.path.join(out, "models", "blob%d.gltf" % k), rings=r, segs=s)
            for k, (r, s) in enumerate([(80, 82), (76, 84), (84, 76)])]
    base = {
        "name": "third_bounce_models", "seed": 5, "items": items,
        "families": [{"family": "models", "folder": "models", "size": 0.5, "depth": [0.9, 1.3],
                      "yaw_deg": [-40, 40], "pitch_deg": [-20, 20], "albedo": [0.5, 0.9]}],
        "capture": {"relay_wall": {"size": [2, 2]}, "scan": {"type": "confocal", "sensor_grid": [64, 64]},
                    "time": {"bins": 512, "bin_width_ps": 32, "start_ps": 0},
                    "render": {"max_bounces": 3}},
    }
    mc = json.loads(json.dumps(base))
    mc["capture"]["render"].update({"estimator": "monte-carlo", "samples_per_point": paths})
    runs = {}
    for tag, cfg in (("auto", base), ("mc", mc)):
        p = os.path.join(out, tag + ".json")
        with open(p, "w") as f:
            json.dump(cfg, f)
        runs[tag] = dataset(exe, p, os.path.join(out, tag))
    auto_rows, auto_wall = runs["auto"]
    mc_rows, mc_wall = runs["mc"]
    t_auto = [r["timing"]["render_seconds"] for r in auto_rows]
    t_mc, err_mc = [], []
    for a, m in zip(auto_rows, mc_rows):
        assert a["item"] == m["item"] and a["objects"] == m["objects"]
        ha = np.asarray(h5py.File(os.path.join(out, "auto", a["files"]["capture"]))["H"], np.float64)
        hm = np.asarray(h5py.File(os.path.join(out, "mc", m["files"]["capture"]))["H"], np.float64)
        err_mc.append(np.linalg.norm(hm - ha) / np.linalg.norm(ha))
        t_mc.append(m["timing"]["render_seconds"])
    to1 = [t * (e / 0.01) ** 2 for t, e in zip(t_mc, err_mc)]
    print("meshes: %s triangles; %d items; whole runs %.1f s (auto), %.1f s (monte-carlo)" %
          (", ".join(map(str, ntri)), items, auto_wall, mc_wall))
    print()
    print("| estimator | render s / item (mean) | relative L2 error | items / hour at that error | "
          "items / hour at 1 % |")
    print("|---|---|---|---|---|")
    ta = float(np.mean(t_auto))
    print("| auto (default) | %.1f | ~1e-4 (third_bounce_bench) | %.0f | %.0f |" % (ta, 3600 / ta, 3600 / ta))
    tm = float(np.mean(t_mc))
    print("| monte-carlo, %d paths | %.1f | %.3f (%.3f-%.3f) | %.0f | %.1f |" %
          (paths, tm, np.mean(err_mc), min(err_mc), max(err_mc), 3600 / tm, 3600 / float(np.mean(to1))))
    print()
    print("At 1 %%: auto makes %.0fx the items per hour." % (float(np.mean(to1)) / ta))


if __name__ == "__main__":
    main()
