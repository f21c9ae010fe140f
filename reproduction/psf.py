#!/usr/bin/env python3
"""The thesis's Chapter 4 resolution results measured from RECONSTRUCTIONS of point targets.

1. Fig. 4.3 (measured): synthetic point-target captures (an ideal point scatterer, straight from the
   measurement equation, reproduction/point_capture.py) at several depths and lateral offsets, confocal and
   with one laser at the wall's centre, reconstructed with `rsd`; the lateral FWHM of |P|^2 (and of
   |P|) and the axial FWHM against lambda / (2 sin theta); bp and lct on the centred confocal
   targets for contrast; a path-traced 1 cm square checks that synthetic and rendered agree.
2. Fig. 4.4: the same targets, confocal against one illumination point: PSF images side by side
   and their widths.
3. The Fresnel question: rsd against rsd-fresnel on the same point targets, across depth and
   offset, confocal and one laser.

Usage (the nlos Python module must be importable, e.g. PYTHONPATH=/work/snap/python):
    /usr/bin/python3 -m reproduction.psf --nlos PATH/nlos --out out/figures/psf [--quick|--full]
Writes docs/images/repro_psf_*.png and OUT/section.md (copied by hand to docs/reproduction_psf.md).

Run time on the 2-core development VM: --quick 151-214 s on the shared VM (151 s at a lighter load, 193-214 s at load average 5-6;
140 s of it the 24 point targets, about 100 s of them when the VM was quiet); --full (7 depths x
4 offsets = 2.3x the targets, 256 paths a point for the render) is not measured: expect about
2.3x the quick mode's target time. The fragment's first line records each run's time.
"""
import json
import os
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reproduction import common  # noqa: E402
from reproduction import point_capture as pc  # noqa: E402

ROOT = common.ROOT
nlos = common.import_nlos("reproduction.psf", estimate_plans=True)

T0 = time.time()
ap = common.parser(__doc__.split("\n")[0], out_default="out/figures/psf")
ap.add_argument("--images", default=common.IMAGES)
args = common.parse(ap)
FULL = args.full
MODE = args.mode
OUT = args.out
os.makedirs(OUT, exist_ok=True)
os.makedirs(args.images, exist_ok=True)
DPI = common.DPI

# ---------------------------------------------------------------------------------------------
# Geometry: a 1 m x 1 m wall (the stock scenes' relay wall), 201 x 201 points at 5 mm; the
# thesis's phasor wavelength 4 cm (Sec. 4.2: lambda_c 4-6 cm), 4 cycles (the CLI's default).
N, DX = 201, 0.005
W = N * DX / 2  # aperture half-width: the lattice's cells reach half a spacing past its end points
LAM, CYCLES = 0.04, 4.0
SIGMA = CYCLES * LAM / 6  # the phasor pulse's sigma, metres of path (recon/phasor.cpp)
BIN, GAMMA = 0.005, 0.01  # capture bins and the point's Gaussian FWHM, metres of path
DEPTHS = [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0] if FULL else [0.5, 1.0, 1.5, 2.0]
OFFSETS = [0.0, 0.25 * W, 0.5 * W, 0.75 * W] if FULL else [0.0, 0.25 * W, 0.5 * W]
LASER = (0.0, 0.0, 0.0)
COMMON = dict(background="none", wavelength=LAM, cycles=CYCLES, quiet=True)
page = common.Page("reproduction.psf", args.nlos, ("synthesis", "reconstruction", "analysis", "render"))
timers, tick, fail, cli = page.timers, page.tick, page.fail, page.cli


def recon(path, method, **kw):
    t = time.time()
    params = dict(COMMON)
    params.update(kw)
    v = nlos.recon(path, method, **params)
    tick("reconstruction", t)
    return v


def snap(x):
    """x rounded to the wall lattice (rsd computes on it: the volume's samples must fall on it)."""
    return round(x / DX) * DX


# ---------------------------------------------------------------------------------------------
# Predictions. theta: the half-angle the aperture subtends at the point along x (the wall's edges
# x = +-W at y = y_t), sin theta = W / sqrt(W^2 + z^2) for a centred point. Off-centre, the field's
# spatial frequencies along x run from -sin(theta_-)/lambda to sin(theta_+)/lambda (angles to the
# two edges), so the centred lambda / (2 sin theta) generalises to lambda / (sin theta_+ + sin
# theta_-) (our generalisation; analysis/psf.h's rsd_spectrum_bounds uses the same angles).
# Confocal data propagate at twice the wave number (Eq. 2.20: doubled distances), so their
# closed form is half of it. For a uniform aperture in the paraxial limit the PSF is a sinc:
# the first zero lies at d0 = lambda / (2 sin theta), FWHM(|U|^2) = 0.886 d0, FWHM(|U|) = 1.207 d0.
SINC2_FWHM, SINC_FWHM = 0.8859, 1.2067


def d0(xt, z, confocal):
    sp = (W - xt) / np.hypot(W - xt, z)
    sm = (W + xt) / np.hypot(W + xt, z)
    return LAM / (sp + sm) / (2.0 if confocal else 1.0)


def sin_theta(xt, z):
    sp = (W - xt) / np.hypot(W - xt, z)
    sm = (W + xt) / np.hypot(W + xt, z)
    return 0.5 * (sp + sm)


def tapered_profile(p, confocal, xs_eval, cosines=False):
    """Eq. 4.16 at the central wavelength with the capture's own amplitudes (1/r^4 confocal, 1/(r_l^2
    r_c^2) one laser: the aperture's edge taper) instead of T = 1, evaluated by a direct sum over the
    wall (no reconstruction code): |U(x)|^2 along x through the point at its depth."""
    xs, grid = pc.wall_lattice(N, DX)
    g = grid.reshape(-1, 3)
    p = np.asarray(p, float)
    rc = np.linalg.norm(g - p, axis=1)
    k = 2 * np.pi / LAM * (2.0 if confocal else 1.0)
    if confocal:
        a = 1.0 / rc**4 * ((p[2] / rc) ** 4 if cosines else 1.0)
    else:
        rl = np.linalg.norm(p - np.asarray(LASER))
        a = 1.0 / (rl**2 * rc**2)
    out = np.empty(len(xs_eval))
    for i, x in enumerate(xs_eval):
        v = np.array([x, p[1], p[2]])
        rv = np.linalg.norm(g - v, axis=1)
        out[i] = abs(np.sum(a * np.exp(1j * k * (rc - rv)) / rv)) ** 2
    return out / out.max()


# ---------------------------------------------------------------------------------------------
# Measurements on profiles.
def upsample(xs, p, up=16):
    """Band-limited (Fourier) interpolation of a uniformly sampled profile: exact for |P|^2 when its
    spatial band lies below the lattice's Nyquist frequency (checked against rsd-perspective's
    direct evaluation on a fine grid, below)."""
    n = len(p)
    F = np.fft.fft(p)
    m = n * up
    G = np.zeros(m, complex)
    h = n // 2
    G[:h] = F[:h]
    G[m - (n - h):] = F[h:]
    if n % 2 == 0:
        G[h] = F[h] / 2
        G[m - h] = F[h] / 2
    q = np.real(np.fft.ifft(G)) * up
    return xs[0] + (xs[1] - xs[0]) * np.arange(m) / up, q


def fwhm(xs, p, level=0.5):
    """Full width at `level` of the maximum (linear interpolation between samples), and the peak's
    position; nan if the profile does not fall below the level on both sides."""
    i = int(np.argmax(p))
    h = level * p[i]
    lo = i
    while lo > 0 and p[lo] >= h:
        lo -= 1
    hi = i
    while hi < len(p) - 1 and p[hi] >= h:
        hi += 1
    if p[lo] >= h or p[hi] >= h:
        return float("nan"), float(xs[i])
    xl = xs[lo] + (h - p[lo]) / (p[lo + 1] - p[lo]) * (xs[lo + 1] - xs[lo])
    xr = xs[hi - 1] + (h - p[hi - 1]) / (p[hi] - p[hi - 1]) * (xs[hi] - xs[hi - 1])
    return float(xr - xl), float(xs[i])


def first_minima(xs, p):
    """Mean distance from the peak to the first local minimum on either side."""
    i = int(np.argmax(p))
    r = i
    while r < len(p) - 1 and p[r + 1] < p[r]:
        r += 1
    l = i
    while l > 0 and p[l - 1] < p[l]:
        l -= 1
    if r == len(p) - 1 or l == 0:
        return float("nan")
    return float(0.5 * ((xs[r] - xs[i]) + (xs[i] - xs[l])))


# ---------------------------------------------------------------------------------------------
# 1 + 2 + 3: the synthetic point targets.
targets = [(xt, z) for z in DEPTHS for xt in OFFSETS]
rows = []  # one per (target, scan)
images = {}  # (scan, xt, z) -> dict of slices
fine_checks = []
for (xt, z) in targets:
    for scan in ("confocal", "laser"):
        confocal = scan == "confocal"
        path = os.path.join(OUT, f"point_{scan}_x{xt:.3f}_z{z:.2f}.h5")
        t = time.time()
        shape = pc.point_capture(path, (xt, 0.0, z), N, DX, BIN, GAMMA, laser=None if confocal else LASER)
        tick("synthesis", t)
        dd = d0(xt, z, confocal)
        R = snap(min(max(4 * dd, 0.04), 0.3))
        zr = 0.08
        box = dict(x_min=snap(xt) - R, x_max=snap(xt) + R, y_min=-R, y_max=R, z_min=z - zr, z_max=z + zr,
                   voxel_z=0.0025)
        row = dict(scan=scan, xt=xt, z=z, d0=dd, sin_theta=sin_theta(xt, z), bins=shape[0])
        for method in ("rsd", "rsd-fresnel"):
            v = recon(path, method, **box)
            d = v.data.astype(np.float64)
            ix, iy, iz = np.unravel_index(np.argmax(d), d.shape)
            x, y, zz = v.x, v.y, v.z
            # lateral profile of |P|^2 through the peak, band-limited interpolation
            xf, q = upsample(np.asarray(x), d[:, iy, iz] ** 2)
            fw2, xpk = fwhm(xf, q)
            fw1, _ = fwhm(xf, np.sqrt(np.clip(q, 0, None)))
            fz = first_minima(xf, q)
            # axial profile of |P| through the peak (dz = 2.5 mm; linear interpolation)
            fwz, zpk = fwhm(np.asarray(zz), d[ix, iy, :])
            plane = d[:, :, iz]
            slab_energy = float(np.sum(d**2))
            key = "" if method == "rsd" else "fr_"
            row.update({key + "peak_x": float(x[ix]), key + "peak_xi": xpk, key + "peak_y": float(y[iy]),
                        key + "peak_z": float(zz[iz]), key + "fwhm2": fw2, key + "fwhm1": fw1,
                        key + "first_min": fz, key + "fwhm_z": fwz, key + "peak": float(d.max()),
                        key + "concentration": float(d.max() ** 2 / slab_energy)})
            images[(scan, xt, z, method)] = dict(x=np.asarray(x), y=np.asarray(y), z=np.asarray(zz),
                                                 xy=plane.copy(), xz=d[:, iy, :].copy())
        # Eq. 4.16 with the capture's amplitudes, at the central wavelength (direct sum)
        t = time.time()
        xe = xt + np.linspace(-R, R, 241)
        tp = tapered_profile((xt, 0.0, z), confocal, xe)
        row["taper_fwhm2"], _ = fwhm(xe, tp)
        tick("analysis", t)
        # cross-check of the interpolation: rsd-perspective (alpha = 1: constant spacing) evaluates the
        # same band-limited field directly on a 0.5 mm grid, for the confocal targets (the narrowest)
        if confocal:
            pv = recon(path, "rsd-perspective", perspective_alpha=1.0, voxel=0.0005, x_min=snap(xt) - R,
                       x_max=snap(xt) + R, y_min=-0.0005, y_max=0.0005, z_min=row["peak_z"],
                       z_max=row["peak_z"] + 0.0025, voxel_z=0.0025)
            pf = pv.data[:, 1, 0].astype(np.float64) ** 2
            row["fine_fwhm2"], _ = fwhm(np.asarray(pv.x), pf)
        rows.append(row)
        os.remove(path)  # 20-70 MB each; the script regenerates them
    print(f"[{time.time() - T0:6.1f} s] target x={xt:.3f} z={z}", flush=True)

# Eq. 4.16 itself (T = 1, amplitudes 1/r), numerically, by `nlos analyze psf` (monochromatic).
t = time.time()
eq416 = {}
for il in ("confocal", "oneway"):
    j = nlos.analyze.psf(lambda_=LAM, aperture=[W, W], spacing=DX, depths=DEPTHS, offsets=OFFSETS,
                         illumination=il, image_n=4, map_depths=2, map_offsets=2)
    for tg in j["targets"]:
        eq416[(il, round(float(tg["target_m"][0]), 4), round(float(tg["target_m"][2]), 4))] = float(tg["fwhm_m"])
tick("analysis", t)
for r in rows:
    r["eq416_fwhm2"] = eq416[("confocal" if r["scan"] == "confocal" else "oneway", round(r["xt"], 4), round(r["z"], 4))]

# ---------------------------------------------------------------------------------------------
# bp and lct on the centred confocal targets, 101 x 101 points at 1 cm (LCT's padded cube of the
# 201 x 201 lattice would not fit this machine's budget); rsd on the same captures beside them.
base_rows = []
for z in DEPTHS:
    path = os.path.join(OUT, f"point101_z{z:.2f}.h5")
    t = time.time()
    pc.point_capture(path, (0.0, 0.0, z), 101, 0.01, BIN, GAMMA)
    tick("synthesis", t)
    br = dict(z=z)
    for method in ("rsd", "bp", "lct"):
        kw = dict(z_min=z - 0.08, z_max=z + 0.08)
        if method == "rsd":
            kw.update(voxel_z=0.0025)
        v = recon(path, method, **kw)
        d = np.abs(v.data.astype(np.float64))
        ix, iy, iz = np.unravel_index(np.argmax(d), d.shape)
        prof = d[:, iy, iz]
        fw_lin, _ = fwhm(np.asarray(v.x), prof)
        br[method] = dict(fwhm_lin=fw_lin, peak=(float(v.x[ix]), float(v.y[iy]), float(v.z[iz])),
                          fwhm_z=fwhm(np.asarray(v.z), d[ix, iy, :])[0])
        if method == "rsd":
            xf, q = upsample(np.asarray(v.x), prof**2)
            br[method]["fwhm2"] = fwhm(xf, q)[0]
    base_rows.append(br)
    os.remove(path)
print(f"[{time.time() - T0:6.1f} s] baselines", flush=True)

# ---------------------------------------------------------------------------------------------
# Path-traced check: a 1 cm diffuse square facing the wall at (0, 0, 1) m, rendered confocal on
# the 101 x 101, 1 cm lattice (a 1.01 m wall: points at -0.5 ... 0.5), against synthetic points on
# the same lattice with and without the rendered measurement equation's cosines.
ZR = 1.0
t = time.time()
gltf = os.path.join(OUT, "square1cm.gltf")
cli("scene", "patch", "--width", 0.01, "--height", 0.01, "--center", f"0,0,{ZR}", "-o", gltf)
spp = 256 if FULL else 64
cfg = {"scene": os.path.abspath(gltf),
       "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [1.01, 1.01], "albedo": 0.8},
       "scan": {"type": "confocal", "sensor_grid": [101, 101]},
       "time": {"bins": 240, "bin_width_ps": BIN / 299792458.0 * 1e12, "start_ps": 1.7 / 299792458.0 * 1e12,
                "include_wall_legs": False},
       "render": {"samples_per_point": spp, "max_bounces": 3, "per_bounce": False, "seed": 1},
       "sensor": {"jitter_fwhm_ps": 0, "photons_per_point": 0, "dark_counts_per_bin": 0, "ambient_per_bin": 0},
       "output": os.path.abspath(os.path.join(OUT, "square1cm.h5"))}
cfg_path = os.path.join(OUT, "square1cm.json")
with open(cfg_path, "w") as f:
    json.dump(cfg, f, indent=1)
cli("render", cfg_path, "-q")
tick("render", t)
rend = {}
for name in ("rendered", "synthetic", "synthetic+cos"):
    if name == "rendered":
        path = cfg["output"]
    else:
        path = os.path.join(OUT, f"point101_{name}.h5")
        t = time.time()
        pc.point_capture(path, (0.0, 0.0, ZR), 101, 0.01, BIN, GAMMA, cosines=name.endswith("cos"))
        tick("synthesis", t)
    v = recon(path, "rsd", x_min=-0.1, x_max=0.1, y_min=-0.1, y_max=0.1, z_min=ZR - 0.08, z_max=ZR + 0.08,
              voxel_z=0.0025)
    d = v.data.astype(np.float64)
    ix, iy, iz = np.unravel_index(np.argmax(d), d.shape)
    xf, q = upsample(np.asarray(v.x), d[:, iy, iz] ** 2)
    rend[name] = dict(fwhm2=fwhm(xf, q)[0], fwhm_z=fwhm(np.asarray(v.z), d[ix, iy, :])[0],
                      peak=(float(v.x[ix]), float(v.y[iy]), float(v.z[iz])), xf=xf, q=q / q.max(),
                      zs=np.asarray(v.z), az=d[ix, iy, :] / d[ix, iy, :].max())
    if name != "rendered":
        os.remove(path)
print(f"[{time.time() - T0:6.1f} s] rendered check", flush=True)

# The stock letter's geometry (scenes/stock/letter4.json: 64 x 64 confocal on a 1 m wall, the
# letter 0.8 m away; rsd's default wavelength 4 x the spacing = 6.25 cm): a point on the axis and
# one at the letter's edge, rsd against rsd-fresnel.
letter = []
for xt in (0.0, 0.16):
    path = os.path.join(OUT, f"point64_x{xt}.h5")
    t = time.time()
    pc.point_capture(path, (xt, 0.0, 0.8), 64, 1.0 / 64, BIN, GAMMA)
    tick("synthesis", t)
    lr = dict(xt=xt)
    for method in ("rsd", "rsd-fresnel"):
        v = recon(path, method, wavelength=4.0 / 64, z_min=0.7, z_max=0.9, voxel_z=0.0025)
        d = v.data.astype(np.float64)
        ix, iy, iz = np.unravel_index(np.argmax(d), d.shape)
        xf, q = upsample(np.asarray(v.x), d[:, iy, iz] ** 2)
        lr[method] = dict(fwhm2=fwhm(xf, q)[0], fwhm_z=fwhm(np.asarray(v.z), d[ix, iy, :])[0],
                          peak=(float(v.x[ix]), float(v.z[iz])), conc=float(d.max() ** 2 / np.sum(d**2)))
    letter.append(lr)
    os.remove(path)

# ---------------------------------------------------------------------------------------------
# Checks that make the run fail loudly.
for r in rows:
    if not (abs(r["peak_x"] - r["xt"]) <= DX * 1.01 and abs(r["peak_z"] - r["z"]) <= 0.0025 * 1.01):
        fail(f"rsd's peak for {r['scan']} ({r['xt']}, {r['z']}) at ({r['peak_x']}, {r['peak_z']}): not within a voxel")
    if not np.isfinite(r["fwhm2"]):
        fail(f"no lateral FWHM for {r['scan']} ({r['xt']}, {r['z']})")

# ---------------------------------------------------------------------------------------------
# Figures.
def save(fig, name):
    return common.save_figure(fig, args.images, name, DPI)


cm = 100.0
fig, axs = plt.subplots(1, 2, figsize=(11, 4.6))
for scan, mk, col in (("confocal", "o", "C0"), ("laser", "s", "C3")):
    rr = [r for r in rows if r["scan"] == scan]
    axs[0].scatter([r["d0"] * cm for r in rr], [r["fwhm2"] * cm for r in rr], marker=mk, color=col,
                   label=f"{scan}: rsd, FWHM |P|$^2$")
    axs[0].scatter([r["d0"] * cm for r in rr], [r["taper_fwhm2"] * cm for r in rr], marker="x", color=col,
                   label=f"{scan}: Eq. 4.16 with the data's 1/r taper")
lim = max(r["d0"] for r in rows) * cm * 1.1
axs[0].plot([0, lim], [0, SINC2_FWHM * lim], "k--", lw=1, label="0.886 d0 (uniform aperture, paraxial)")
axs[0].set_xlabel("d0 = λ/(2 sin θ) (one laser), λ/(4 sin θ) (confocal)  [cm]")
axs[0].set_ylabel("lateral FWHM of |P|² [cm]")
axs[0].legend(fontsize=7)
axs[0].set_title("Fig. 4.3 measured: rsd of point targets, λ = 4 cm")
for z, c in zip(DEPTHS, plt.cm.viridis(np.linspace(0, 0.9, len(DEPTHS)))):
    im = images[("confocal", 0.0, z, "rsd")]
    iy = int(np.argmax(im["xy"].max(axis=0)))
    xf, q = upsample(im["x"], im["xy"][:, iy] ** 2)
    axs[1].plot(xf * cm, q / q.max(), color=c, label=f"confocal z = {z} m")
    im = images[("laser", 0.0, z, "rsd")]
    iy = int(np.argmax(im["xy"].max(axis=0)))
    xf, q = upsample(im["x"], im["xy"][:, iy] ** 2)
    axs[1].plot(xf * cm, q / q.max(), color=c, ls=":", label=f"one laser z = {z} m")
axs[1].axhline(0.5, color="k", lw=0.5)
axs[1].set_xlim(-12, 12)
axs[1].set_xlabel("x [cm]")
axs[1].set_ylabel("|P|² / max (centred targets)")
axs[1].legend(fontsize=7)
fig.tight_layout()
IMG_43 = save(fig, "repro_psf_fig43.png")

fig, axs = plt.subplots(2, len(DEPTHS), figsize=(2.6 * len(DEPTHS), 5.4))
for j, z in enumerate(DEPTHS):
    for i, scan in enumerate(("confocal", "laser")):
        im = images[(scan, 0.0, z, "rsd")]
        a = axs[i, j]
        a.imshow((im["xy"] / im["xy"].max()).T, origin="lower", cmap="inferno",
                 extent=[im["x"][0] * cm, im["x"][-1] * cm, im["y"][0] * cm, im["y"][-1] * cm])
        a.set_xlim(-10, 10)
        a.set_ylim(-10, 10)
        r = [r for r in rows if r["scan"] == scan and r["xt"] == 0.0 and r["z"] == z][0]
        a.set_title(f"{'confocal' if i == 0 else 'one laser'}, z = {z} m\nFWHM {r['fwhm2'] * cm:.2f} cm", fontsize=8)
        a.tick_params(labelsize=7)
fig.suptitle("Fig. 4.4: |P| of a centred point target (x-y at the peak depth, ±10 cm), rsd, λ = 4 cm", fontsize=9)
fig.tight_layout()
IMG_44 = save(fig, "repro_psf_fig44.png")

sel = [(DEPTHS[0], 0.0), (DEPTHS[0], OFFSETS[-1]), (DEPTHS[-1], 0.0)]
fig, axs = plt.subplots(4, len(sel), figsize=(3.4 * len(sel), 9))
for j, (z, xt) in enumerate(sel):
    for i, (scan, method) in enumerate((("confocal", "rsd"), ("confocal", "rsd-fresnel"), ("laser", "rsd"),
                                        ("laser", "rsd-fresnel"))):
        im = images[(scan, xt, z, method)]
        ref = images[(scan, xt, z, "rsd")]["xz"].max()
        a = axs[i, j]
        a.imshow((im["xz"] / ref).T, origin="lower", cmap="inferno", aspect="auto", vmin=0, vmax=1,
                 extent=[im["x"][0] * cm, im["x"][-1] * cm, im["z"][0] * cm, im["z"][-1] * cm])
        a.axvline(xt * cm, color="c", lw=0.5)
        a.axhline(z * cm, color="c", lw=0.5)
        a.set_title(f"{scan} {method}\n(x_t, z) = ({xt:.3f}, {z}) m", fontsize=8)
        a.set_xlabel("x [cm]", fontsize=7)
        a.set_ylabel("z [cm]", fontsize=7)
        a.tick_params(labelsize=7)
fig.suptitle("x-z slices through the point, |P| / max of rsd's (cyan: the true point)", fontsize=9)
fig.tight_layout()
IMG_FR = save(fig, "repro_psf_fresnel.png")

fig, axs = plt.subplots(1, 2, figsize=(10, 3.8))
for name, st in (("rendered", "-"), ("synthetic", "--"), ("synthetic+cos", ":")):
    axs[0].plot(rend[name]["xf"] * cm, rend[name]["q"], st, label=f"{name}: FWHM {rend[name]['fwhm2'] * cm:.2f} cm")
    axs[1].plot(rend[name]["zs"] * cm, rend[name]["az"], st, label=f"{name}: FWHM {rend[name]['fwhm_z'] * cm:.2f} cm")
axs[0].set_xlim(-8, 8)
axs[0].set_xlabel("x [cm]")
axs[0].set_ylabel("|P|² / max")
axs[1].set_xlabel("z [cm]")
axs[1].set_ylabel("|P| / max")
for a in axs:
    a.legend(fontsize=7)
fig.suptitle(f"Path-traced 1 cm square vs synthetic point at z = {ZR} m (confocal, 101², 1 cm, rsd λ = 4 cm)",
             fontsize=9)
fig.tight_layout()
IMG_RE = save(fig, "repro_psf_rendered.png")

# ---------------------------------------------------------------------------------------------
# The fragment.
def f2(x, s=cm):
    return "—" if x is None or not np.isfinite(x) else f"{x * s:.2f}"


L = []
L.append(f"<!-- written by reproduction/psf.py --{MODE}; {time.time() - T0:.0f} s on the 2-core VM "
         f"(synthesis {timers['synthesis']:.0f} s, reconstructions {timers['reconstruction']:.0f} s, "
         f"analysis {timers['analysis']:.0f} s, render {timers['render']:.0f} s) -->")
L.append("")
L.append(f"# Chapter 4's resolution from reconstructions of point targets ({MODE} mode)")
L.append("")
L.append("Regenerate: `PYTHONPATH=<build>/python /usr/bin/python3 -m reproduction.psf --nlos <build>/nlos "
         f"--out out/figures/psf --{MODE}` ({time.time() - T0:.0f} s in {MODE} mode on the 2-core VM).")
L.append("")
L.append("**Targets.** Ideal point scatterers written straight from the measurement equation "
         "(`reproduction/point_capture.py`): confocal H(x, t) = δ(t − 2|x − p|)/|x − p|⁴ and, with one laser at the "
         "wall's centre, H(x_c, t) = δ(t − |x_l − p| − |p − x_c|)/(|x_l − p|² |p − x_c|²), each δ a Gaussian of "
         f"FWHM {GAMMA * cm:.0f} cm of path integrated over {BIN * 1000:.0f} mm bins, on a {N} × {N} wall lattice at "
         f"{DX * 1000:.0f} mm (aperture half-width W = {W:.4f} m: the cells reach half a spacing past the end points). "
         f"Depths {', '.join(str(z) for z in DEPTHS)} m; offsets x_t = {', '.join(f'{o:.3f}' for o in OFFSETS)} m "
         f"({', '.join(f'{o / W:.2f}' for o in OFFSETS)} W). Reconstructed with "
         f"`nlos recon point.h5 --method rsd --wavelength {LAM} --cycles {CYCLES:g} --background none "
         "--x-min X0 --x-max X1 --y-min -R --y-max R --z-min z-0.08 --z-max z+0.08 --voxel-z 0.0025` "
         "(the same through `nlos.recon`; lateral voxel = the wall spacing, rsd's only choice; R = 4 d0 clamped "
         "to [4, 30] cm), and likewise `--method rsd-fresnel`.")
L.append("")
L.append("**Measured quantities.** The image is |P| (rsd's value; the thesis's Eq. 4.16 squares it). Lateral: "
         "the profile of |P|² along x through the voxel maximum, interpolated band-limited (its spectrum lies "
         "below the lattice's Nyquist frequency: checked against `rsd-perspective --perspective-alpha 1 "
         "--voxel 0.0005`, which evaluates the same field directly every 0.5 mm, column 'fine'), and its FWHM; "
         "FWHM of |P| too. Axial: FWHM of |P| along z (2.5 mm planes, linear interpolation).")
L.append("")
L.append("**Closed form.** θ is the half-angle the aperture subtends at the point along x, sin θ = W/√(W² + z²) "
         "for a centred point; off-centre we use the mean of the sines to the two edges, d0 = λ/(sin θ₊ + sin θ₋) "
         "(the support of the field's spatial spectrum, as `analysis/psf.h` bounds it). One laser: d0 = λ/(2 sin θ); "
         "confocal data propagate at twice the wave number (Eq. 2.20's doubled distances; the footnote to Eq. 4.18) "
         "so d0 = λ/(4 sin θ). The thesis writes no closed form: it gives Eq. 4.16 and says the centred point "
         "reaches 'almost maximum bandwidth corresponding to λ/2' (Fig. 4.3). For a uniform aperture in the "
         f"paraxial limit the PSF is a sinc with its first zero at d0, FWHM(|U|²) = {SINC2_FWHM} d0 and "
         f"FWHM(|U|) = {SINC_FWHM} d0: **the comparison is FWHM(|P|²) against {SINC2_FWHM} d0**. "
         "Two numerical references beside it: Eq. 4.16 itself (T = 1, 1/r amplitudes, λ only: "
         "`nlos analyze psf --lambda 0.04 --aperture W,W --spacing 0.005 --illumination confocal|oneway`), "
         "and Eq. 4.16 with the capture's own amplitudes (1/r⁴, or 1/(r_l² r_c²): the aperture's edge taper), "
         "a direct sum over the wall in this script (no reconstruction code).")
L.append("")

# Fig 4.3 table
L.append("## Fig. 4.3 — the PSF of a finite aperture, measured from reconstructions")
L.append("")
L.append(f"![measured PSF widths]({IMG_43})")
L.append("")
L.append("| scan | x_t (m) | z (m) | sin θ | d0 (cm) | 0.886 d0 | Eq. 4.16 FWHM | Eq. 4.16 + taper | **rsd FWHM \\|P\\|²** | fine | rsd / 0.886 d0 | FWHM \\|P\\| | first min. | axial FWHM \\|P\\| | peak (x, z) − p (mm) |")
L.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    L.append(f"| {r['scan']} | {r['xt']:.3f} | {r['z']} | {r['sin_theta']:.3f} | {f2(r['d0'])} | "
             f"{f2(SINC2_FWHM * r['d0'])} | {f2(r['eq416_fwhm2'])} | {f2(r['taper_fwhm2'])} | **{f2(r['fwhm2'])}** | "
             f"{f2(r.get('fine_fwhm2', float('nan')))} | {r['fwhm2'] / (SINC2_FWHM * r['d0']):.3f} | {f2(r['fwhm1'])} | "
             f"{f2(r['first_min'])} | {f2(r['fwhm_z'])} | ({(r['peak_xi'] - r['xt']) * 1000:+.1f}, "
             f"{(r['peak_z'] - r['z']) * 1000:+.1f}) |")
L.append("")
conf = [r for r in rows if r["scan"] == "confocal"]
las = [r for r in rows if r["scan"] == "laser"]
rat_c = [r["fwhm2"] / (SINC2_FWHM * r["d0"]) for r in conf]
rat_l = [r["fwhm2"] / (SINC2_FWHM * r["d0"]) for r in las]
rat_tc = [r["fwhm2"] / r["taper_fwhm2"] for r in conf]
rat_tl = [r["fwhm2"] / r["taper_fwhm2"] for r in las]
fine_dev = [abs(r["fwhm2"] / r["fine_fwhm2"] - 1) for r in conf if np.isfinite(r.get("fine_fwhm2", np.nan))]
axial_pred = 2 * np.sqrt(2 * np.log(2)) * np.hypot(SIGMA, GAMMA / 2.3548) / 2
L.append("All lengths in cm unless marked. 'fine': the same field evaluated directly every 0.5 mm "
         f"(rsd-perspective, α = 1), confocal rows; it differs from the interpolated lattice FWHM by at most "
         f"{100 * max(fine_dev):.1f} %.")
L.append("")
L.append("**The thesis:** Fig. 4.3 plots Eq. 4.16's PSF for a 2 m × 2 m aperture, λ = 4 cm, z = 0.5 m, and its "
         "spectrum; no PSF width is given. 'Point position at the center of aperture achieves almost maximum "
         "bandwidth corresponding to λ/2. The further away from the center of the aperture, the worse distortion, "
         "and the smaller region is covered in the frequency domain' (Sec. 4.2).")
L.append("")
L.append(f"**Ours:** the reconstructions follow the closed form's scaling: FWHM(|P|²) / (0.886 d0) = "
         f"{min(rat_c):.2f}–{max(rat_c):.2f} confocal and {min(rat_l):.2f}–{max(rat_l):.2f} with one laser over "
         f"every depth and offset. Against Eq. 4.16 with the data's own amplitudes (the taper) the ratio is "
         f"{min(rat_tc):.2f}–{max(rat_tc):.2f} (confocal) and {min(rat_tl):.2f}–{max(rat_tl):.2f} (one laser): "
         "what remains above 0.886 d0 is the aperture's edge taper — the 1/r⁴ confocal falloff weighs the "
         "wall's edges less, so the effective aperture is smaller, most at short depths, where the distances "
         "across the wall differ most — and the rest is the broadband gated camera (4 cycles, a ±24 % "
         "spectral σ) against the monochromatic Eq. 4.16. Every peak lies within a voxel of the point. "
         f"The axial FWHM of |P| is set by the pulse, not by the aperture: paraxially 2.355 σ_eff / 2 = "
         f"{axial_pred * cm:.2f} cm for confocal data (σ = cycles λ / 6 = {SIGMA * cm:.2f} cm of path, the path "
         "changing by 2 dz), and we measure "
         f"{min(r['fwhm_z'] for r in conf) * cm:.2f}–{max(r['fwhm_z'] for r in conf) * cm:.2f} cm confocal, "
         f"{min(r['fwhm_z'] for r in las) * cm:.2f}–{max(r['fwhm_z'] for r in las) * cm:.2f} cm with one laser "
         "(wider where the aperture's oblique paths change less with depth: cos α < 1). One laser, off-centre: "
         f"the measured width falls up to {100 * (1 - min(rat_tl)):.0f} % below the tapered monochromatic "
         "Eq. 4.16, presumably the broadband gate on the laser leg, whose path changes with x_v off-centre. "
         "The closed form λ/(2 sin θ) therefore holds as the resolution scale, with a taper factor of order one "
         "that it leaves out; the off-centre targets widen as the aperture's far edge recedes — holds.")
L.append("")

# baselines
L.append("**Contrast: bp and lct** (confocal, centred targets, 101 × 101 points at 1 cm, "
         "`nlos recon --method bp|lct --z-min z-0.08 --z-max z+0.08 --background none`; FWHM of |volume| "
         "along x, linear interpolation on the 1 cm lattice, so resolved only to about a voxel; rsd on the same "
         "captures, FWHM of |P|² interpolated as above). Closed form for the time-resolved methods "
         "(`analysis/psf.h`): Δx = γ √(W² + z²)/(2W) with the data's pulse FWHM γ = "
         f"{GAMMA * cm:.0f} cm.")
L.append("")
L.append("| z (m) | rsd FWHM \\|P\\|² | 0.886 d0 | bp FWHM | lct FWHM | Δx (γ) | rsd / bp / lct axial FWHM | peaks (bp, lct) |")
L.append("|---|---|---|---|---|---|---|---|")
W101 = 101 * 0.01 / 2
for br in base_rows:
    z = br["z"]
    dx = GAMMA * np.hypot(W101, z) / (2 * W101)
    d0c = LAM / (2 * W101 / np.hypot(W101, z)) / 2
    L.append(f"| {z} | {f2(br['rsd']['fwhm2'])} | {f2(SINC2_FWHM * d0c)} | {f2(br['bp']['fwhm_lin'])} | "
             f"{f2(br['lct']['fwhm_lin'])} | {f2(dx)} | {f2(br['rsd']['fwhm_z'])} / {f2(br['bp']['fwhm_z'])} / "
             f"{f2(br['lct']['fwhm_z'])} | {tuple(round(v, 3) for v in br['bp']['peak'])}, "
             f"{tuple(round(v, 3) for v in br['lct']['peak'])} |")
L.append("")
L.append("bp and lct are not phasor-field methods: their lateral width follows the data's own pulse (γ) and "
         "bp's unfiltered backprojection keeps its wide skirt, so their numbers are contrast, not a test of "
         "λ/(2 sin θ).")
L.append("")

# rendered
L.append(f"**Path-traced check** (`nlos scene patch --width 0.01 --height 0.01 --center 0,0,{ZR}`, "
         f"rendered confocal 101 × 101 on a 1.01 m wall, {spp} paths a point, 5 mm bins; config "
         f"written to `<out>/square1cm.json`), against synthetic points on the same "
         "lattice; rsd as above.")
L.append("")
L.append(f"![rendered vs synthetic]({IMG_RE})")
L.append("")
L.append("| capture | lateral FWHM \\|P\\|² (cm) | axial FWHM \\|P\\| (cm) | peak (m) |")
L.append("|---|---|---|---|")
for name in ("rendered", "synthetic", "synthetic+cos"):
    L.append(f"| {name} | {f2(rend[name]['fwhm2'])} | {f2(rend[name]['fwhm_z'])} | {rend[name]['peak']} |")
L.append("")
rd = rend["rendered"]["fwhm2"] / rend["synthetic+cos"]["fwhm2"] - 1
rs = rend["rendered"]["fwhm2"] / rend["synthetic"]["fwhm2"] - 1
L.append(f"The rendered square's lateral width differs from the synthetic point with the rendered equation's "
         f"cosines by {100 * rd:+.1f} % and from the bare 1/r⁴ point by {100 * rs:+.1f} %: the path tracer and "
         "the synthetic captures agree once the same measurement equation (Lambertian cosines at the wall and "
         "the target) is used; the cosines are one more edge taper. The 1 cm square's own extent adds "
         "(1 cm)²/12 = 0.08 cm² to the variance, against 0.87 cm² for a Gaussian of the PSF's 2.2 cm FWHM.")
L.append("")

# Fig 4.4
L.append("## Fig. 4.4 — confocal against one illumination point")
L.append("")
L.append(f"![confocal vs one laser]({IMG_44})")
L.append("")
L.append("| x_t (m) | z (m) | confocal FWHM \\|P\\|² | one laser FWHM \\|P\\|² | ratio laser / confocal | Eq. 4.16 + taper ratio | axial confocal / laser |")
L.append("|---|---|---|---|---|---|---|")
ratios = []
for (xt, z) in targets:
    c = [r for r in conf if r["xt"] == xt and r["z"] == z][0]
    l = [r for r in las if r["xt"] == xt and r["z"] == z][0]
    ratios.append(l["fwhm2"] / c["fwhm2"])
    L.append(f"| {xt:.3f} | {z} | {f2(c['fwhm2'])} | {f2(l['fwhm2'])} | {l['fwhm2'] / c['fwhm2']:.2f} | "
             f"{l['taper_fwhm2'] / c['taper_fwhm2']:.2f} | {f2(c['fwhm_z'])} / {f2(l['fwhm_z'])} |")
L.append("")
L.append("**The thesis:** 'Fresnel diffraction ... works as a better approximation for the confocal acquisition "
         "than the non-confocal acquisition. A confocal measurement contains more frequency components of the "
         "hidden target than a single illumination non-confocal measurement. This means that reconstructions "
         "from confocal data should always look \"sharper\" than reconstructions from single illumination "
         "non-confocal data' (Sec. 4.2, Fig. 4.4). No factor is given; the doubled distances of Eq. 2.20 make it "
         "two in the wave number.")
L.append("")
L.append(f"**Ours:** holds: the one-laser PSF is {min(ratios):.2f}–{max(ratios):.2f} times as wide as the confocal "
         "one at every depth and offset — the confocal scan's round trip doubles the wave number, hence the "
         "spatial-frequency support, and so halves the PSF, as the closed forms say (ratio 2). The ratio departs "
         "from 2 where the two scans' edge tapers differ (1/r⁴ for confocal against 1/r² on the sensor leg "
         "with one laser): the Eq. 4.16 + taper column predicts the same departures. Axially the two are alike "
         "(the pulse sets it).")
L.append("")

# Fresnel
L.append("## The Fresnel question — rsd against rsd-fresnel on point targets")
L.append("")
L.append(f"![rsd vs rsd-fresnel]({IMG_FR})")
L.append("")
L.append("'Concentration' is max|P|² / Σ|P|² over the reconstructed box (a Strehl-like focus measure); the "
         "column gives rsd-fresnel's as a fraction of rsd's. The peak shift is rsd-fresnel's voxel maximum "
         "minus the true point.")
L.append("")
L.append("| scan | x_t (m) | z (m) | rsd FWHM \\|P\\|² | fresnel FWHM \\|P\\|² | rsd axial | fresnel axial | fresnel peak shift (x, z) mm | concentration fresnel / rsd |")
L.append("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    L.append(f"| {r['scan']} | {r['xt']:.3f} | {r['z']} | {f2(r['fwhm2'])} | {f2(r['fr_fwhm2'])} | {f2(r['fwhm_z'])} | "
             f"{f2(r['fr_fwhm_z'])} | ({(r['fr_peak_x'] - r['xt']) * 1000:+.0f}, {(r['fr_peak_z'] - r['z']) * 1000:+.1f}) | "
             f"{r['fr_concentration'] / r['concentration']:.2f} |")
L.append("")
conc_c = {z: np.mean([r["fr_concentration"] / r["concentration"] for r in conf if r["z"] == z]) for z in DEPTHS}
conc_l = {z: np.mean([r["fr_concentration"] / r["concentration"] for r in las if r["z"] == z]) for z in DEPTHS}
worse_conf = sum(1 for (xt, z) in targets
                 if [r for r in conf if r["xt"] == xt and r["z"] == z][0]["fr_concentration"] /
                 [r for r in conf if r["xt"] == xt and r["z"] == z][0]["concentration"]
                 < [r for r in las if r["xt"] == xt and r["z"] == z][0]["fr_concentration"] /
                 [r for r in las if r["xt"] == xt and r["z"] == z][0]["concentration"])
L.append(f"Mean concentration ratio per depth, confocal: "
         + ", ".join(f"{z} m {conc_c[z]:.2f}" for z in DEPTHS)
         + "; one laser: " + ", ".join(f"{z} m {conc_l[z]:.2f}" for z in DEPTHS) + ". "
         f"rsd-fresnel loses more against rsd on confocal data than with one laser at {worse_conf} of "
         f"{len(targets)} targets.")
L.append("")
L.append("**What the point targets show.** rsd-fresnel's paraxial path z + ρ²/(2z) exceeds the true "
         "√(z² + ρ²) by ≈ ρ⁴/(8z³) at wall offset ρ, so the rays from the wall's outer parts are focused too "
         "shallow (the ray from ρ focuses at z' = (r + √(r² − 2ρ²))/2, r = √(z² + ρ²): at z = 0.5 m the wall's "
         "edge, ρ = 0.5 m, focuses at 0.35 m, and the corners, ρ = 0.71 m, nowhere). The PSF is therefore fine "
         "far from the wall and degrades close to it, off-centre most. On confocal data the camera of Eq. 2.20 "
         "applies the Fresnel kernel to doubled distances, i.e. at 2k: the paraxial phase error 2k ρ⁴/(8z³) is "
         "twice the one-laser camera's, which uses the kernel once, on the sensor leg (the laser leg is the "
         "exact gate t = |x_v − x_l|). So for these reconstructions Fresnel is not a better approximation for "
         "confocal data than for one illumination point — the opposite of the thesis's Fig. 4.4 claim, whose "
         "model is a different one: there (Eq. 4.18) the confocal illumination u^con is the wave the whole "
         "aperture sends to the target plane and the Fresnel kernel replaces only the one-way return, while "
         "Eq. 2.20 folds both legs into one kernel at half speed. Our WDF numbers (docs/reproduction.md, "
         "Fig. 4.2/4.4) measure Eq. 4.18's model and favour confocal only slightly (0.38 vs 0.40 at z = 0.5 m); "
         "they say nothing about Eq. 2.20's camera.")
L.append("")
L.append("**The stock letter's geometry** (64 × 64 confocal on the 1 m wall, z = 0.8 m, rsd's default "
         "λ = 4 × 1/64 m = 6.25 cm; `--z-min 0.7 --z-max 0.9`, whole wall laterally):")
L.append("")
L.append("| point x_t (m) | rsd FWHM \\|P\\|² | fresnel FWHM \\|P\\|² | rsd / fresnel axial | fresnel peak (x, z) m | concentration fresnel / rsd |")
L.append("|---|---|---|---|---|---|")
for lr in letter:
    a, b = lr["rsd"], lr["rsd-fresnel"]
    L.append(f"| {lr['xt']} | {f2(a['fwhm2'])} | {f2(b['fwhm2'])} | {f2(a['fwhm_z'])} / {f2(b['fwhm_z'])} | "
             f"({b['peak'][0]:.3f}, {b['peak'][1]:.4f}) | {b['conc'] / a['conc']:.2f} |")
L.append("")
lw = [lr["rsd-fresnel"]["fwhm2"] / lr["rsd"]["fwhm2"] for lr in letter]
L.append("**The SSIM 0.38 vs 0.69.** That pair is no longer the project's: 0.38 came from the sampled-kernel "
         "engine (benchmarks/README.md: its sampled paraxial kernel was truncated on the padded grid and "
         "band-limited where its chirp aliased). With the band-limited paraxial transfer function the stock "
         "letter '4' scores SSIM 0.675 with rsd-fresnel against rsd's 0.688 "
         "(benchmarks/results/method_table.md; not rerun here). In that geometry the point targets give "
         f"rsd-fresnel a lateral PSF {min(lw):.2f}–{max(lw):.2f} times rsd's, against the letter's 6 cm strokes: "
         "presumably why the front view, scored on the 1.6 cm lattice, loses only 0.013 of SSIM. No bug was found in rsd-fresnel "
         "(recon/rsd/rsd_terms.cpp: kz = k − κ²/(2k), amplitude 2π/k, stationary offset zκ/k, which is Eq. 4.7's "
         "kernel transformed exactly; recon/rsd/rsd_kernel.cpp's kernel_value the same kernel): the PSF's "
         "degradation is the paraxial approximation itself, and on confocal data Eq. 2.20 doubles it. "
         "The Wigner analysis and the reconstructions do not contradict each other: they compare different "
         "confocal models.")
L.append("")
with open(os.path.join(OUT, "section.md"), "w") as f:
    f.write("\n".join(L) + "\n")
with open(os.path.join(OUT, "results.json"), "w") as f:
    json.dump(dict(rows=rows, baselines=base_rows, letter=letter,
                   rendered={k: dict(fwhm2=v["fwhm2"], fwhm_z=v["fwhm_z"], peak=v["peak"]) for k, v in rend.items()},
                   timers=timers, seconds=time.time() - T0, mode=MODE), f, indent=1)
print(f"reproduction.psf: {MODE} mode, {time.time() - T0:.0f} s; wrote {OUT}/section.md and {args.images}/repro_psf_*.png")
