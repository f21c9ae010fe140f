"""Render the stock letter "4" and reconstruct it with phasor-field RSD, in about ten lines.

    PYTHONPATH=build/python python3 examples/render_and_reconstruct.py [out.png]
"""
import os, sys
import matplotlib; matplotlib.use("Agg")
import matplotlib.pyplot as plt
import nlos

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
cap = nlos.render(os.path.join(root, "scenes/stock/letter4.json"))      # 64 x 64 confocal, ~1 s
vol = nlos.recon(cap, "rsd")                                             # -> nlos.Volume
views = vol.views()
ext = [vol.x[0], vol.x[-1], vol.y[0], vol.y[-1]]
fig, ax = plt.subplots(1, 2, figsize=(9, 4))
ax[0].imshow(views["front"], cmap="inferno", extent=ext); ax[0].set_title("rsd: front view")
im = ax[1].imshow(views["depth"], cmap="viridis", extent=ext); ax[1].set_title("depth (m)")
fig.colorbar(im, ax=ax[1]); fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "letter4_rsd.png", dpi=100)
