#!/usr/bin/env python3
"""Multibounce light shown to matter: scenes where the fourth and fifth bounces change the capture
and the reconstruction, the per-bounce captures and their reconstructions side by side, and the
renderer's orders 3-5 checked against an independent quadrature.

Scenes (glTF written here from quads; reproduction/multibounce_quadrature.py):
  corner  a concave 90-degree corner of two 0.5 m x 0.5 m Lambertian panels (albedo 0.9), apex 1 m
          from the wall, opening toward it;
  room    a room without its far wall (and without the near one, where the relay wall looks in):
          floor, ceiling and side walls 0.8 m x 0.6 m in section from z = 0.6 to 1.4 m, albedo 0.9,
          faces inward, and a 0.3 m target facing the wall at z = 1.1 m.
Each is rendered confocally on the default 2 m x 2 m relay wall (albedo 0.8; the wall is scene
geometry, so paths through it count from order 5) with `render.max_bounces` 5 and
`render.per_bounce`, the orders are reconstructed alone and summed (3, 4, 5, 3+4, 3+4+5) with rsd
and lct on one volume, and scored: energy per order, each order's reconstruction against order
3's, the sum against order 3 alone (volume change, SSIM of front views, depth changes, light
behind the scene), both against the ground truth (`nlos analyze metrics`).

The check: reproduction/multibounce_check.py's configuration (python/tests/test_render_multibounce.py's) (a corner with unequal
albedos, one laser spot, 2 x 2 sensors), rendered here through the CLI over 16 seeds, against the
quadrature's totals, mean path and per-bin histograms of orders 3, 4 and 5.

Usage: /usr/bin/python3 -m reproduction.multibounce --nlos PATH --out DIR [--quick|--full]
  --quick  32 x 32 scan points, 8192 paths a point, 64 ps bins: 49 s on the 2-core VM when it is
           otherwise idle, 100-140 s while other jobs kept the load at 4-7 (measured 2026-12-16)
  --full   64 x 64 scan points, 16384 paths a point, 32 ps bins: 192 s (same machine and day)
The independent check (16 renders of the pytest's configuration and the quadrature) is the same
in both modes, about 30 s of either.
Writes DIR (scratch), docs/images/repro_multibounce_*.png and DIR/section.md.
"""
import io
import json
import os
import shutil
import sys
import time

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reproduction import common  # noqa: E402
from reproduction import multibounce_check as tmb  # noqa: E402
from reproduction import multibounce_quadrature as mq  # noqa: E402
from reproduction.common import table  # noqa: E402

T0 = time.time()
ROOT = common.ROOT
ap = common.parser(__doc__.split("\n")[0])
ap.add_argument("--docs", default=common.DOCS)
args = common.parse(ap)
MODE = args.mode
NLOS = os.path.abspath(args.nlos)
OUT = os.path.abspath(args.out)
IMG = os.path.join(args.docs, "images")
os.makedirs(OUT, exist_ok=True)
os.makedirs(IMG, exist_ok=True)
DPI = common.DPI
if MODE == "quick":
    GRID, SPP, BIN_PS, BINS = 32, 8192, 64, 512
else:
    GRID, SPP, BIN_PS, BINS = 64, 16384, 32, 1024
Z_RANGE = (0.3, 2.3)
METHODS = ["rsd", "lct"]
INPUTS = [("3", (3,)), ("4", (4,)), ("5", (5,)), ("3+4", (3, 4)), ("3+4+5", (3, 4, 5))]
COMMANDS = []


def save_png(fig, path):
    """The figure as a 128-colour palette PNG (a third of the RGB file's size, no visible change)."""
    from PIL import Image

    buf = io.BytesIO()
    fig.savefig(buf, dpi=DPI, format="png")
    plt.close(fig)
    buf.seek(0)
    Image.open(buf).convert("RGB").quantize(colors=128).save(path, optimize=True)


def log(msg):
    print(f"[{time.time() - T0:6.1f} s] {msg}", file=sys.stderr, flush=True)


def run(*cmd, record=True):
    """Runs a command, fails loudly, returns its stdout; recorded for the fragment unless not record."""
    cmd = [str(c) for c in cmd]
    out = common.run(cmd, keep_stderr=False, fail=lambda m: sys.exit(f"error: {m}"))
    if record:
        COMMANDS.append(" ".join(c.replace(OUT, "$OUT").replace(NLOS, "$NLOS") for c in cmd))
    return out


# ------------------------------------------------------------------------------------------ scenes
def corner_scene():
    return mq.corner_quads(apex_z=1.0, width=0.5, height=0.5, gap=0.0, albedo_a=0.9, albedo_b=0.9)


def room_scene():
    hw, hh, z0, z1, a = 0.4, 0.3, 0.6, 1.4, 0.9
    L = z1 - z0
    v = np.array
    return [
        (v([-hw, -hh, z0]), v([0, 0, L]), v([2 * hw, 0, 0]), a),  # floor, normal +y
        (v([-hw, hh, z0]), v([2 * hw, 0, 0]), v([0, 0, L]), a),  # ceiling, -y
        (v([-hw, -hh, z0]), v([0, 2 * hh, 0]), v([0, 0, L]), a),  # left wall, +x
        (v([hw, -hh, z0]), v([0, 0, L]), v([0, 2 * hh, 0]), a),  # right wall, -x
        (v([-0.15, -0.15, 1.1]), v([0, 0.3, 0]), v([0.3, 0, 0]), a),  # target, -z (facing the wall)
    ]


SCENES = {
    "corner": {"quads": corner_scene(), "behind": 1.1,
               "title": "a concave 90° corner (two 0.5 m panels, albedo 0.9, apex 1 m from the wall)"},
    "room": {"quads": room_scene(), "behind": 1.5,
             "title": "a room without its far wall (floor, ceiling, side walls to z = 1.4 m, albedo 0.9) "
                      "with a 0.3 m target at z = 1.1 m"},
}


def render_scene(name):
    d = os.path.join(OUT, name)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, f"{name}.gltf"), "wb") as f:
        f.write(mq.quads_gltf(SCENES[name]["quads"]))
    cfg = {"scene": f"{name}.gltf", "relay_wall": {"size": [2, 2], "albedo": 0.8},
           "scan": {"type": "confocal", "sensor_grid": [GRID, GRID], "size": [1, 1]},
           "time": {"bins": BINS, "bin_width_ps": BIN_PS, "start_ps": 0},
           "render": {"samples_per_point": SPP, "max_bounces": 5, "per_bounce": True, "seed": 1,
                      "ground_truth_resolution": 64},
           "output": f"{name}.h5"}
    with open(os.path.join(d, f"{name}.json"), "w") as f:
        json.dump(cfg, f, indent=1)
    run(NLOS, "render", os.path.join(d, f"{name}.json"), "--quiet")
    H = {}
    for k in (3, 4, 5):
        with h5py.File(os.path.join(d, f"{name}_bounce{k}.h5"), "r") as f:
            H[k] = f["H"][()].astype(np.float64)
    with h5py.File(os.path.join(d, f"{name}.h5"), "r") as f:
        total = f["H"][()].astype(np.float64)
        dt = float(f["delta_t"][()])
    # The main capture is the sum of the orders, float32 rounding only.
    err = np.abs(total - (H[3] + H[4] + H[5])).max() / total.max()
    if not err < 1e-5:
        sys.exit(f"error: {name}: the capture is not the sum of its orders ({err:.2g})")
    # Inputs that are sums of orders: the order-3 file with H replaced.
    for label, orders in INPUTS:
        if len(orders) > 1 and orders != (3, 4, 5):
            path = os.path.join(d, f"{name}_sum{''.join(map(str, orders))}.h5")
            shutil.copyfile(os.path.join(d, f"{name}_bounce3.h5"), path)
            with h5py.File(path, "r+") as f:
                f["H"][...] = sum(H[k] for k in orders).astype(np.float32)
    return d, H, dt


def input_path(d, name, orders):
    if orders == (3, 4, 5):
        return os.path.join(d, f"{name}.h5")
    if len(orders) == 1:
        return os.path.join(d, f"{name}_bounce{orders[0]}.h5")
    return os.path.join(d, f"{name}_sum{''.join(map(str, orders))}.h5")


def read_volume(path):
    with h5py.File(path, "r") as f:
        return f["volume"][()].astype(np.float64), f["x"][()], f["y"][()], f["z"][()]


def ssim(a, b):
    """Mean SSIM (Wang et al. 2004) of two images in [0, 1], as analysis/metrics.h computes it:
    Gaussian window sigma 1.5 truncated at 5 pixels, renormalised at the borders, K1 0.01, K2 0.03."""
    r = np.arange(-5, 6)
    w = np.exp(-r**2 / (2 * 1.5**2))

    def blur(x):
        x = np.apply_along_axis(lambda v: np.convolve(v, w, mode="same"), 0, x)
        return np.apply_along_axis(lambda v: np.convolve(v, w, mode="same"), 1, x)

    norm = blur(np.ones_like(a))
    mu_a, mu_b = blur(a) / norm, blur(b) / norm
    saa = blur(a * a) / norm - mu_a**2
    sbb = blur(b * b) / norm - mu_b**2
    sab = blur(a * b) / norm - mu_a * mu_b
    c1, c2 = 0.01**2, 0.03**2
    s = ((2 * mu_a * mu_b + c1) * (2 * sab + c2)) / ((mu_a**2 + mu_b**2 + c1) * (saa + sbb + c2))
    return float(s.mean())


def depth_map(v, z, thr=0.2):
    front = v.max(axis=2)
    dm = z[v.argmax(axis=2)]
    return np.where(front >= thr * front.max(), dm, np.nan)


def analyse_scene(name):
    log(f"{name}: render")
    d, H, dt = render_scene(name)
    E = {k: H[k].sum() for k in (3, 4, 5)}
    Etot = sum(E.values())
    t = (np.arange(BINS) + 0.5) * dt
    mean_path = {k: float((H[k].sum(axis=(1, 2)) * t).sum() / E[k]) for k in (3, 4, 5)}
    res = {"E": E, "Etot": Etot, "mean_path": mean_path, "H": H, "dt": dt, "vol": {}, "metrics": {}}
    for m in METHODS:
        for label, orders in INPUTS:
            src = input_path(d, name, orders)
            vol = os.path.join(d, f"{m}_{label.replace('+', '')}.h5")
            run(NLOS, "recon", src, "--method", m, "-o", vol, "--z-min", Z_RANGE[0], "--z-max", Z_RANGE[1],
                "--quiet")
            res["vol"][(m, label)] = read_volume(vol)
            if label in ("3", "3+4", "3+4+5"):
                run(NLOS, "analyze", "metrics", "--volume", vol, "--ground-truth", os.path.join(d, f"{name}.h5"),
                    "--out", os.path.join(d, f"metrics_{m}_{label.replace('+', '')}"))
                with open(os.path.join(d, f"metrics_{m}_{label.replace('+', '')}.json")) as f:
                    res["metrics"][(m, label)] = json.load(f)
        log(f"{name}: {m} reconstructions")
    # How much of each order rsd's band-pass pulse keeps: the phasor-field pulse's spectrum
    # exp(-sigma^2 (Omega - Omega_c)^2 / 2), sigma = cycles lambda / 6 (recon/rsd/phasor.h, the thesis's
    # Eq. 2.12), applied to every scan point's transient; L2 norms relative to order 3's.
    with h5py.File(os.path.join(d, "rsd_3.h5"), "r") as f:
        info = json.loads(f["info"][()])
    lam, cyc = float(info["wavelength"]), float(info["cycles"])
    sigma = cyc * lam / 6
    omega = 2 * np.pi * np.fft.rfftfreq(BINS, dt)
    w = np.exp(-(sigma**2) * (omega - 2 * np.pi / lam) ** 2 / 2)
    raw = {k: float(np.sqrt((H[k] ** 2).sum())) for k in (3, 4, 5)}
    band = {k: float(np.sqrt((np.abs(np.fft.rfft(H[k], axis=0)) ** 2 * w[:, None, None] ** 2).sum())) for k in (3, 4, 5)}
    res["band"] = {k: (raw[k] / raw[3], band[k] / band[3]) for k in (4, 5)}
    res["pulse"] = (lam, cyc)
    return res


def scene_numbers(name, res):
    """Per method: each input's peak relative to order 3's and its depth; the sums against order 3."""
    rows_orders, rows_sum = [], []
    behind = SCENES[name]["behind"]
    for m in METHODS:
        v3, x, y, z = res["vol"][(m, "3")]
        p3 = v3.max()
        for label, _ in INPUTS:
            v = res["vol"][(m, label)][0]
            ix, iy, iz = np.unravel_index(v.argmax(), v.shape)
            zc = float((v.sum(axis=(0, 1)) * z).sum() / v.sum())
            far = float(v[:, :, z > behind].sum() / v.sum())
            farpk = float(v[:, :, z > behind].max() / v.max())
            rows_orders.append((m, label, v.max() / p3, (x[ix], y[iy], z[iz]), zc, far, farpk))
        f3 = v3.max(axis=2) / v3.max()
        d3 = depth_map(v3, z)
        dz = z[1] - z[0]
        for label in ("3+4", "3+4+5"):
            v = res["vol"][(m, label)][0]
            f = v.max(axis=2) / v.max()
            dmap = depth_map(v, z)
            both = np.isfinite(d3) & np.isfinite(dmap)
            moved = float(np.mean(np.abs(dmap[both] - d3[both]) > 1.5 * dz)) if both.any() else float("nan")
            rel = float(np.linalg.norm(v - v3) / np.linalg.norm(v3))
            far3 = float(v3[:, :, z > behind].sum() / v3.sum())
            far = float(v[:, :, z > behind].sum() / v.sum())
            pk3 = float(v3[:, :, z > behind].max() / v3.max())
            pk = float(v[:, :, z > behind].max() / v.max())
            m3, ms = res["metrics"][(m, "3")], res["metrics"][(m, label)]
            rows_sum.append((m, label, rel, ssim(f3, f), moved, far3, far, pk3, pk,
                             m3["front_projection"]["ssim"], ms["front_projection"]["ssim"],
                             m3["depth"]["rmse_m"], ms["depth"]["rmse_m"]))
    return rows_orders, rows_sum


def draw_scene(name, res):
    cols = [label for label, _ in INPUTS if label != "3+4"] + ["3+4+5 − 3"]
    fig, ax = plt.subplots(2 * len(METHODS), len(cols), figsize=(2.4 * len(cols), 2.3 * 2 * len(METHODS)))
    for r, m in enumerate(METHODS):
        v3, x, y, z = res["vol"][(m, "3")]
        for c, label in enumerate(cols):
            if label == "3+4+5 − 3":
                v = res["vol"][(m, "3+4+5")][0] - v3
                rel = np.abs(v).max() / v3.max()
                front, top = np.abs(v).max(axis=2), np.abs(v).max(axis=1)
            else:
                v = res["vol"][(m, label)][0]
                rel = v.max() / v3.max()
                front, top = v.max(axis=2), v.max(axis=1)
            a = ax[2 * r, c]
            a.imshow(front.T / front.max(), origin="lower", extent=[x[0], x[-1], y[0], y[-1]], cmap="inferno")
            a.set_title(f"{m}: order {label}\npeak {rel:.3g} × order 3's", fontsize=8)
            a.set_xticks([]), a.set_yticks([])
            b = ax[2 * r + 1, c]
            b.imshow(top.T / top.max(), origin="lower", extent=[x[0], x[-1], z[0], z[-1]], aspect="auto",
                     cmap="inferno")
            b.axhline(SCENES[name]["behind"], color="c", lw=0.6, ls="--")
            b.set_xticks([]), b.tick_params(labelsize=7)
            if c == 0:
                a.set_ylabel("front (x, y)", fontsize=8)
                b.set_ylabel("top: depth z (m)", fontsize=8)
    fig.suptitle(f"{name}: reconstructions of each bounce order and the sum (each panel scaled to its own "
                 f"maximum; dashed: z beyond which nothing is)", fontsize=9)
    fig.tight_layout()
    save_png(fig, os.path.join(IMG, f"repro_multibounce_{name}.png"))
    return f"images/repro_multibounce_{name}.png"


def draw_transients(results):
    fig, ax = plt.subplots(1, len(results), figsize=(5 * len(results), 3.2))
    for a, (name, res) in zip(np.atleast_1d(ax), results.items()):
        H, dt = res["H"], res["dt"]
        t = (np.arange(BINS) + 0.5) * dt
        for k in (3, 4, 5):
            a.semilogy(t, H[k].sum(axis=(1, 2)) / (GRID * GRID), label=f"order {k}: {res['E'][k] / res['Etot']:.1%}")
        a.set_xlim(1.0, 5.0)
        a.set_ylim(bottom=1e-9)
        a.set_xlabel("path length (m)")
        a.set_ylabel("H per scan point and bin")
        a.set_title(f"{name}: the orders over the wall (share of all light)", fontsize=9)
        a.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, os.path.join(IMG, "repro_multibounce_transients.png"))
    return "images/repro_multibounce_transients.png"


# ------------------------------------------------------------------------------- independent check
def independent_check():
    """The pytest's configuration rendered through the CLI over its seeds, against the quadrature."""
    d = os.path.join(OUT, "check")
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "corner_check.gltf"), "wb") as f:
        f.write(mq.quads_gltf(tmb.corner()))
    cfg = tmb.config()
    cfg["scene"] = "corner_check.gltf"
    cfg["render"]["seed"] = 100
    cfg["output"] = "check.h5"
    with open(os.path.join(d, "check.json"), "w") as f:
        json.dump(cfg, f, indent=1)
    runs = {3: [], 4: [], 5: []}
    for k in range(tmb.K_SEEDS):
        out = os.path.join(d, f"seed{100 + k}.h5")
        run(NLOS, "render", os.path.join(d, "check.json"), "--seed", 100 + k, "-o", out, "--quiet", record=(k == 0))
        for order in (3, 4, 5):
            with h5py.File(out.replace(".h5", f"_bounce{order}.h5"), "r") as f:
                h = f["H"][()].astype(np.float64)
                runs[order].append(h.reshape(h.shape[0], -1))
                if order == 3 and k == 0:
                    geo = {"xp": f["laser_grid_xyz"][()].reshape(-1, 3)[0].astype(float),
                           "xs": f["sensor_grid_xyz"][()].reshape(-1, 3).astype(float),
                           "t0": float(f["t_start"][()]), "dt": float(f["delta_t"][()]), "nt": h.shape[0]}
    runs = {k: np.stack(v) for k, v in runs.items()}
    log("check: renders")
    q = tmb.quadrature(geo)
    log("check: quadrature")
    rows = []
    fine, coarse = q[tmb.FINE]["moments"], q[tmb.COARSE]["moments"]
    worst = 0.0
    for order in (3, 4, 5):
        E, mean, rms = tmb.render_moments(runs[order], geo["dt"], geo["t0"])
        for j in range(len(geo["xs"])):
            cells = [order, j]
            for x, idx in ((E, 0), (mean, 1), (rms, 2)):
                mu, se = tmb.seed_se(x[:, j])
                qf, qc = fine[j][order][idx], coarse[j][order][idx]
                z = (mu - qf) / np.hypot(se, qf - qc)
                worst = max(worst, abs(z))
                fmt = "{:.5g}" if idx == 0 else "{:.4f}"
                cells += [f"{fmt.format(mu)} ± {se:.2g}", f"{fmt.format(qf)} ({fmt.format(qc)})", f"{z:+.1f}"]
            rows.append(cells)
    fails_m = tmb.moment_failures(runs, geo, q)
    fails_b, tested, z2 = tmb.bin_failures(runs, geo, q)
    per_order = {}
    for order in (3, 4, 5):
        fb, nb_, z2o = tmb.bin_failures(runs, geo, q, orders=(order,))
        per_order[order] = (nb_, z2o, len(fb))
    # The same comparisons against broken references (tmb's last test).
    power = []
    q_alb = tmb.quadrature(geo, albedo_b=tmb.ALBEDO_B * 1.05)
    power.append(("panel B's albedo 5 % high in the reference, order 4",
                  len(tmb.moment_failures(runs, geo, q_alb, orders=(4,)))))
    power.append(("order 4's data taken for order 5", len(tmb.moment_failures(runs, geo, q, orders=(5,), data_order=4))))
    q_nw = tmb.quadrature(geo, wall=False)
    power.append(("order 5's reference without the paths through the relay wall",
                  len(tmb.moment_failures(runs, geo, q_nw, orders=(5,)))))
    power.append(("order 4 one bin late (per bin)", len(tmb.bin_failures(runs, geo, q, orders=(4,), shift=1)[0])))
    share = {k: fine[0][k][0] / fine[0][3][0] for k in (4, 5)}
    # Order 5's share through the wall, from the reference without it.
    wall_share = 1 - q_nw[tmb.FINE]["moments"][0][5][0] / fine[0][5][0]
    # Per-bin plot, sensor 0.
    t = geo["t0"] + (np.arange(geo["nt"]) + 0.5) * geo["dt"]
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.2))
    for a, order in zip(ax, (3, 4, 5)):
        mu, se = tmb.seed_se(runs[order][:, :, 0])
        qf = q[tmb.FINE]["hist"][0][order]
        a.plot(t, qf, "k-", lw=1, label="quadrature (n = 24)")
        a.errorbar(t, mu, yerr=5 * se, fmt=".", ms=2, lw=0.6, color="C3", label="render, mean of 16 seeds ± 5 SE")
        nz = np.nonzero(qf > 1e-3 * qf.max())[0]
        a.set_xlim(t[nz[0]] - 0.05, t[nz[-1]] + 0.05)
        a.set_title(f"order {order}, sensor 0", fontsize=9)
        a.set_xlabel("path length (m)")
        a.legend(fontsize=7)
    fig.tight_layout()
    save_png(fig, os.path.join(IMG, "repro_multibounce_check.png"))
    return {"rows": rows, "fails": fails_m + fails_b, "tested": tested, "z2": z2, "per_order": per_order,
            "power": power, "worst": worst, "share": share, "wall_share": wall_share,
            "img": "images/repro_multibounce_check.png"}


# ------------------------------------------------------------------------------------------- main
results = {}
for name in SCENES:
    results[name] = analyse_scene(name)
check = independent_check()

sec = []
sec.append(f"""## Eq. 5.9 — multibounce light in a capture and its reconstructions

The thesis writes the measurement as the direct (third-bounce) model plus a multibounce term,
g = Bf + g'(f) (Eq. 5.9), and says that methods inverting B alone "fail mathematically with the
term g'(f) ... causing some multibounce signal artifacts in the reconstruction volume"; its
conclusion credits the confocal time-gated phasor-field camera with being "robust to
interreflections" and notes that features missing from the third bounce "may be reconstructed by
algorithms by making use of higher order bounces". The thesis shows no figure that isolates the
orders; here two scenes are rendered with every order kept apart (`render.per_bounce`, orders 3 = wall,
object, wall; 4; 5, where the relay wall, 2 m × 2 m, is itself a bounce), each order and the sums
reconstructed on one volume (z {Z_RANGE[0]}–{Z_RANGE[1]} m) with rsd and lct ({MODE} mode: {GRID} × {GRID}
confocal points over 1 m × 1 m, {SPP} paths a point, {BIN_PS} ps bins).

```sh
/usr/bin/python3 -m reproduction.multibounce --nlos $NLOS --out $OUT --{MODE}
```
""")
for name, res in results.items():
    rows_orders, rows_sum = scene_numbers(name, res)
    img = draw_scene(name, res)
    E, Et = res["E"], res["Etot"]
    cmds = [c for c in COMMANDS if f"/{name}/" in c or f"/{name}." in c]
    sec.append(f"### {name}: {SCENES[name]['title']}\n")
    sec.append("```sh\n" + "\n".join(cmds[:1] + [c for c in cmds if " recon " in c][:1] +
                                     [c for c in cmds if " metrics " in c][:1]) +
               "\n# ... and the same recon / metrics for every input and method\n```\n")
    bd = res["band"]
    sec.append(table(["order", "share of all light (orders 3–5)", "relative to order 3", "mean path (m)",
                      "L2 norm / order 3's: raw", f"in rsd's band (λ = {res['pulse'][0]:.3g} m, {res['pulse'][1]:g} cycles)"],
                     [(k, f"{E[k] / Et:.1%}", f"{E[k] / E[3]:.3f}", f"{res['mean_path'][k]:.3f}",
                       f"{bd[k][0]:.3f}" if k > 3 else "1", f"{bd[k][1]:.3f}" if k > 3 else "1") for k in (3, 4, 5)]))
    sec.append("\nEach input's reconstruction (peak relative to order 3's with the same method; where the "
               f"peak is; energy-weighted mean depth; share of the volume's energy at z > {SCENES[name]['behind']} m, "
               "where there is no geometry, and the largest value there against the volume's):\n\n")
    sec.append(table(["method", "orders", "peak / order 3's", "peak at x, y, z (m)", "mean depth (m)",
                      f"energy at z > {SCENES[name]['behind']} m", "its peak / the volume's"],
                     [(m, l, f"{p:.3f}", "{:.2f}, {:.2f}, {:.2f}".format(*xyz), f"{zc:.3f}", f"{far:.1%}",
                       f"{fp:.3f}") for m, l, p, xyz, zc, far, fp in rows_orders]))
    sec.append("\nThe sums against order 3 alone (volume change ‖V − V₃‖/‖V₃‖; SSIM of the normalised front "
               "views; share of depth-map pixels (front ≥ 0.2 max) whose depth moved by more than 1.5 voxels; "
               "light behind the scene) and both against the ground truth (`nlos analyze metrics`: front-view "
               "SSIM, depth RMSE):\n\n")
    sec.append(table(["method", "input", "‖V − V₃‖/‖V₃‖", "SSIM(front, front₃)", "depth pixels moved",
                      "energy behind: order 3 → input", "peak behind / peak: order 3 → input",
                      "GT SSIM: order 3 → input", "GT depth RMSE (cm): order 3 → input"],
                     [(m, l, f"{rel:.3f}", f"{s:.3f}", f"{mv:.1%}", f"{f3:.1%} → {f:.1%}", f"{p3:.3f} → {p:.3f}",
                       f"{g3:.3f} → {gs:.3f}", f"{100 * d3:.2f} → {100 * ds:.2f}")
                      for m, l, rel, s, mv, f3, f, p3, p, g3, gs, d3, ds in rows_sum]))
    sec.append(f"\n![{name}: each order's reconstruction]({img})\n")
    res["rows_orders"], res["rows_sum"] = rows_orders, rows_sum
sec.append(f"\n![the orders' transients]({draw_transients(results)})\n")

# Verdicts from the numbers.
verd = []
for name, res in results.items():
    E = res["E"]
    rs = {(m, l): r for m, l, *r in res["rows_sum"]}
    ro = {(m, l): r for m, l, *r in res["rows_orders"]}
    verd.append(f"- **{name}**: orders 4 and 5 carry {E[4] / res['Etot']:.1%} and {E[5] / res['Etot']:.1%} of the "
                f"light (order 4 is {E[4] / E[3]:.2f} × order 3). Alone, order 4 reconstructs with rsd to a peak "
                f"{ro[('rsd', '4')][0]:.2f} × order 3's at z = {ro[('rsd', '4')][1][2]:.2f} m, with lct "
                f"{ro[('lct', '4')][0]:.2f} × at z = {ro[('lct', '4')][1][2]:.2f} m. In the full sum rsd's volume "
                f"changes by {rs[('rsd', '3+4+5')][0]:.1%} (front-view SSIM to order 3 alone "
                f"{rs[('rsd', '3+4+5')][1]:.3f}, largest value behind the scene {rs[('rsd', '3+4+5')][5]:.3f} → "
                f"{rs[('rsd', '3+4+5')][6]:.3f} of the peak); lct's by {rs[('lct', '3+4+5')][0]:.1%} (SSIM "
                f"{rs[('lct', '3+4+5')][1]:.3f}, behind {rs[('lct', '3+4+5')][5]:.3f} → {rs[('lct', '3+4+5')][6]:.3f}).")
rsd_change = [results[n]["rows_sum"][1][2] for n in results]
lct_change = [results[n]["rows_sum"][3][2] for n in results]
robust = all(r < l for r, l in zip(rsd_change, lct_change))
parts = []
for n, res in results.items():
    (r4, b4), (r5, b5) = res["band"][4], res["band"][5]
    parts.append(f"{n}: order 4's L2 norm relative to order 3's goes from {r4:.3f} in the raw transients to "
                 f"{b4:.3f} in rsd's band ({'suppressed' if b4 < r4 else 'not suppressed'}), order 5's from "
                 f"{r5:.3f} to {b5:.3f} ({'suppressed' if b5 < r5 else 'not suppressed'})")
sup = [n for n, res in results.items() if res["band"][4][1] < res["band"][4][0]]
nsup = [n for n in results if n not in sup]
band_text = ("(1) rsd's band-pass pulse (its spectrum applied to each scan point's transient): " + "; ".join(parts) +
             "." + (f" The pulse keeps less of order 4 in the {', '.join(sup)}, whose order 4 is spread in time"
                    if sup else "") +
             (f"; not in the {', '.join(nsup)}, whose order 4 is as concentrated in time as its order 3 "
              f"(see the transients)" if nsup else "") + ".")
fall_text = ("(2) lct compensates the falloff by t⁴ (its `radiometric_scale`): at the orders' mean paths that weight is " +
             "; ".join(f"{n}: {(res['mean_path'][4] / res['mean_path'][3]) ** 4:.1f} × (order 4) and "
                       f"{(res['mean_path'][5] / res['mean_path'][3]) ** 4:.1f} × (order 5) order 3's"
                       for n, res in results.items()) +
             ", which lifts the late, faint light into the haze at the back of lct's volumes; rsd has no such weight.")
sec.append("\n**What the numbers say.**\n\n" + "\n".join(verd) + "\n\n")
c4 = {r[0]: r[3] for r in results["corner"]["rows_orders"] if r[1] == "4"}
r4 = {r[0]: r[3] for r in results["room"]["rows_orders"] if r[1] == "4"}
c5 = next(r[5] for r in results["corner"]["rows_orders"] if r[:2] == ("rsd", "5"))
r5 = next(r[5] for r in results["room"]["rows_orders"] if r[:2] == ("rsd", "5"))
sec.append(f"- Eq. 5.9's claim, that the multibounce term leaves artefacts in reconstructions that invert the "
           f"direct model, **holds**: every method's volume changes when orders 4 and 5 are added, and their light "
           f"lands where the direct model puts long paths. Order 4 alone peaks (rsd) at x, y, z = "
           "{:.2f}, {:.2f}, {:.2f} m in the corner, on the apex line (a right-angle corner sends light back "
           "through its apex, as a retroreflector does in its plane), and at {:.2f}, {:.2f}, {:.2f} m in the "
           "room, near the target's depth (1.1 m) but beside the ceiling (y = 0.3 m), where the target's light "
           "reflected once more by the ceiling would be put. Order 5 (which includes paths through the relay "
           "wall: {:.0%} of it in the check's corner below) reconstructs as a haze reaching behind the scene: "
           "{:.0%} (corner) and {:.0%} (room) of rsd's order-5 volume lies beyond the geometry.\n".format(
               *c4["rsd"], *r4["rsd"], check["wall_share"], c5, r5))
sec.append(f"- The claim that the confocal time-gated (rsd) camera is robust to interreflections "
           f"{'**holds** against lct here' if robust else '**does not hold** against lct here'}: rsd's volume "
           f"changes by {', '.join(f'{x:.1%}' for x in rsd_change)} (corner, room) against lct's "
           f"{', '.join(f'{x:.1%}' for x in lct_change)}. Two parts of the reason, measured: "
           + band_text + " " + fall_text + " (lct clips its volume at 0, as its authors' code does, so its sum "
           f"is not the sum of its orders' volumes.)\n")
sec.append("- Higher orders can carry real features (the thesis's conclusion: missing features \"may be "
           "reconstructed by algorithms by making use of higher order bounces\"): rsd's third bounce of the corner "
           "shows mainly the panels' outer parts, since a point at x on panel A sends its normal to the wall at "
           "x + z, beyond the 1 m aperture for x > −0.25 m (the missing cone), while order 4 alone reconstructs "
           "the apex line at its true depth (1 m). In the plain sum it is a small addition; using it would need "
           "a method that separates the orders, which nothing here does.\n")

ck = check
sec.append(f"""
## Eq. 5.9, g′(f) — the renderer's orders 4 and 5 against an independent quadrature

`python/tests/test_render_multibounce.py` (pytest, run by `ctest -R python_pytest`; alone:
`PYTHONPATH=build/python /usr/bin/python3 -m pytest python/tests/test_render_multibounce.py`, about 20 s)
checks the renderer's per-bounce captures against `reproduction/multibounce_quadrature.py`, which uses
none of the renderer's code: the measurement equation of docs/design.md continued to higher orders,
by midpoint quadrature over n × n elements per panel and m × m on the relay wall, the sums over
element pairs (order 4) and triples (order 5: panel, panel or wall, panel) of the Lambertian
kernels cos θ cos θ′/r² with the albedo/π BRDFs, carried as matrix products for the totals and the
first two moments of the path length and as time histograms (order 5: the legs before and after the
middle element convolved in time). Scene: a 90° corner of 0.3 m panels (albedo 0.9 and 0.6, a 3 cm
gap at the apex), one laser spot at (0.15, 0.05, 0), 2 × 2 sensors 0.3 m apart, 200 000 paths a point,
16 seeds. Here orders 4 and 5 are {ck['share'][4]:.3f} and {ck['share'][5]:.3f} of order 3 (sensor 0);
{ck['wall_share']:.0%} of order 5 goes through the relay wall. The reference's error is its change on
halving the elements (n = 24 → 12, m = 24 → 12), the renderer's its seed-to-seed standard error.

```sh
{next(c for c in COMMANDS if '/check/' in c)}   # and seeds 101-115
```

| order | sensor | total: render ± SE | total: quadrature n = 24 (12) | z | mean path (m): render ± SE | quadrature | z | rms spread (m): render ± SE | quadrature | z |
|---|---|---|---|---|---|---|---|---|---|---|
""" + "\n".join("| " + " | ".join(str(c) for c in r) + " |" for r in ck["rows"]) + f"""

z = (render − quadrature) / √(SE² + (Q₂₄ − Q₁₂)²); largest |z| {ck['worst']:.1f} (the test's bound: 5).
Per bin (bins holding at least 2 % of their order's peak): {ck['tested']} bins over the 4 sensors,
mean z² {ck['z2']:.2f} (order 3: {ck['per_order'][3][0]} bins, {ck['per_order'][3][1]:.2f}; order 4:
{ck['per_order'][4][0]}, {ck['per_order'][4][1]:.2f}; order 5: {ck['per_order'][5][0]}, {ck['per_order'][5][1]:.2f}),
{len(ck['fails'])} beyond the test's bound (|z| > 6 per bin, 5 for totals and moments).

![render against quadrature, per bin]({ck['img']})

The comparison can fail: against broken references it rejects

""" + table(["what is broken", "comparisons failing"], ck["power"]) + f"""
**Holds**: the renderer's orders 3, 4 and 5 agree with the independent quadrature in total, mean path,
spread and per bin, within the Monte Carlo and quadrature errors, including the fifth-order paths
through the relay wall.
""")
elapsed = time.time() - T0
sec.append(f"\n*{MODE} mode, {elapsed:.0f} s on this machine.*\n")
with open(os.path.join(OUT, "section.md"), "w") as f:
    f.write("".join(sec))
log(f"wrote {os.path.join(OUT, 'section.md')}")
if ck["fails"]:
    sys.exit("error: the independent check failed:\n" + "\n".join(ck["fails"]))
if not all(n > 0 for _, n in ck["power"]):
    sys.exit("error: the independent check did not reject a broken reference")
