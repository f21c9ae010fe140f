#!/usr/bin/env python3
"""E(psi)/E(0) of rotated-patch reconstructions beside the Fourier cone's prediction, from the
JSON files `nlos analyze visibility --volumes ...` writes.
Usage: python3 -m reproduction.visibility_figure out.png label=visibility.json [label=visibility.json ...]"""
import json
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out, items = sys.argv[1], [a.split("=", 1) for a in sys.argv[2:]]
fig, ax = plt.subplots(figsize=(5.5, 3.6))
pred_done = False
for label, path in items:
    d = json.load(open(path))
    psi = np.array(d["psi_deg"])
    if not pred_done:
        p = np.array(d["predicted"]["fraction"])
        ax.plot(psi, p / p[0], "k--", label=f"cone prediction (half-angle {d['cone_half_angle_x_deg']:.1f} deg)")
        pred_done = True
    e = np.array(d["volumes"]["energy"])
    ax.plot(psi, e / e[0], "o-", label=f"rendered + {label}")
ax.axhline(0.5, color="0.7", lw=0.8)
ax.set_xlabel("patch rotation psi (deg)")
ax.set_ylabel("E(psi) / E(0)")
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(out, dpi=90)
