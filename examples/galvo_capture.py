"""A real capture the project did not write, reconstructed in a few lines: the 64 x 64 galvo scan of
../shared/data/irregular/tuan (separate laser and detection spots, a paired scan; its README says
how the authors lay it out), read with nlos.load_arrays, prepared as the authors prepare it by
nlos.Capture.from_arrays, and reconstructed with rsd's defaults (off a regular planar grid rsd sums the
phasor field directly over the measured points: README, "Any geometry").

    PYTHONPATH=build/python python3 examples/galvo_capture.py [DATA_DIR [OUT_PREFIX]]

DATA_DIR defaults to ../shared/data beside the repository; without it the example says so and stops.
Writes OUT_PREFIX_{front,top,side,depth}.png (default galvo_rsd_*) and prints the depths it finds: the
letters "A" and "2" at about 1.3 and 1.55 m and a small figure at about 0.74 m. The front view is drawn
as seen from the wall, as the authors' own figure is.
"""
import os
import sys

import numpy as np

import nlos

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "..", "shared", "data")
out = sys.argv[2] if len(sys.argv) > 2 else "galvo_rsd"
tuan = os.path.join(data, "irregular", "tuan")
if not os.path.isdir(tuan):
    print(f"galvo_capture: skipping, no shared capture at {tuan} (pass the data folder as the first argument)")
    sys.exit(0)

a = {}
for f in ("data_tuan.mat", "peak1.mat", "peak2.mat", "laserpoints.mat", "detectpoints.mat"):
    a.update(nlos.load_arrays(os.path.join(tuan, f)))          # no scipy needed
cap = nlos.Capture.from_arrays(
    a["counts"], time_axis=1,                                   # (16384 histograms, 1024 bins of 32 ps)
    first_rows=4096, grid=(64, 64), serpentine=True,            # the scan: 64 rows, odd rows backwards
    sensor_points=a["detectpoints"], laser_points=a["laserpoints"],  # (64, 64, 3) each: paired
    shift_bins=[a["peak1"], a["peak2"]],                        # roll by round((peak1 + peak2) / 2): no device legs
    max_bins=512, skip_bins=40,                                 # the authors' window; bins 0-39 hold the wall's light
    delta_t=32e-12 * 299792458, bin_centred=True,               # bin k centred on k * dt (metres of path)
    orient_grid=True)                                           # grid axes along +x, +y: upright views
vol = nlos.recon(cap, "rsd")
vol.write_views(out)
views = vol.views()
front, depth = views["front"], views["depth"]
bright = front > 0.5 * front.max()
print(f"{cap}\n{vol}, {vol.info['run_time_s']:.1f} s -> {out}_front.png")
print("depths of the brightest structures (m):", np.unique(np.round(depth[bright], 1)).tolist())
