#!/usr/bin/env python3
"""Front (max over z) and top (max over y) views of several nlos volumes side by side, labelled,
drawn as the project draws views (core/image.h): the front as seen from the wall (x runs right to
left, y up), the top as seen from above with the wall along the bottom edge.
Usage: python3 -m reproduction.volume_figure out.png label=vol.h5 [label=vol.h5 ...]   (Debian's python3 + h5py + matplotlib)"""
import sys

import h5py
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out, items = sys.argv[1], [a.split("=", 1) for a in sys.argv[2:]]
fig, axes = plt.subplots(2, len(items), figsize=(2.6 * len(items), 5.4), squeeze=False)
for k, (label, path) in enumerate(items):
    with h5py.File(path, "r") as f:
        v = np.abs(f["volume"][()])
        x, y, z = f["x"][()], f["y"][()], f["z"][()]
    if v.ndim == 4:
        v = v.sum(axis=0)
    front = v.max(axis=2).T[:, ::-1]  # rows = y, columns = x from the largest
    top = v.max(axis=1).T[:, ::-1]    # rows = z
    axes[0, k].imshow(front / front.max(), origin="lower", cmap="hot", extent=[x[-1], x[0], y[0], y[-1]])
    axes[0, k].set_title(f"{label}: front, from the wall", fontsize=8)
    axes[1, k].imshow(top / top.max(), origin="lower", cmap="hot", aspect="auto", extent=[x[-1], x[0], z[0], z[-1]])
    axes[1, k].set_title(f"{label}: top", fontsize=8)
    axes[1, k].set_xlabel("x (m)")
axes[0, 0].set_ylabel("y (m)")
axes[1, 0].set_ylabel("z (m)")
fig.tight_layout()
fig.savefig(out, dpi=80)
