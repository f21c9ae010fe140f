#!/usr/bin/env python3
"""Why the rotating patch's reconstructed energy E(psi) falls faster than the Fourier cone predicts
(the thesis, Sec. 5.5, Fig. 5.7; issue 14): the gap decomposed by experiment, one cause at a time.

The layout of scripts/visibility_experiment.sh: a 0.2 m square patch at (0, 0, 0.8) m rotated about
the vertical axis by psi, confocal 48 x 48 on a 1 m wall, 16 ps bins, 66 ps jitter. For every psi:
  1. the cone's prediction (`nlos analyze visibility` without --volumes), at the sweep's steps and
     at the band the reconstructions are scored in;
  2. SYNTHETIC captures of the rotated patch straight from the measurement equation (the patch a
     dense lattice of point scatterers, H = sum a delta(t - 2r) / r^4, the pulse the renderer's
     jitter), then with the Lambertian cosines at the wall, at the patch, at both (the rendered
     measurement equation, docs/design.md), then the path-traced captures themselves (`nlos render`,
     the configs of visibility_experiment.sh);
  3. each reconstructed with lct, fbp and rsd, and (lct, fbp) with the wall sampled 24 x 24 and
     96 x 96;
  4. other factors: the sweep's step (linear interpolation of psi_1/2), the band, the score's
     window on a perfect (rasterised) patch, the patch's size, LCT's regulariser, the falloff
     compensation, the rendering's sampling noise.
Every curve is E(psi)/E(0) scored by `nlos analyze visibility --volumes` (the energy of the
Hann-tapered box of half-side 0.15 m around the patch's centre in the spatial band 10-25 cycles/m).

Usage (the nlos Python module must be importable: PYTHONPATH=<build>/python, or it is looked for in
the folder `python` beside --nlos):
    /usr/bin/python3 -m reproduction.visibility --nlos PATH/nlos --out out/figures/visibility [--quick|--full]
Writes docs/images/repro_visibility_*.png and OUT/section.md (copied to docs/reproduction_visibility.md).

Run time on the 2-core development VM (shared): --quick (psi every 5 deg, 13 angles) 209 s at load average 5.5 (about 100 s of it the
reconstructions, 57 s the scoring);
--full (psi every 2.5 deg, 25 angles; renders at 4096 paths a point beside 1024; the patch's point
lattice at 2.5 mm beside 5 mm) 503 s at load average 5.5. The fragment's first line records each run's time.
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
T0 = time.time()
ap = common.parser(__doc__.split("\n")[0], out_default="out/figures/visibility")
ap.add_argument("--images", default=common.IMAGES)
ap.add_argument("--report-only", action="store_true", help="redraw the figures and the fragment from OUT/results.json")
args = common.parse(ap)
FULL = args.full
MODE = args.mode
OUT = os.path.abspath(args.out)
VOLS = os.path.join(OUT, "vols")
for d in (OUT, VOLS, args.images):
    os.makedirs(d, exist_ok=True)

nlos = common.import_nlos("reproduction.visibility", args.nlos, prefer_beside=True, estimate_plans=True)
page = common.Page("reproduction.visibility", args.nlos, ("synthesis", "render", "reconstruction", "scoring"))
timers, tick, fail, cli = page.timers, page.tick, page.fail, page.cli


# ---------------------------------------------------------------------------------------------
# The experiment's layout (scripts/visibility_experiment.sh).
C = 299792458.0
P = np.array([0.0, 0.0, 0.8])  # patch centre
SIZE = 0.2  # patch side
APERTURE = 1.0
WALL_N = 48
DT = 16e-12 * C  # bin width, metres of path
NT = 512
JITTER = 66e-12 * C  # FWHM of the pulse (the sensor's jitter), metres of path
ALBEDO_W = ALBEDO_P = 0.8  # the renderer's wall and the patch (nlos scene patch: base colour 0.8)
SPP = 1024
STEP = 2.5 if FULL else 5.0
PSI = [float(x) for x in np.arange(0, 60 + 1e-9, STEP)]
PT_SPACING = 0.005  # spacing of the point scatterers sampling the patch
BOX = 0.75 * SIZE  # the scored box's half-side (the CLI's default)
BAND = (10.0, 25.0)  # scored spatial band, cycles/m (the CLI's default)
VOLUME = dict(z_min=0.65, z_max=0.95, voxel_z=0.01)  # as visibility_experiment.sh
LATERAL = dict(x_min=-0.15, x_max=0.15, y_min=-0.15, y_max=0.15, voxel=0.01)
METHODS = ["lct", "fbp", "rsd"]
COMMON = dict(background="none", quiet=True)
LAYOUT = dict(layout="confocal", aperture=[APERTURE, APERTURE], grid=[WALL_N, WALL_N])


def patch_frame(psi):
    """(t1, t2, n) of the patch turned by psi about +y as `nlos scene patch --yaw psi` turns it:
    the normal (-sin psi, 0, -cos psi) faces the wall at psi = 0."""
    a = np.radians(psi)
    return (np.array([np.cos(a), 0.0, -np.sin(a)]), np.array([0.0, 1.0, 0.0]),
            np.array([-np.sin(a), 0.0, -np.cos(a)]))


def patch_points(psi, size=SIZE, spacing=PT_SPACING):
    """(positions (M, 3), area per point, normal): the patch as a lattice of cell centres."""
    t1, t2, n = patch_frame(psi)
    m = max(1, int(round(size / spacing)))
    step = size / m
    c = -0.5 * size + (np.arange(m) + 0.5) * step
    a, b = np.meshgrid(c, c, indexing="ij")
    pts = P[None, :] + a.reshape(-1, 1) * t1[None, :] + b.reshape(-1, 1) * t2[None, :]
    return pts, step * step, n


def synth_H(psi, variants, wall_n=WALL_N, size=SIZE, spacing=PT_SPACING):
    """Confocal captures (NT, n, n) of the rotated patch from the measurement equation, one per
    variant (wall_cos, patch_cos, falloff): H(x, t) = sum_y a G(x, y) F(r) delta(t - 2r),
    r = |x - y|, F = 1/r^4 (falloff) or 1, G = 1, or the cosines at the wall (z_y / r)^2 (laser
    and sensor spot) and at the patch (n . (x - y) / r)^2 (in and out), each delta a Gaussian
    pulse of the jitter's FWHM, integrated over each bin. Constant factors (albedos / pi) are left
    out: E(psi)/E(0) does not see them. Linear splat into 4 sub-bins per bin, the Gaussian
    convolved in on the sub-bins (FFT over the block's occupied window), summed back to bins."""
    t = time.time()
    pts, area, n = patch_points(psi, size, spacing)
    _, grid = pc.wall_lattice(wall_n, APERTURE / wall_n)
    wall = grid.reshape(-1, 3)
    sub = 4
    ntf = NT * sub
    dtf = DT / sub
    sig = JITTER / (2 * np.sqrt(2 * np.log(2)))
    pad = int(np.ceil(6 * sig / dtf))
    outs = [np.zeros((wall.shape[0], NT)) for _ in variants]
    blk = 256
    for s in range(0, wall.shape[0], blk):
        xw = wall[s:s + blk]
        B = xw.shape[0]
        d = xw[None, :, :] - pts[:, None, :]  # (M, B, 3): patch -> wall
        r = np.linalg.norm(d, axis=-1)
        u = 2 * r / dtf - 0.5  # fine-bin centres at (j + 1/2) dtf (t_start = 0)
        j0 = np.floor(u).astype(np.int64)
        f = u - j0
        lo = max(0, (int(j0.min()) - pad) // sub * sub)
        hi = int(j0.max()) + 2 + pad
        hi = lo + -(-(hi - lo) // sub) * sub
        if hi > ntf:
            fail("synthetic patch beyond the time window")
        nw = hi - lo
        L = 1 << int(np.ceil(np.log2(nw + 2 * pad)))  # zero-padded: the circular convolution does not wrap
        k = np.arange(L)
        kern = np.exp(-0.5 * (np.minimum(k, L - k) * dtf / sig) ** 2)  # centred on lag 0
        kf = np.fft.rfft(kern / kern.sum())
        col = np.broadcast_to(np.arange(B)[None, :], r.shape)
        i0 = (col * nw + (j0 - lo)).ravel()
        cosw = (pts[:, None, 2] / r) ** 2
        cosp = (np.einsum("mbk,k->mb", d, n) / r) ** 2
        for out, (wall_cos, patch_cos, falloff) in zip(outs, variants):
            w = np.full(r.shape, area)
            if falloff:
                w = w / r**4
            if wall_cos:
                w = w * cosw
            if patch_cos:
                w = w * cosp
            acc = np.bincount(i0, ((1 - f) * w).ravel(), minlength=B * nw)
            acc += np.bincount(i0 + 1, (f * w).ravel(), minlength=B * nw)
            conv = np.fft.irfft(np.fft.rfft(acc.reshape(B, nw), n=L, axis=1) * kf, n=L, axis=1)[:, :nw]
            out[s:s + B, lo // sub:hi // sub] = conv.reshape(B, nw // sub, sub).sum(axis=2)
    Hs = [out.T.reshape(NT, wall_n, wall_n).astype(np.float32) for out in outs]
    tick("synthesis", t)
    return Hs, grid


def render_patch(psi, spp, seed=1):
    """The path-traced capture of visibility_experiment.sh (its config, `spp` paths a point)."""
    t = time.time()
    scene = os.path.join(OUT, f"patch{psi:g}.gltf")
    cli("scene", "patch", "--width", SIZE, "--height", SIZE, "--center", "0,0,0.8", "--yaw", f"{psi:g}", "-o", scene)
    cfg = {"scene": scene,
           "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [1, 1],
                          "albedo": ALBEDO_W},
           "scan": {"type": "confocal", "sensor_grid": [WALL_N, WALL_N]},
           "time": {"bins": NT, "bin_width_ps": 16, "start_ps": 0},
           "render": {"samples_per_point": spp, "max_bounces": 3, "seed": seed},
           "sensor": {"jitter_fwhm_ps": 66}}
    cap = nlos.render(cfg)
    tick("render", t)
    return cap


_templates = {}


def capture_of(H, grid, wall_n):
    """A Capture holding H on the wall lattice (a tal file written once per lattice, then copied)."""
    if wall_n not in _templates:
        path = os.path.join(OUT, f"template_{wall_n}.h5")
        pc.write_capture(path, np.zeros((NT, wall_n, wall_n), np.float32), grid, DT, 0.0)
        _templates[wall_n] = nlos.read_capture(path)
    c = _templates[wall_n].copy()
    c.H[...] = H
    return c


def recon(cap, method, **kw):
    t = time.time()
    prm = dict(COMMON)
    prm.update(VOLUME)
    if method != "rsd":
        prm.update(LATERAL)
    prm.update(kw)
    v = nlos.recon(cap, method, **prm)
    tick("reconstruction", t)
    return v


def psi_half(psi, rel):
    """The first crossing of 0.5, linearly interpolated (analysis/visibility.cpp's finish_curve)."""
    for i in range(1, len(rel)):
        if rel[i] <= 0.5:
            r0, r1 = rel[i - 1], rel[i]
            t = 0.0 if r0 == r1 else (r0 - 0.5) / (r0 - r1)
            return psi[i - 1] + t * (psi[i] - psi[i - 1])
    return float("nan")


def nan_if_missing(x):
    return float("nan") if x is None or (isinstance(x, (int, float)) and x < 0) else float(x)


# MAIN ----------------------------------------------------------------------------------------
def compute():
    """Every capture, reconstruction and score; returns what OUT/results.json holds."""
    global cone_half_x
    # 1. The cone's prediction: at the sweep's steps with the CLI's default band (what
    # visibility_experiment.sh prints), at 1 deg steps, and at the band the reconstructions are scored
    # in (spatial 10-25 cycles/m = path 5-12.5 for confocal; a 0.5 m window so that the shell holds
    # enough FFT bins), and for a 0.1 m patch.
    t = time.time()
    FINE = [float(x) for x in np.arange(0, 60.1, 1.0)]
    TEN = [0.0, 10, 20, 30, 40, 50, 60]
    pred = {}
    pred_args = dict(point=list(P), **LAYOUT)
    for key, kw, ps in (("ten", {}, TEN), ("sweep", {}, PSI), ("fine", {}, FINE),
                        ("fine_lowband", dict(band=[BAND[0] / 2, BAND[1] / 2], window=0.5, n=96), FINE),
                        ("fine_small", dict(size=0.1), FINE),
                        ("fine_small_lowband", dict(size=0.1, band=[BAND[0] / 2, BAND[1] / 2], window=0.5, n=96), FINE)):
        j = nlos.analyze.visibility(psi=ps, size=kw.pop("size", SIZE), **pred_args, **kw)
        pred[key] = dict(psi=list(ps), rel=[float(x) for x in j["predicted"]["relative"]],
                         half=nan_if_missing(j["predicted"]["psi_half_deg"]))
        if key == "sweep":
            cone_half_x = float(j["cone_half_angle_x_deg"])
    timers["prediction"] = time.time() - t
    print("prediction psi_1/2: " + ", ".join(f"{k} {v['half']:.2f}" for k, v in pred.items()), flush=True)

    # 2-4. Captures per angle, reconstructions per method and variant. Each run's volumes are written
    # to OUT/vols and scored together by `analyze visibility --volumes` below.
    VARIANTS48 = {"ideal": (False, False, True), "wall_cos": (True, False, True), "patch_cos": (False, True, True),
                  "both_cos": (True, True, True), "no_falloff": (False, False, False)}
    runs = {}  # (label) -> dict(files=[...], size=..., info=[...])


    def add(label, vol, psi, size=SIZE):
        path = os.path.join(VOLS, f"{label}_{psi:g}.h5")
        vol.write(path)
        r = runs.setdefault(label, dict(files=[], size=size, snr=[]))
        r["files"].append(path)
        if "snr" in vol.info:
            r["snr"].append(vol.info["snr"])


    render_check = []
    WAVELENGTH = 4.0 / WALL_N  # rsd's default at 48 x 48 (4 wall spacings), kept for the other lattices
    for psi in PSI:
        Hs, grid = synth_H(psi, list(VARIANTS48.values()))
        caps = {k: capture_of(H, grid, WALL_N) for k, H in zip(VARIANTS48, Hs)}
        for k in ("ideal", "wall_cos", "patch_cos", "both_cos"):
            for m in METHODS:
                add(f"{k}_{m}", recon(caps[k], m), psi)
        add("ideal_bp", recon(caps["ideal"], "bp"), psi)  # fbp without its Laplacian
        add("no_falloff_rsd", recon(caps["no_falloff"], "rsd"), psi)
        for m in ("lct", "fbp"):
            add(f"ideal_nocomp_{m}", recon(caps["ideal"], m, compensate_falloff=False), psi)
        rc = render_patch(psi, SPP)
        # The renderer against the synthetic capture with both cosines (times the albedos / pi).
        k3 = (ALBEDO_W / np.pi) ** 2 * (ALBEDO_P / np.pi)
        Hb = np.asarray(Hs[3], dtype=np.float64) * k3
        Hr = np.asarray(rc.H, dtype=np.float64)
        render_check.append(dict(psi=psi, sum_ratio=float(Hr.sum() / Hb.sum()),
                                 rel_l2=float(np.linalg.norm(Hr - Hb) / np.linalg.norm(Hb))))
        for m in METHODS:
            add(f"rendered_{m}", recon(rc, m), psi)
        for snr in (0.1, 0.8):
            add(f"rendered_lct_snr{snr:g}", recon(rc, "lct", snr=snr), psi)
        for snr in (0.01, 0.1, 0.8, 1000.0):
            add(f"ideal_lct_snr{snr:g}", recon(caps["ideal"], "lct", snr=snr), psi)
        if FULL:
            rc4 = render_patch(psi, 4096)
            for m in METHODS:
                add(f"rendered4096_{m}", recon(rc4, m), psi)
            Hf, _ = synth_H(psi, [(False, False, True)], spacing=PT_SPACING / 2)
            cf = capture_of(Hf[0], grid, WALL_N)
            for m in METHODS:
                add(f"ideal_fine_{m}", recon(cf, m), psi)
        del caps, Hs
        # The wall's sampling: 24 x 24 and 96 x 96 points on the same 1 m aperture (ideal captures).
        for n_w in (24, 96):
            H, gw = synth_H(psi, [(False, False, True)], wall_n=n_w)
            cw = capture_of(H[0], gw, n_w)
            for m in ("lct", "fbp"):
                add(f"ideal_wall{n_w}_{m}", recon(cw, m), psi)
            if n_w == 96:  # rsd on the wall lattice: 1 cm laterally, its wavelength as at 48 x 48
                add(f"ideal_wall{n_w}_rsd", recon(cw, "rsd", wavelength=WAVELENGTH), psi)
        # The patch's size: 0.1 m.
        H, _ = synth_H(psi, [(False, False, True)], size=0.1)
        cs = capture_of(H[0], grid, WALL_N)
        for m in METHODS:
            add(f"ideal_small_{m}", recon(cs, m), psi, size=0.1)
        print(f"psi {psi:g} done ({time.time() - T0:.0f} s)", flush=True)

    # A perfect reconstruction: the patch itself rasterised on lct's grid (a Gaussian sheet of 5 mm
    # sigma, its edges antialiased over a voxel), scored the same way: what the box, its taper and the
    # band do to E(psi) with no measurement at all.
    proto = nlos.read_volume(runs["ideal_lct"]["files"][0])
    X, Y, Z = np.meshgrid(proto.x, proto.y, proto.z, indexing="ij")
    V = np.stack([X - P[0], Y - P[1], Z - P[2]], axis=-1)
    for psi in PSI:
        t1, t2, n = patch_frame(psi)
        h, a, b = V @ n, V @ t1, V @ t2
        edge = lambda q: np.clip((0.5 * SIZE - np.abs(q)) / 0.01 + 0.5, 0, 1)  # noqa: E731
        proto.data[...] = (np.exp(-0.5 * (h / 0.005) ** 2) * edge(a) * edge(b)).astype(np.float32)
        add("raster", proto, psi)

    # Score every run with the CLI's scorer.
    t = time.time()
    res = {}
    for label, r in runs.items():
        if len(r["files"]) != len(PSI):
            fail(f"{label}: {len(r['files'])} volumes for {len(PSI)} angles")
        j = nlos.analyze.visibility(psi=PSI, size=r["size"], volumes=r["files"], **pred_args)
        rel = [float(x) for x in j["volumes"]["relative"]]
        half = nan_if_missing(j["volumes"]["psi_half_deg"])
        if not np.isnan(half) and abs(half - psi_half(PSI, rel)) > 1e-6:
            fail(f"{label}: psi_1/2 {half} from the CLI, {psi_half(PSI, rel)} here")
        tot = np.asarray(j["volumes"]["total_energy"], dtype=float)
        res[label] = dict(rel=rel, half=half, total_rel=[float(x) for x in tot / tot[0]],
                          half_ten=psi_half(TEN, [rel[PSI.index(p)] for p in TEN]),
                          snr=r["snr"], energy0=float(j["volumes"]["energy"][0]))
    timers["scoring"] = time.time() - t
    return dict(mode=MODE, psi=PSI, prediction=pred, cone_half_angle_x_deg=cone_half_x, results=res,
                render_check=render_check, timers=timers)


RESULTS = os.path.join(OUT, "results.json")
if args.report_only:
    R = json.load(open(RESULTS))
    if R["mode"] != MODE:
        fail(f"{RESULTS} holds a {R['mode']} run, not {MODE}")
else:
    R = compute()
    R["run_time_s"] = time.time() - T0
    json.dump(R, open(RESULTS, "w"), indent=1)
res, pred = R["results"], R["prediction"]
for label, r in res.items():
    print(f"{label:28s} psi_1/2 {r['half']:6.2f}  (10-deg steps {r['half_ten']:6.2f})", flush=True)

# ---------------------------------------------------------------------------------------------
# The figures.
DPI = 72
PS = np.asarray(R["psi"])


def save(fig, name):
    return common.save_figure(fig, args.images, name, DPI)


def h(label):
    return res[label]["half"]


fig, axs = plt.subplots(1, 3, figsize=(15, 4.6), sharey=True)
for ax, m in zip(axs, METHODS):
    ax.plot(pred["fine"]["psi"], pred["fine"]["rel"], "k-", lw=2, label=f"cone, path band 20-45 /m (ψ½ {pred['fine']['half']:.1f}°)")
    ax.plot(pred["fine_lowband"]["psi"], pred["fine_lowband"]["rel"], "k:", lw=1.5,
            label=f"cone, the scored band (ψ½ {pred['fine_lowband']['half']:.1f}°)")
    curves = [("raster", "0.6", "--", "perfect patch (rasterised)")]
    if m == "rsd":
        curves.append(("no_falloff_rsd", "C4", "-", "points, no 1/r⁴"))
    if m == "fbp":
        curves.append(("ideal_bp", "C8", "-", "points, 1/r⁴, bp (no Laplacian)"))
    curves += [(f"ideal_{m}", "C0", "-", "points, 1/r⁴, no cosines"),
               (f"patch_cos_{m}", "C2", "--", "+ cosines at the patch"),
               (f"wall_cos_{m}", "C1", "--", "+ cosines at the wall"),
               (f"both_cos_{m}", "C3", "-", "+ both (the measurement equation)"),
               (f"rendered_{m}", "C3", "o", "rendered (nlos render)")]
    for lab, col, ls, name in curves:
        hh = h(lab)
        tag = f" (ψ½ {hh:.1f}°)" if np.isfinite(hh) else ""
        if ls == "o":
            ax.plot(PS, res[lab]["rel"], "o", color=col, mfc="none", label=name + tag)
        else:
            ax.plot(PS, res[lab]["rel"], ls, color=col, label=name + tag)
    ax.axhline(0.5, color="0.8", lw=0.8)
    ax.set_title(m)
    ax.set_xlabel("ψ (deg)")
    ax.set_xlim(0, 60)
    ax.set_ylim(0, 1.15)
    ax.legend(fontsize=6.5, loc="center right", framealpha=0.9)
axs[0].set_ylabel("E(ψ) / E(0)")
fig.suptitle("The rotating 0.2 m patch at 0.8 m, confocal 48 × 48 on a 1 m wall: one cause at a time", fontsize=10)
fig.tight_layout()
IMG_CURVES = save(fig, "repro_visibility_curves.png")

# psi_1/2 of every run, one row per run.
rows = [("cone, 10° steps (as README)", pred["ten"]["half"], "k"), ("cone, 1° steps", pred["fine"]["half"], "k"),
        ("cone, the scored band", pred["fine_lowband"]["half"], "k"), ("cone, 0.1 m patch", pred["fine_small"]["half"], "k")]
for m, col in zip(METHODS + ["bp"], ["C0", "C1", "C2", "C8"]):
    for lab in [f"ideal_{m}", f"patch_cos_{m}", f"wall_cos_{m}", f"both_cos_{m}", f"rendered_{m}",
                f"rendered4096_{m}", f"ideal_fine_{m}", f"ideal_wall24_{m}", f"ideal_wall96_{m}", f"ideal_small_{m}",
                f"ideal_nocomp_{m}", f"no_falloff_{m}", f"ideal_{m}_snr0.01", f"ideal_{m}_snr0.1", f"ideal_{m}_snr0.8",
                f"ideal_{m}_snr1000",
                f"rendered_{m}_snr0.1", f"rendered_{m}_snr0.8"]:
        if lab in res:
            rows.append((lab, h(lab), col))
fig, ax = plt.subplots(figsize=(7, 0.22 * len(rows) + 1))
y = np.arange(len(rows))[::-1]
ax.scatter([r[1] for r in rows], y, c=[r[2] for r in rows])
ax.set_yticks(y)
ax.set_yticklabels([r[0] for r in rows], fontsize=7)
ax.axvline(pred["fine"]["half"], color="k", lw=0.8)
ax.set_xlabel("ψ½ (deg)")
ax.set_title("ψ½ of every run (the vertical line: the cone at 1° steps)", fontsize=9)
ax.grid(axis="x", color="0.9")
fig.tight_layout()
IMG_HALF = save(fig, "repro_visibility_half.png")

# ---------------------------------------------------------------------------------------------
# The fragment.
cmd = f"/usr/bin/python3 -m reproduction.visibility --nlos PATH/nlos --out {args.out} --{MODE}"


def f1(x):
    return "—" if x is None or not np.isfinite(x) else f"{x:.1f}"


def at(lab, psi):
    return res[lab]["rel"][list(PS).index(psi)]


cf = pred["fine"]["half"]
L = []
L.append(f"<!-- generated by reproduction/visibility.py --{MODE} in {R['run_time_s']:.0f} s -->")
L.append("")
L.append("## Fig. 5.7 — why the rotating patch fades before the cone says (issue 14)")
L.append("")
L.append(f"![E(psi)/E(0) per method and cause]({IMG_CURVES})")
L.append("")
L.append(f"![psi_1/2 of every run]({IMG_HALF})")
L.append("")
L.append(f"**Computed:** `{cmd}`. The layout of `scripts/visibility_experiment.sh`: a 0.2 m patch at "
         "(0, 0, 0.8) m turned about the vertical axis by ψ, confocal 48 × 48 on a 1 m wall, 512 bins of 16 ps, "
         f"66 ps jitter; ψ = 0…60° in {STEP:g}° steps. Each curve changes one thing. Synthetic captures come straight from "
         "the measurement equation (docs/design.md), the patch a lattice of point scatterers 5 mm apart "
         "(H = Σ a δ(t − 2r)/r⁴, the jitter's Gaussian, bins integrated), then with the Lambertian cosines at the patch "
         "(n·(x − y)/r, in and out) and at the wall ((z_y/r)², laser and sensor spot), then both, then the path-traced "
         f"captures (`nlos render`, {SPP} paths a point). Every volume (lct and fbp on 1 cm voxels over ±0.15 m, rsd on the "
         "wall lattice; z 0.65–0.95 m in 1 cm steps, `--background none`) is scored by `nlos analyze visibility --volumes` "
         "(energy of the Hann-tapered box of half-side 0.15 m in the spatial band 10–25 cycles/m). ψ½ is where "
         "E(ψ)/E(0) first falls to one half, linear between the sweep's angles (analysis/visibility.cpp).")
L.append("")
rc = R["render_check"]
L.append("**The renderer against the measurement equation:** the path-traced capture divided by the synthetic one with both "
         f"cosines (times (ρ_w/π)² ρ/π): total {min(r['sum_ratio'] for r in rc):.4f}–{max(r['sum_ratio'] for r in rc):.4f}, "
         f"relative L2 difference {min(r['rel_l2'] for r in rc):.3f}–{max(r['rel_l2'] for r in rc):.3f} (Monte Carlo noise) "
         "over the angles.")
L.append("")
L.append("| run | lct ψ½ | fbp ψ½ | rsd ψ½ | bp ψ½ |")
L.append("|---|---|---|---|---|")


def row(name, pattern):
    cells = []
    for m in METHODS + ["bp"]:
        lab = pattern.format(m=m)
        cells.append(f1(h(lab)) if lab in res else "")
    L.append(f"| {name} | " + " | ".join(cells) + " |")


row("points, 1/r⁴, no cosines", "ideal_{m}")
row("+ cosines at the patch", "patch_cos_{m}")
row("+ cosines at the wall", "wall_cos_{m}")
row("+ both (the measurement equation)", "both_cos_{m}")
row(f"rendered, {SPP} paths a point", "rendered_{m}")
if FULL:
    row("rendered, 4096 paths a point", "rendered4096_{m}")
    row("points 2.5 mm apart (no cosines)", "ideal_fine_{m}")
row("rendered, scored at 10° steps only", "__none__")
L[-1] = "| rendered, the same volumes scored at 10° steps | " + " | ".join(
    f1(res[f"rendered_{m}"]["half_ten"]) for m in METHODS) + " | |"
row("no cosines, wall 24 × 24", "ideal_wall24_{m}")
row("no cosines, wall 96 × 96", "ideal_wall96_{m}")
row("no cosines, a 0.1 m patch", "ideal_small_{m}")
row("no cosines, falloff not compensated (lct, fbp)", "ideal_nocomp_{m}")
row("no cosines, no 1/r⁴ in the data (rsd)", "no_falloff_{m}")
row("no cosines, lct --snr 0.01", "ideal_{m}_snr0.01")
row("no cosines, lct --snr 0.1", "ideal_{m}_snr0.1")
row("no cosines, lct --snr 0.8", "ideal_{m}_snr0.8")
row("no cosines, lct --snr 1000", "ideal_{m}_snr1000")
row("rendered, lct --snr 0.1", "rendered_{m}_snr0.1")
row("rendered, lct --snr 0.8", "rendered_{m}_snr0.8")
L.append("")
L.append("| the cone's prediction | ψ½ |")
L.append("|---|---|")
L.append(f"| 10° steps (the README's 33.2°), path band 20–45 cycles/m | {f1(pred['ten']['half'])} |")
L.append(f"| {STEP:g}° steps (this sweep) | {f1(pred['sweep']['half'])} |")
L.append(f"| 1° steps | {f1(cf)} |")
L.append(f"| 1° steps, path band 5–12.5 cycles/m (= the scored spatial 10–25), 0.5 m window | {f1(pred['fine_lowband']['half'])} |")
L.append(f"| 1° steps, a 0.1 m patch | {f1(pred['fine_small']['half'])} |")
L.append(f"| 1° steps, a 0.1 m patch, the scored band | {f1(pred['fine_small_lowband']['half'])} |")
L.append(f"| the cone's half-angle along x at the patch's centre | {R['cone_half_angle_x_deg']:.1f} |")
L.append("")
rr = res["raster"]["rel"]
L.append(f"A perfect reconstruction (the patch rasterised on lct's grid, scored the same way) keeps E(ψ)/E(0) within "
         f"{min(rr):.2f}–{max(rr):.2f} over the sweep and never halves: the box, its taper and the band do not make the patch fade.")
L.append("")

# Ratios that explain the cosine and falloff steps.
sel = [p for p in (10.0, 20.0, 25.0, 30.0) if p in list(PS)]
L.append("Ratios at fixed ψ (E(ψ)/E(0) of one run over another), beside powers of cos ψ:")
L.append("")
L.append("| ψ | both cosines / none, lct | fbp | rsd | cos² ψ | cos⁴ ψ | rsd: 1/r⁴ / none | cos⁸ ψ |")
L.append("|---|---|---|---|---|---|---|---|")
for p in sel:
    c = np.cos(np.radians(p))
    L.append(f"| {p:g} | " + " | ".join(f"{at(f'both_cos_{m}', p) / at(f'ideal_{m}', p):.3f}" for m in METHODS) +
             f" | {c**2:.3f} | {c**4:.3f} | {at('ideal_rsd', p) / at('no_falloff_rsd', p):.3f} | {c**8:.3f} |")
L.append("")

# The decomposition, per method: from the README's prediction to the rendered reconstruction.
L.append("**The gap, decomposed** (degrees of ψ½; each step the change from the row before):")
L.append("")
L.append("| step | lct | fbp | rsd |")
L.append("|---|---|---|---|")
ten = pred["ten"]["half"]
L.append(f"| the README's prediction (cone, 10° steps) | {ten:.1f} | {ten:.1f} | {ten:.1f} |")
L.append(f"| the prediction's step (10° → 1°) | {cf - ten:+.1f} | {cf - ten:+.1f} | {cf - ten:+.1f} |")
lb = pred["fine_lowband"]["half"]
L.append(f"| the band (prediction in the scored band) | {lb - cf:+.1f} | {lb - cf:+.1f} | {lb - cf:+.1f} |")
L.append("| the reconstruction of falloff-only data (method, sampling, discretisation) | " + " | ".join(
    f"{h(f'ideal_{m}') - lb:+.1f}" for m in METHODS) + " |")
L.append("| of which, rsd: the uncompensated 1/r⁴ (no_falloff → ideal) | | | " + f"{h('ideal_rsd') - h('no_falloff_rsd'):+.1f} |")
L.append("| the cosines at the patch | " + " | ".join(f"{h(f'patch_cos_{m}') - h(f'ideal_{m}'):+.1f}" for m in METHODS) + " |")
L.append("| the cosines at the wall (with the patch's) | " + " | ".join(
    f"{h(f'both_cos_{m}') - h(f'patch_cos_{m}'):+.1f}" for m in METHODS) + " |")
L.append("| the renderer (rendered − measurement equation) | " + " | ".join(
    f"{h(f'rendered_{m}') - h(f'both_cos_{m}'):+.1f}" for m in METHODS) + " |")
L.append("| **rendered, this sweep** | " + " | ".join(f"**{h(f'rendered_{m}'):.1f}**" for m in METHODS) + " |")
L.append("| the rendered curve's own step (this sweep → 10°) | " + " | ".join(
    f"{res[f'rendered_{m}']['half_ten'] - h(f'rendered_{m}'):+.1f}" for m in METHODS) + " |")
L.append("")
SECTION_END = len(L)
d_step = cf - ten
d_cos = {m: h(f"both_cos_{m}") - h(f"patch_cos_{m}") for m in METHODS}
d_pcos = {m: h(f"patch_cos_{m}") - h(f"ideal_{m}") for m in METHODS}
d_rend = {m: h(f"rendered_{m}") - h(f"both_cos_{m}") for m in METHODS}
d_meth = {m: h(f"ideal_{m}") - lb for m in METHODS}
snrs = [h(f"ideal_lct_snr{s}") for s in ("0.01", "0.1", "0.8", "1000")]


def claim(ok, what):
    """The fragment's wording rests on these; a run where one fails must not print it."""
    if not ok:
        fail(f"the text's claim no longer holds: {what}; rewrite the fragment")


claim(abs(lb - cf) < 1.0, "the scored band moves the cone's psi_1/2 by less than 1 deg")
claim(min(rr) > 0.5, "the rasterised patch never halves")
claim(all(abs(d_pcos[m]) < 0.5 for m in METHODS), "the patch's cosines move psi_1/2 by less than 0.5 deg")
claim(all(abs(d_rend[m]) < 0.5 for m in METHODS), "the renderer moves psi_1/2 by less than 0.5 deg")
claim(all(d_cos[m] < -1.0 and d_cos[m] < -2 * abs(d_pcos[m]) for m in METHODS), "the wall's cosines cost over 1 deg")
claim(max(snrs) - min(snrs) < 2.0, "lct's snr moves psi_1/2 by less than 2 deg")
claim(h("ideal_lct") < h("ideal_bp") - 1 and h("ideal_rsd") < h("no_falloff_rsd") - 1, "lct below bp, rsd's falloff costs")
for m in METHODS:
    c2, c4 = [np.cos(np.radians(p)) ** k for k in (2, 4) for p in [sel[-1]]]
    claim(c4 - 0.05 <= at(f"both_cos_{m}", sel[-1]) / at(f"ideal_{m}", sel[-1]) <= c2 + 0.05,
          f"the cosine ratio of {m} at {sel[-1]:g} deg lies between cos^4 and cos^2")
L.append("**The thesis:** the patch is resolved facing the aperture and disappears as it rotates and its normals point "
         "past the aperture (Sec. 5.5, Fig. 5.7); it gives no angle or energy. The claim holds for every run here; the "
         "question is only why the measured ψ½ lies below the cone's.")
L.append("")
L.append("**Ours, cause by cause:**")
L.append("")
L.append(f"- *The prediction's own sampling* ({d_step:+.1f}°): the cone's E(ψ)/E(0) is nearly a step at the cone's edge "
         f"(half-angle {R['cone_half_angle_x_deg']:.1f}° along x), {pred['ten']['rel'][3]:.3f} at 30° and "
         f"{pred['ten']['rel'][4]:.3f} at 40°; interpolating linearly across that 10° step puts ψ½ at {ten:.1f}°, while "
         f"1° steps give {cf:.1f}°. The README's 33.2° overstates the cone by that much.")
L.append(f"- *The band* ({lb - cf:+.1f}°): predicted in the band the volumes are scored in (spatial 10–25 cycles/m, "
         "where the 0.2 m patch's spectral lobe is wide) the curve falls more gently "
         f"({pred['fine_lowband']['rel'][25]:.2f} at 25°, {pred['fine_lowband']['rel'][35]:.2f} at 35°) but crosses one "
         f"half within {abs(lb - cf):.1f}° of the same place. A 0.1 m patch: {f1(pred['fine_small']['half'])}° (20–45 band), "
         f"{f1(pred['fine_small_lowband']['half'])}° (scored band); reconstructed, the smaller patch moves ψ½ by " +
         ", ".join(f"{h(f'ideal_small_{m}') - h(f'ideal_{m}'):+.1f}° ({m})" for m in METHODS) + ".")
L.append(f"- *The score* (none): a perfect reconstruction keeps {min(rr):.2f}–{max(rr):.2f} of its energy at every angle.")
L.append("- *The method, on data with the falloff only* (" + ", ".join(f"{m} {d_meth[m]:+.1f}°" for m in METHODS) +
         f"): fbp reconstructs the ideal patch close to the cone ({h('ideal_fbp'):.1f}°); plain bp gives "
         f"{h('ideal_bp'):.1f}° (fbp's Laplacian weights the shell's high frequencies, where the lobe is narrow and the "
         f"fall sharper). lct gives {h('ideal_lct'):.1f}° and its Wiener regulariser is not the reason: --snr 0.01, 0.1, "
         f"0.8, 1000 give {', '.join(f1(x) for x in snrs)}° (auto: {h('ideal_lct'):.1f}°). lct and the light-cone bp "
         "share the confocal cube, so the rest lies in lct's deconvolution itself; we did not isolate it further. rsd "
         f"gives {h('ideal_rsd'):.1f}°; rsd does not compensate the 1/r⁴ falloff (lct and fbp do, by default): on data "
         f"without it rsd reaches {h('no_falloff_rsd'):.1f}°, so the uncompensated falloff costs "
         f"{h('ideal_rsd') - h('no_falloff_rsd'):+.1f}° (its E ratio follows cos⁸ ψ up to about 15°: the amplitude "
         "cos⁴ θ / z⁴ of the wall points the patch's normal meets). Turning the compensation off costs lct "
         f"{h('ideal_nocomp_lct') - h('ideal_lct'):+.1f}° and fbp {h('ideal_nocomp_fbp') - h('ideal_fbp'):+.1f}°. The "
         "wall's sampling matters: 24 × 24 points " + ", ".join(
             f"{h(f'ideal_wall24_{m}') - h(f'ideal_{m}'):+.1f}° ({m})" for m in ("lct", "fbp")) + "; 96 × 96 " + ", ".join(
             f"{h(f'ideal_wall96_{m}') - h(f'ideal_{m}'):+.1f}° ({m})" for m in METHODS) + ".")
L.append("- *The cosines at the patch* (" + ", ".join(f"{m} {d_pcos[m]:+.1f}°" for m in METHODS) + "): next to nothing. "
         "The light that reconstructs the patch's face comes from the wall points its normals meet, and there the "
         "patch's cosine is 1.")
L.append("- *The cosines at the wall* (" + ", ".join(f"{m} {d_cos[m]:+.1f}°" for m in METHODS) + "): the largest "
         "measurement cause. The wall's two Lambertian cosines (z/r)² weaken the oblique wall points the turned patch "
         "sends its light to, and no method compensates them (the falloff compensation is r⁴ only); the ratio to the "
         "cosine-free curve lies between cos² ψ and cos⁴ ψ (table above). The cone counts every sampled direction alike.")
L.append("- *The renderer* (" + ", ".join(f"{m} {d_rend[m]:+.1f}°" for m in METHODS) + "): nothing beyond the "
         "measurement equation: the path tracer's capture equals the synthetic one with both cosines to "
         f"{max(abs(r['sum_ratio'] - 1) for r in rc):.1e} in total.")
L.append("- *The rendered curve's own step*: the same volumes scored at 10° steps give " + ", ".join(
    f"{res[f'rendered_{m}']['half_ten']:.1f}° ({m})" for m in METHODS) + ".")
L.append("")
L.append("**So:** from the README's 33.2° to the rendered fbp's " + f"{h('rendered_fbp'):.1f}°: {d_step:+.1f}° is the "
         f"prediction's coarse sweep, {d_meth['fbp'] + (lb - cf):+.1f}° the reconstruction (band and method), "
         f"{d_pcos['fbp'] + d_cos['fbp']:+.1f}° the Lambertian cosines (nearly all at the wall), {d_rend['fbp']:+.1f}° "
         f"the renderer. For lct ({h('rendered_lct'):.1f}°) the method's share is {d_meth['lct']:+.1f}° and the "
         f"cosines' {d_pcos['lct'] + d_cos['lct']:+.1f}°; for rsd ({h('rendered_rsd'):.1f}°) the uncompensated falloff "
         f"{h('ideal_rsd') - h('no_falloff_rsd'):+.1f}°, the rest of the method {h('no_falloff_rsd') - lb:+.1f}°, the "
         f"cosines {d_pcos['rsd'] + d_cos['rsd']:+.1f}°. The cone's ψ½ is the right angle for a reconstruction that "
         "weighs every sampled direction alike; the measurement's radiometry (cos² at the wall; 1/r⁴ where a method "
         "leaves it) and, for lct and rsd, the methods themselves weigh the aperture's edge less, and the patch fades "
         "that much earlier.")
L.append("")
L.append("**Numbers that differ from the README's:** the rendered volumes scored at `scripts/visibility_experiment.sh`'s "
         f"10° steps (its configs and recon options) give ψ½ {res['rendered_fbp']['half_ten']:.1f}° (fbp) and "
         f"{res['rendered_lct']['half_ten']:.1f}° (lct); the README records 29.9° and 24.6° from an earlier build "
         "(`NLOS=<this build> scripts/visibility_experiment.sh fbp|lct`, run by hand, printed the same as this script). lct's 24.6° is what --snr 0.1 (its former default) gives: {res['rendered_lct_snr0.1']['half_ten']:.1f}° "
         "at 10° steps here.")
L.append("")
tm = R["timers"]
L.append(f"Run time: {R['run_time_s']:.0f} s ({MODE}; synthesis {tm['synthesis']:.0f} s, render {tm['render']:.0f} s, "
         f"reconstruction {tm['reconstruction']:.0f} s, scoring {tm['scoring']:.0f} s).")
L.append("")
open(os.path.join(OUT, "section.md"), "w").write("\n".join(L))
print(f"wrote {os.path.join(OUT, 'section.md')}, {IMG_CURVES}, {IMG_HALF} ({time.time() - T0:.0f} s)")
