#!/usr/bin/python3
"""Real captures the project did not write, reconstructed with every method's defaults (and a few
alternatives), scored against a known-good picture. Not a test: it needs ../shared/data (the
captures are not in the repository) and says so when it is absent.

  - irregular/tuan: the 64 x 64 paired galvo scan, converted with `nlos convert` flags only
    (docs/captures.md), against the authors' own reconstruction (authors_result.png, the front
    panel: x, y in [-1, 1] m seen from the wall). Also checks that nlos.Capture.from_arrays of the
    same arrays gives the CLI file's volume exactly.
  - irregular/figure4_random: 200 random laser spots, one detection spot; the depth of the "4"
    (the authors reconstruct z in [0.7, 1.0] m).

The score is the normalised cross-correlation (zero-mean) of the front views (maximum over z),
ours resampled onto the authors' pixels, maximised over integer shifts (registration-free: the
authors' frame sits about 0.35 m from ours in x; shifts are searched with zero padding, so a shift
cannot wrap the image around).

    PYTHONPATH=build/python /usr/bin/python3 benchmarks/real_captures.py [--build=build] [OUT_DIR]

Writes OUT_DIR (default out/real)/real_captures.md and .csv; prints the table.
"""
import csv
import os
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
opts = dict(a[2:].split("=", 1) for a in sys.argv[1:] if a.startswith("--"))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
BUILD = opts.get("build", os.path.join(ROOT, "build"))
NLOS = os.path.join(BUILD, "nlos")
OUT = args[0] if args else os.path.join(ROOT, "out", "real")
DATA = os.path.join(ROOT, "..", "shared", "data")
sys.path.insert(0, os.path.join(BUILD, "python"))
import nlos  # noqa: E402
import h5py  # noqa: E402
import matplotlib.image  # noqa: E402

TUAN = os.path.join(DATA, "irregular", "tuan")
FIG4 = os.path.join(DATA, "irregular", "figure4_random")
if not os.path.isdir(TUAN):
    sys.exit(f"real_captures: no shared captures at {DATA}; nothing to do")
os.makedirs(OUT, exist_ok=True)


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r


def authors_front():
    a = matplotlib.image.imread(os.path.join(TUAN, "authors_result.png"))
    return a[56:398, 188:530, :3].mean(axis=-1)  # the front panel, 342 x 342 px


def front_on_authors_grid(path, n=342):
    """Our front view as the authors draw it: x, y in [-1, 1] m seen from the wall (column 0 at
    x = +1, row 0 at y = +1), nearest sample, zero outside our volume."""
    with h5py.File(path, "r") as f:
        v, x, y = np.abs(f["volume"][()]), f["x"][()], f["y"][()]
    front = v.max(axis=2)
    c = (np.arange(n) + 0.5) / n * 2 - 1
    X, Y = -c[None, :].repeat(n, 0), -c[:, None].repeat(n, 1)
    ix = np.clip(np.searchsorted(x, X) - 1, 0, len(x) - 2)
    iy = np.clip(np.searchsorted(y, Y) - 1, 0, len(y) - 2)
    inside = (X >= x[0]) & (X <= x[-1]) & (Y >= y[0]) & (Y <= y[-1])
    return np.where(inside, front[ix, iy], 0.0)


def ncc_shift_max(a, b):
    a = a - a.mean()
    b = b - b.mean()
    shape = (2 * a.shape[0], 2 * a.shape[1])
    c = np.fft.irfft2(np.fft.rfft2(a, shape) * np.conj(np.fft.rfft2(b, shape)), shape)
    return float(c.max() / np.sqrt((a * a).sum() * (b * b).sum()))


rows = []
# --- tuan ------------------------------------------------------------------------------------
cap_file = os.path.join(OUT, "tuan.h5")
t0 = time.time()
run([NLOS, "convert", os.path.join(TUAN, "data_tuan.mat"), "--H", "counts", "--time-axis", "1",
     "--first-rows", "4096", "--grid", "64x64", "--serpentine",
     "--sensor-points", os.path.join(TUAN, "detectpoints.mat") + ":detectpoints",
     "--laser-points", os.path.join(TUAN, "laserpoints.mat") + ":laserpoints",
     "--shift-bins", os.path.join(TUAN, "peak1.mat") + ":peak1",
     "--shift-bins", os.path.join(TUAN, "peak2.mat") + ":peak2",
     "--max-bins", "512", "--skip-bins", "40", "--bin-width-ps", "32", "--bin-centred", "--orient-grid",
     "-o", cap_file])
print(f"tuan converted in {time.time() - t0:.1f} s")
ref = authors_front()
volume = ["--x-min", "-1", "--x-max", "1", "--y-min", "-1", "--y-max", "1", "--z-min", "0.3", "--z-max", "2"]
settings = {
    "rsd": [[], ["--wavelength", "0.12"]],
    "fbp": [[], ["--compensate-falloff", "false"], ["--filter", "log", "--compensate-falloff", "false"]],
    "bp": [[], ["--compensate-falloff", "false"]],
    "lct": [["--midpoint"], ["--midpoint", "--compensate-falloff", "false"]],
    "fk": [["--midpoint"], ["--midpoint", "--compensate-falloff", "false"]],
    "pf-lct": [["--midpoint"], ["--midpoint", "--compensate-falloff", "false"]],
}
for method, alts in settings.items():
    for k, extra in enumerate(alts):
        vol = os.path.join(OUT, f"tuan_{method}_{k}.h5")
        t0 = time.time()
        run([NLOS, "recon", cap_file, "--method", method, *extra, *volume, "-o", vol, "--quiet"])
        score = ncc_shift_max(ref, front_on_authors_grid(vol))
        label = "defaults" if k == 0 else " ".join(extra)
        if method in ("lct", "fk", "pf-lct") and k == 0:
            label = "--midpoint (needed: paired scan)"
        rows.append({"capture": "tuan", "method": method, "setting": label, "ncc": round(score, 3),
                     "seconds": round(time.time() - t0, 1)})
        print(rows[-1], flush=True)

# from_arrays of the same arrays: exactly the CLI file's volume
a = {}
for f in ("data_tuan.mat", "peak1.mat", "peak2.mat", "laserpoints.mat", "detectpoints.mat"):
    a.update(nlos.load_arrays(os.path.join(TUAN, f)))
cap = nlos.Capture.from_arrays(a["counts"], time_axis=1, first_rows=4096, grid=(64, 64), serpentine=True,
                               sensor_points=a["detectpoints"], laser_points=a["laserpoints"],
                               shift_bins=[a["peak1"], a["peak2"]], max_bins=512, skip_bins=40,
                               delta_t=32e-12 * 299792458, bin_centred=True, orient_grid=True)
py_vol = nlos.recon(cap, "rsd", x_min=-1, x_max=1, y_min=-1, y_max=1, z_min=0.3, z_max=2)
with h5py.File(os.path.join(OUT, "tuan_rsd_0.h5"), "r") as f:
    same = np.array_equal(np.asarray(py_vol.data), f["volume"][()])
print(f"from_arrays volume equals the CLI file's: {same}")

# --- figure4_random ----------------------------------------------------------------------------
if os.path.isdir(FIG4):
    f4 = os.path.join(OUT, "figure4.h5")
    run([NLOS, "convert", os.path.join(FIG4, "sub_Sig.mat"), "--H", "sub_Sig", "--time-axis", "1",
         "--laser-points", os.path.join(FIG4, "C_i.mat") + ":C_i", "--sensor-points",
         os.path.join(FIG4, "C_d.mat") + ":C_d", "--point-columns", "z,x,y", "--point-scale", "16ps,0.01,0.01",
         "--bin-width-ps", "16", "-o", f4])
    for method in ("rsd", "fbp"):
        vol = os.path.join(OUT, f"figure4_{method}.h5")
        run([NLOS, "recon", f4, "--method", method, "--z-min", "0.5", "--z-max", "1.3", "-o", vol, "--quiet",
             "--png", os.path.join(OUT, f"figure4_{method}")])
        with h5py.File(vol, "r") as f:
            v, z = np.abs(f["volume"][()]), f["z"][()]
        depth = float(z[np.unravel_index(v.argmax(), v.shape)[2]])
        rows.append({"capture": "figure4_random", "method": method, "setting": "defaults (z 0.5-1.3 m)",
                     "ncc": "", "seconds": "", "peak_depth_m": round(depth, 3)})
        print(rows[-1], flush=True)

with open(os.path.join(OUT, "real_captures.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=["capture", "method", "setting", "ncc", "seconds", "peak_depth_m"])
    w.writeheader()
    for r in rows:
        w.writerow(r)
with open(os.path.join(OUT, "real_captures.md"), "w") as f:
    f.write("| capture | method | setting | NCC vs the authors' picture | seconds |\n|---|---|---|---|---|\n")
    for r in rows:
        f.write(f"| {r['capture']} | {r['method']} | {r['setting']} | {r.get('ncc', '')}"
                f"{' (peak depth %s m)' % r['peak_depth_m'] if 'peak_depth_m' in r else ''} | {r['seconds']} |\n")
    f.write(f"\nnlos.Capture.from_arrays volume equals the CLI file's (rsd): {same}\n")
print(open(os.path.join(OUT, "real_captures.md")).read())
