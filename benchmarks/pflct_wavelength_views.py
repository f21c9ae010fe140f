#!/usr/bin/env python3
"""pf-lct's front views against its wavelength and the noise: what the regularisers table's
numbers look like (benchmarks/results/stability_regularisers.md).

The letter 4 at 32 x 32 on the 1 m wall, noiseless and through the sensor model at 1, 10, 100 and
1000 ms (20 photons a point per ms, ambient 0.01 and dark 0.001 counts per bin per ms, 60 ps
jitter: the photon-budget chart's captures), reconstructed by pf-lct at 3, 4 (the default), 6 and
12 wall spacings. Each view is titled with its SSIM and shape IoU against the ground truth
(`nlos analyze metrics`: front_projection.ssim and .shape_iou).

    PYTHONPATH=build/python python3 benchmarks/pflct_wavelength_views.py [--out benchmarks/results/pflct_wavelength_views.png]
"""
import argparse
import os
import sys
import tempfile

import chartlib as cl

HERE = os.path.dirname(os.path.abspath(__file__))
EXPOSURES = [None, 1, 10, 100, 1000]  # ms; None: noiseless
FACTORS = [3, 4, 6, 12]


def config(ms):
    """The stability charts' letter-4 capture at 32 x 32 (the stock bins and sampling), noiseless or
    through the photon-budget sensor at `ms`."""
    c = cl.with_changes(cl.stock_config("letter4"), scan={"sensor_grid": [32, 32]})
    return c if ms is None else cl.with_changes(c, sensor=cl.photon_budget_sensor(ms))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=os.path.join(HERE, "results", "pflct_wavelength_views.png"))
    a = ap.parse_args()
    import numpy as np
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import nlos

    spacing = 1.0 / 32
    fig, axes = plt.subplots(len(FACTORS), len(EXPOSURES), figsize=(2.3 * len(EXPOSURES), 2.5 * len(FACTORS)))
    with tempfile.TemporaryDirectory(prefix="nlos-pflct-") as work:
        for j, ms in enumerate(EXPOSURES):
            cap = nlos.render(config(ms), output=os.path.join(work, f"cap{j}.h5"))
            for i, f in enumerate(FACTORS):
                v = nlos.recon(cap, "pf-lct", wavelength=f * spacing)
                m = nlos.analyze.metrics(v, cap)["front_projection"]
                ax = axes[i, j]
                ax.imshow(np.asarray(v.data).max(axis=2).T, cmap="gray", origin="lower",
                          extent=[v.x[0], v.x[-1], v.y[0], v.y[-1]])
                ax.set_xticks([])
                ax.set_yticks([])
                head = ("noiseless" if ms is None else f"{ms} ms") + "\n" if i == 0 else ""
                ax.set_title(f"{head}SSIM {m['ssim']:.2f}, IoU {m['shape_iou']:.2f}", fontsize=8)
                if j == 0:
                    ax.set_ylabel(f"lambda {f}x" + (" (default)" if f == 4 else ""), fontsize=10)
                print(f"{'noiseless' if ms is None else f'{ms} ms':>9s} lambda {f:2d}x: SSIM {m['ssim']:.3f} "
                      f"IoU {m['shape_iou']:.3f}", flush=True)
    fig.suptitle("pf-lct front views, letter 4 at 32 x 32: wavelength (rows, wall spacings) against exposure",
                 fontsize=10)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    fig.savefig(a.out, dpi=80)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    sys.exit(main())
