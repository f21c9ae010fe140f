#!/usr/bin/env python3
"""Items per second of nlos.Dataset: the first pass over a dataset and the passes after it.

Generates a dataset with `nlos dataset` (32 items, 32 x 32 confocal, 256 bins, ground truth at 32²;
about 1.3 MB a capture), waits until its files are over a second old (the HDF5 probe remembers only
settled files, core/hdf5_file.h), then times `epochs` passes of `for item in ds` in this process,
each item's H, depth, normals and albedo touched. Reports items/s per pass and the probes run.

    PYTHONPATH=build/python python3 python/bench/dataset_rate.py [--nlos build/nlos] [--dir DIR]
        [--items 32] [--epochs 3]
"""
import argparse
import json
import os
import subprocess
import tempfile
import time

import numpy as np

import nlos


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--nlos", default=os.path.join(os.path.dirname(__file__), "..", "..", "build", "nlos"))
    ap.add_argument("--dir", default=None, help="work folder (default: a temporary one)")
    ap.add_argument("--items", type=int, default=32)
    ap.add_argument("--epochs", type=int, default=3)
    a = ap.parse_args()
    work = a.dir or tempfile.mkdtemp(prefix="nlos_dataset_rate_")
    os.makedirs(work, exist_ok=True)
    cfg = {
        "name": "rate", "seed": 3, "items": a.items, "output_dir": "out",
        "families": [{"family": "patches", "count": [1, 2], "width": [0.2, 0.4], "height": [0.2, 0.4],
                      "depth": [0.5, 0.9]}],
        "capture": {
            "relay_wall": {"size": [1, 1]},
            "scan": {"type": "confocal", "sensor_grid": [32, 32]},
            "time": {"bins": 256, "bin_width_ps": 32, "start_ps": 0},
            "render": {"samples_per_point": 16, "ground_truth_resolution": 32},
        },
    }
    path = os.path.join(work, "rate.json")
    with open(path, "w") as f:
        json.dump(cfg, f)
    subprocess.run([a.nlos, "dataset", path, "-q"], check=True)
    time.sleep(1.2)
    ds = nlos.Dataset(os.path.join(work, "out"))
    for e in range(a.epochs):
        p0 = nlos._nlos.hdf5_probe_count() if hasattr(nlos._nlos, "hdf5_probe_count") else None
        t = time.perf_counter()
        s = 0.0
        for item in ds:
            s += float(item["H"][0, 0, 0]) + float(np.sum(item["depth"])) + float(item["albedo"].flat[0])
        dt = time.perf_counter() - t
        p1 = nlos._nlos.hdf5_probe_count() if p0 is not None else None
        probes = "" if p0 is None else f", {p1 - p0} probes"
        print(f"pass {e + 1}: {len(ds)} items in {dt:.2f} s = {len(ds) / dt:.1f} items/s{probes}")


if __name__ == "__main__":
    main()
