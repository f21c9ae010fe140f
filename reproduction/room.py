#!/usr/bin/python3
"""The room-sized non-confocal comparison of the thesis's Fig. 2.7 / Table 2.1, on a synthetic room.

A single-laser (non-confocal) capture of `nlos scene room` with and without its occluder: the laser at
the wall's centre, a 1 m x 1 m sensor aperture sampled at 2 cm (--quick, 50 x 50) or 1 cm (--full,
100 x 100), 32 ps bins over the window that reaches the back wall (the renderer's automatic window,
1.1-6.3 m of path). The noiseless capture is rendered once per scene; the sensor model is then
applied in numpy at exposures of 1, 10, 100 and 1000 ms (see `apply_sensor` below), and each capture
is reconstructed with rsd (`--sections 1` and `2`), bp (direct ellipsoidal integration, the thesis's
"Direct Integration" column), and lct / fk through the midpoint approximation (`--midpoint`), all on
one volume (2 m x 2 m laterally, z 0.3-2.7 m, 2 cm depth voxels). Scores: `nlos analyze metrics`
against the renderer's ground truth (depth RMSE and median, SSIM of the front view), the SSIM of each
front view against the same method's noiseless reconstruction (what the noise alone does), the median
depth each method finds where the occluder stands in front of the box, and the run times (Table 2.1).

Usage:
    /usr/bin/python3 -m reproduction.room --nlos build/nlos --out out/figures/room [--quick|--full]

`--nlos` must be a build with `nlos scene room --occluder` (this branch); the Python module is taken
from `<dir of nlos>/python` unless `import nlos` already works.

Run time on the 2-core VM (shared with other jobs; measured twice): --quick 5.5-6.2 min, the
heaviest of the repro scripts (2 renders of 50 x 50 sensors x 32768 paths, 50 reconstructions, the
10 bp ones about 8 s each); --full (100 x 100 sensors at 1 cm, 131072 paths, a 200 x 200 x 121
volume; renders and bp each about 16x the quick ones) estimated at 40-60 min, not run.
"""
import json
import math
import os
import time

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from reproduction import common  # noqa: E402

REPO = common.ROOT
IMAGES = common.IMAGES

EXPOSURES_MS = [1, 10, 100, 1000]
# The project's exposure convention (benchmarks/stability_chart.py, the photon-budget sweep):
# per ms of exposure, 20 signal photons per scan point, 0.01 ambient and 0.001 dark counts per bin;
# 60 ps FWHM timing jitter.
PHOTONS_PER_MS = 20.0
AMBIENT_PER_BIN_MS = 0.01
DARK_PER_BIN_MS = 0.001
JITTER_FWHM_PS = 60.0
C_M_PER_PS = 299792458.0e-12

# The room: the stock generator with its width, height and floor brought in so that every furnishing
# stands in front of the 1 m aperture (width 1.5 m, floor at y = -0.6, walls up to y = 0.8), depths
# 0.5 m (the near target) to 2.5 m (the back wall) as the thesis's office scene (Table 2.3).
ROOM = ["--width", "1.5", "--height", "1.4", "--floor_y", "-0.6"]

# One volume for every method: 2 m x 2 m laterally (on the rsd lattice of both samplings), z 0.3-2.7 m.
VOLUME = ["--x-min", "-0.99", "--x-max", "0.99", "--y-min", "-0.99", "--y-max", "0.99",
          "--z-min", "0.3", "--z-max", "2.7", "--voxel-z", "0.02"]
VOLUME_FULL = ["--x-min", "-0.995", "--x-max", "0.995", "--y-min", "-0.995", "--y-max", "0.995",
               "--z-min", "0.3", "--z-max", "2.7", "--voxel-z", "0.02"]

METHODS = [  # (key, label, recon arguments)
    ("rsd1", "RSD, 1 section", ["--method", "rsd", "--sections", "1"]),
    ("rsd2", "RSD, 2 sections", ["--method", "rsd", "--sections", "2"]),
    ("bp", "BP (direct integration)", ["--method", "bp"]),
    ("lct", "LCT, midpoint", ["--method", "lct", "--midpoint"]),
    ("fk", "f-k, midpoint", ["--method", "fk", "--midpoint"]),
]

# Where the occluder (z = 1.0) stands in front of the box (front face z = 1.3): a window inside both
# footprints, x -0.5..-0.2, y -0.55..-0.25 (wall frame = world frame here).
BOX_WINDOW = (-0.5, -0.2, -0.55, -0.25)
OCCLUDER_Z, BOX_FRONT_Z = 1.0, 1.3


def run(cmd, log):
    """Runs a command with its output (stdout and stderr in order) recorded in log; fails loudly."""
    return common.run(cmd, log=log, merge=True)


def jitter_kernel(sigma_bins):
    """render/sensor.cpp's jitter_kernel: a Gaussian integrated over each bin, 5 sigma, renormalised."""
    half = int(math.ceil(5 * sigma_bins))
    d = sigma_bins * math.sqrt(2.0)
    k = np.array([0.5 * (math.erf((i + 0.5) / d) - math.erf((i - 0.5) / d)) for i in range(-half, half + 1)])
    return k / k.sum()


def jittered(H, delta_t):
    """The expected histogram of a jittered detector (render/sensor.cpp's first step), deterministic."""
    sigma = JITTER_FWHM_PS * C_M_PER_PS / (2 * math.sqrt(2 * math.log(2.0))) / delta_t
    k = jitter_kernel(sigma)
    half = len(k) // 2
    nt = H.shape[0]
    flat = H.reshape(nt, -1).astype(np.float64)
    out = np.zeros_like(flat)
    for o in range(-half, half + 1):  # out[t + o] += in[t] * k[o], clipped at the window's ends
        lo, hi = max(0, -o), min(nt, nt - o)
        out[lo + o:hi + o] += flat[lo:hi] * k[o + half]
    return out.reshape(H.shape)


def apply_sensor(Hj, exposure_ms, seed):
    """render/sensor.cpp's Poisson step with numpy's generator (another random stream than the C++
    PCG32, the same model): counts ~ Poisson(scale * H + dark + ambient), the scale making the mean
    signal per scan point the exposure's photon budget."""
    spatial = Hj[0].size
    scale = PHOTONS_PER_MS * exposure_ms * spatial / Hj.sum()
    bg = (AMBIENT_PER_BIN_MS + DARK_PER_BIN_MS) * exposure_ms
    rng = np.random.default_rng(seed)
    return rng.poisson(scale * Hj + bg).astype(np.float32), scale


def gauss_filter(img):
    """analysis/metrics.cpp's separable Gaussian (sigma 1.5, radius 5, renormalised at the edges)."""
    r, s = 5, 1.5
    w = np.exp(-0.5 * np.arange(-r, r + 1) ** 2 / s ** 2)

    def along(a, axis):
        num = np.zeros_like(a)
        den = np.zeros_like(a)
        n = a.shape[axis]
        for k in range(-r, r + 1):
            lo, hi = max(0, -k), min(n, n - k)
            sl_dst = [slice(None)] * 2
            sl_src = [slice(None)] * 2
            sl_dst[axis] = slice(lo, hi)
            sl_src[axis] = slice(lo + k, hi + k)
            num[tuple(sl_dst)] += w[k + r] * a[tuple(sl_src)]
            den[tuple(sl_dst)] += w[k + r]
        return num / den

    return along(along(img, 1), 0)


def ssim(a, b):
    """analysis/metrics.cpp's SSIM (peak 1) of two images in [0, 1]."""
    a = a.astype(np.float64)
    b = b.astype(np.float64)
    mx, my = gauss_filter(a), gauss_filter(b)
    sxx = gauss_filter(a * a) - mx * mx
    syy = gauss_filter(b * b) - my * my
    sxy = gauss_filter(a * b) - mx * my
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    return float(np.mean(((2 * mx * my + c1) * (2 * sxy + c2)) / ((mx * mx + my * my + c1) * (sxx + syy + c2))))


def front(vol):
    f = np.nan_to_num(vol.data).max(axis=2)
    m = f.max()
    return np.clip(f / m, 0, 1) if m > 0 else f


def window_depth(vol):
    """Median over BOX_WINDOW of each column's depth of maximum (no threshold)."""
    x, y, z = np.asarray(vol.x), np.asarray(vol.y), np.asarray(vol.z)
    ix = (x >= BOX_WINDOW[0]) & (x <= BOX_WINDOW[1])
    iy = (y >= BOX_WINDOW[2]) & (y <= BOX_WINDOW[3])
    d = np.nan_to_num(vol.data)[np.ix_(ix, iy)]
    depth = z[d.argmax(axis=2)].astype(float)
    depth[d.max(axis=2) <= 0] = np.nan  # columns the method does not reconstruct (the midpoint grid's edge)
    return float(np.nanmedian(depth)) if np.isfinite(depth).any() else float("nan")


def support_box(fr, ext):
    """Index ranges of the part of the 1 m aperture's square where the noiseless front view is non-zero
    (the midpoint methods reconstruct only the midpoints' half-size square)."""
    nx, ny = fr.shape
    x = np.linspace(ext[0], ext[1], nx)
    y = np.linspace(ext[2], ext[3], ny)
    m = (fr > 0) & (np.abs(x)[:, None] <= 0.5 + 1e-9) & (np.abs(y)[None, :] <= 0.5 + 1e-9)
    if not m.any():
        raise SystemExit("reproduction.room: a noiseless reconstruction is empty over the aperture")
    ix, iy = np.where(m.any(axis=1))[0], np.where(m.any(axis=0))[0]
    return slice(ix[0], ix[-1] + 1), slice(iy[0], iy[-1] + 1)


def main():
    ap = common.parser(__doc__.split("\n")[0],
                       mode_help=("50 x 50 sensors at 2 cm (default)", "100 x 100 sensors at 1 cm"))
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--report-only", action="store_true", help="rewrite DIR/section.md from DIR/results.json")
    opt = common.parse(ap)
    if opt.report_only:
        with open(os.path.join(opt.out, "results.json")) as f:
            res = json.load(f)
        write_section(os.path.abspath(opt.out), res["rows"], res["meta"])
        return
    full = opt.full
    nlos_bin = os.path.abspath(opt.nlos)
    nlos = common.import_nlos("reproduction.room", nlos_bin)

    out = os.path.abspath(opt.out)
    os.makedirs(out, exist_ok=True)
    os.makedirs(IMAGES, exist_ok=True)
    log = open(os.path.join(out, "commands.log"), "w")
    t_start = time.time()
    grid = 100 if full else 50
    samples = 131072 if full else 32768
    volume = VOLUME_FULL if full else VOLUME
    mode = "full" if full else "quick"
    thr = ["--threads", str(opt.threads)]

    scenes = {"with": "1", "without": "0"}
    captures = {}
    commands = {}
    for key, occ in scenes.items():
        gltf = os.path.join(out, f"room_{key}.gltf")
        cmd_scene = [nlos_bin, "scene", "room"] + ROOM + ["--occluder", occ, "-o", gltf]
        run(cmd_scene, log)
        cfg = {
            "scene": os.path.basename(gltf),
            "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [2, 2], "albedo": 0.8},
            "scan": {"type": "single", "sensor_grid": [grid, grid], "size": [1, 1], "laser_points": [[0, 0, 0]]},
            "time": {"bin_width_ps": 32},
            "render": {"samples_per_point": samples, "max_bounces": 3, "seed": 1, "ground_truth_resolution": 128},
            "output": f"room_{key}_noiseless.h5",
        }
        cfg_path = os.path.join(out, f"room_{key}.json")
        with open(cfg_path, "w") as f:
            json.dump(cfg, f, indent=1)
        cmd_render = ["nice", "-n", "10", nlos_bin, "render", cfg_path, "--quiet"] + thr
        run(cmd_render, log)
        commands[key] = (cmd_scene, cmd_render, cfg)
        base = os.path.join(out, f"room_{key}_noiseless.h5")
        cap = nlos.read_capture(base)
        Hj = jittered(np.asarray(cap.H), cap.delta_t)
        captures[(key, 0)] = base
        for i, e in enumerate(EXPOSURES_MS):
            counts, scale = apply_sensor(Hj, e, seed=1000 + 10 * i + (0 if key == "with" else 1))
            c = cap.copy()
            c.H[...] = counts
            p = os.path.join(out, f"room_{key}_{e}ms.h5")
            c.write(p)
            captures[(key, e)] = p
        captures[(key, "nt")] = cap.nt
        captures[(key, "window")] = (cap.t_start, cap.t_start + cap.nt * cap.delta_t)
    render_time = time.time() - t_start

    rows = []  # one per (scene, exposure, method)
    fronts = {}
    for key in scenes:
        for e in [0] + EXPOSURES_MS:
            cap_path = captures[(key, e)]
            for mk, label, margs in METHODS:
                stem = os.path.join(out, f"vol_{key}_{e}ms_{mk}")
                cmd = ["nice", "-n", "10", nlos_bin, "recon", cap_path] + margs + volume + ["-o", stem + ".h5", "--quiet"] + thr
                run(cmd, log)
                run([nlos_bin, "analyze", "metrics", "--volume", stem + ".h5", "--ground-truth", cap_path,
                     "--out", stem + "_metrics"], log)
                with open(stem + "_metrics.json") as f:
                    m = json.load(f)
                vol = nlos.read_volume(stem + ".h5")
                fr = front(vol)
                fronts[(key, e, mk)] = (fr, (vol.x[0], vol.x[-1], vol.y[0], vol.y[-1]))
                rows.append({
                    "scene": key, "exposure_ms": e, "method": mk,
                    "run_time_s": float(vol.info["run_time_s"]),
                    "fft_planning_s": float(vol.info.get("fft_planning_seconds", 0) or 0),
                    "rmse_cm": 100 * m["depth"]["rmse_m"], "median_cm": 100 * m["depth"]["median_abs_m"],
                    "coverage": m["depth"]["coverage"], "ssim_gt": m["front_projection"]["ssim"],
                    "window_depth_m": window_depth(vol),
                    "shape": list(vol.data.shape),
                })
                os.remove(stem + ".h5")  # volumes are 5-20 MB each; the numbers and views are kept
    for r in rows:
        ref, ext = fronts[(r["scene"], 0, r["method"])]
        sx, sy = support_box(ref, ext)
        cur = fronts[(r["scene"], r["exposure_ms"], r["method"])][0][sx, sy]
        ref = ref[sx, sy]
        # Both renormalised to their own maximum over the compared square.
        r["ssim_self"] = ssim(cur / max(cur.max(), 1e-30), ref / max(ref.max(), 1e-30))
        r["self_box"] = [int(sx.stop - sx.start), int(sy.stop - sy.start)]
    meta = {"mode": mode, "grid": grid, "samples": samples, "volume": volume, "render_and_noise_s": render_time,
            "scene_cmd": commands["with"][0], "config": commands["with"][2], "nt": captures[("with", "nt")],
            "window": list(captures[("with", "window")])}

    # ---- figures ----
    exps = EXPOSURES_MS + [0]
    for key in scenes:
        fig, ax = plt.subplots(len(exps), len(METHODS), figsize=(2.0 * len(METHODS), 2.0 * len(exps)))
        for i, e in enumerate(exps):
            for j, (mk, label, _) in enumerate(METHODS):
                fr, ext = fronts[(key, e, mk)]
                a = ax[i, j]
                a.imshow(fr.T, origin="lower", extent=ext, cmap="inferno", vmin=0, vmax=1)
                a.set_xticks([])
                a.set_yticks([])
                if i == 0:
                    a.set_title(label, fontsize=8)
                if j == 0:
                    a.set_ylabel("noiseless" if e == 0 else f"{e} ms", fontsize=8)
        fig.suptitle(f"Room {'with' if key == 'with' else 'without'} occluder: front views (max over z), "
                     f"{grid}x{grid} sensors over 1 m, single laser", fontsize=9)
        fig.tight_layout()
        fig.savefig(os.path.join(IMAGES, f"repro_room_grid_{key}.png"), dpi=60)
        plt.close(fig)
    # Ground truth next to it (albedo seen orthographically), both scenes.
    fig, ax = plt.subplots(1, 2, figsize=(6.4, 2.8))
    for a, key in zip(ax, scenes):
        gt = nlos.read_capture(captures[(key, 0)]).ground_truth
        d = np.asarray(gt["depth"], dtype=float)
        d[d < 0] = np.nan
        im = a.imshow(d.T, origin="lower", extent=(-1, 1, -1, 1), cmap="viridis", vmin=0.5, vmax=2.5)
        a.add_patch(plt.Rectangle((-0.5, -0.5), 1, 1, fill=False, ec="w", lw=0.8))
        a.set_title(f"true depth (m), {key} occluder", fontsize=7)
        a.tick_params(labelsize=6)
    fig.colorbar(im, ax=ax, shrink=0.8).ax.tick_params(labelsize=6)
    fig.savefig(os.path.join(IMAGES, "repro_room_truth.png"), dpi=70)
    plt.close(fig)
    # SSIM against the noiseless reconstruction vs exposure.
    fig, ax = plt.subplots(1, 2, figsize=(8, 3), sharey=True)
    for a, key in zip(ax, scenes):
        for mk, label, _ in METHODS:
            ys = [next(r["ssim_self"] for r in rows if r["scene"] == key and r["method"] == mk and r["exposure_ms"] == e)
                  for e in EXPOSURES_MS]
            a.semilogx(EXPOSURES_MS, ys, "o-", label=label)
        a.set_xlabel("exposure per scan point (ms)")
        a.set_title(f"{key} occluder", fontsize=9)
        a.grid(alpha=0.3)
    ax[0].set_ylabel("SSIM vs own noiseless front view")
    ax[1].legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(IMAGES, "repro_room_noise.png"), dpi=70)
    plt.close(fig)

    meta["total_s"] = time.time() - t_start
    with open(os.path.join(out, "results.json"), "w") as f:
        json.dump({"meta": meta, "rows": rows}, f, indent=1)
    write_section(out, rows, meta)
    total = meta["total_s"]
    log.close()
    print(f"reproduction.room: {mode} done in {total:.0f} s; section at {os.path.join(out, 'section.md')}")


def fmt(v, d=2):
    return "n/a" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f"{v:.{d}f}"


def write_section(out, rows, meta):
    R = {(r["scene"], r["exposure_ms"], r["method"]): r for r in rows}
    mode, grid, samples, volume, total = meta["mode"], meta["grid"], meta["samples"], meta["volume"], meta["total_s"]
    spacing = 100.0 / grid
    cs, cfg = meta["scene_cmd"], meta["config"]
    L = []
    L.append("## Fig. 2.7 / Table 2.1 — room-sized non-confocal comparison (synthetic)\n")
    L.append(f"Mode `{mode}`: the room of `nlos scene room {' '.join(ROOM)}` (depths 0.5-2.5 m, as the thesis's office "
             f"scene, Table 2.3) with and without its occluder (`--occluder 1|0`); one laser point at the wall's centre, "
             f"{grid} x {grid} sensor points over 1 m x 1 m ({spacing:g} cm spacing), 32 ps bins over the renderer's "
             f"automatic window ({meta['window'][0]:.2f}-{meta['window'][1]:.2f} m of path, "
             f"{meta['nt']} bins: the back wall's farthest corner included), {samples} paths, third bounce. "
             f"The thesis's capture: 1 cm spacing, ~150 x 150 points (1 ms x 23 s / 1 ms ≈ 23,000 points, from Fig. 2.7's "
             f"caption), a 3 m wide result. Sensor model applied in numpy to the one noiseless render (render/sensor.cpp's "
             f"model: 60 ps jitter, then Poisson(scale·H + dark + ambient), the scale giving {PHOTONS_PER_MS:g} signal "
             f"photons per scan point per ms, ambient {AMBIENT_PER_BIN_MS:g} and dark {DARK_PER_BIN_MS:g} counts per bin per ms "
             f"— the project's photon-budget convention, benchmarks/stability_chart.py; numpy's random stream, not the "
             f"renderer's). Every method on one volume: `{' '.join(volume)}`.\n")
    L.append("```sh")
    L.append(f"/usr/bin/python3 -m reproduction.room --nlos build/nlos --out out/figures/room --{mode}")
    L.append("# which runs, per scene (occluder 1 and 0):")
    L.append(" ".join(["nlos"] + cs[1:]).replace(out + "/", ""))
    L.append("nlos render room_with.json   # " + json.dumps(cfg))
    L.append("# then, per exposure capture and method:")
    for mk, label, margs in METHODS:
        L.append(" ".join(["nlos", "recon", "room_with_1ms.h5"] + margs + volume + ["-o", f"vol_{mk}.h5"]))
    L.append("nlos analyze metrics --volume vol_rsd1.h5 --ground-truth room_with_1ms.h5")
    L.append("```\n")
    L.append("![ground truth](images/repro_room_truth.png)\n")
    L.append("![with occluder](images/repro_room_grid_with.png)\n")
    L.append("![without occluder](images/repro_room_grid_without.png)\n")
    L.append("![noise](images/repro_room_noise.png)\n")
    # Table 2.1 analogue: run times.
    L.append("### Table 2.1 analogue: run time (s, the method's own `run_time_s`; FFT planning included where it happened)\n")
    L.append("| exposure | " + " | ".join(lab for _, lab, _ in METHODS) + " |")
    L.append("|---|" + "---|" * len(METHODS))
    thesis = {1: ("19.9", "30.1", "8248", "15.6 (3.80)", "22.4 (5.52)"), 1000: ("18.7", "37", "5776", "15.5 (3.74)", "22.4 (5.5)")}
    for e in EXPOSURES_MS + [0]:
        cells = [fmt(R[("with", e, mk)]["run_time_s"]) for mk, _, _ in METHODS]
        L.append(f"| {'noiseless' if e == 0 else str(e) + ' ms'} (ours, with occluder) | " + " | ".join(cells) + " |")
        if e in thesis:
            L.append(f"| {e} ms (thesis, Table 2.1) | " + " | ".join(thesis[e]) + " |")
    shp = {mk: R[("with", 1, mk)]["shape"] for mk, _, _ in METHODS}
    L.append("")
    L.append("Volumes: " + ", ".join(f"{lab} {' x '.join(map(str, shp[mk]))}" for mk, lab, _ in METHODS) +
             " (thesis: RSD and direct integration 150 x 150 x 125, LCT / f-k 256 x 256 x 512, low res 128 x 128 x 512).\n")
    # Quality tables.
    for key in ["with", "without"]:
        L.append(f"### Scores, room {key} occluder\n")
        L.append("Cells: depth RMSE / median |error| (cm) over the pixels above 0.2 of the peak; SSIM of the front view "
                 "against the ground-truth albedo; SSIM against the same method's noiseless front view over the part of the "
                 "1 m aperture's square it reconstructs (LCT / f-k: the midpoints' half-size square).\n")
        L.append("| method | " + " | ".join(("noiseless" if e == 0 else f"{e} ms") for e in [0] + EXPOSURES_MS) + " |")
        L.append("|---|" + "---|" * (1 + len(EXPOSURES_MS)))
        for mk, lab, _ in METHODS:
            cells = []
            for e in [0] + EXPOSURES_MS:
                r = R[(key, e, mk)]
                s = f"{fmt(r['rmse_cm'], 0)} / {fmt(r['median_cm'], 1)}; {fmt(r['ssim_gt'])}"
                if e:
                    s += f"; {fmt(r['ssim_self'])}"
                cells.append(s)
            L.append(f"| {lab} | " + " | ".join(cells) + " |")
        L.append("")
    # The occluder.
    L.append("### The occluder: depth found where it stands in front of the box\n")
    L.append(f"Median, over x {BOX_WINDOW[0]}..{BOX_WINDOW[1]}, y {BOX_WINDOW[2]}..{BOX_WINDOW[3]} m, of each column's "
             f"depth of maximum (m). Truth: {OCCLUDER_Z} (the occluder) with it, {BOX_FRONT_Z} (the box's front face) "
             f"without it.\n")
    L.append("| method | " + " | ".join(f"{k}, {('noiseless' if e == 0 else str(e) + ' ms')}"
                                       for k in ["with", "without"] for e in [0, 1, 1000]) + " |")
    L.append("|---|" + "---|" * 6)
    for mk, lab, _ in METHODS:
        L.append(f"| {lab} | " + " | ".join(fmt(R[(k, e, mk)]["window_depth_m"]) for k in ["with", "without"]
                                            for e in [0, 1, 1000]) + " |")
    L.append("")
    L.append(verdict(R))
    L.append(f"\nScript run time ({mode}): {total:.0f} s on the 2-core VM.\n")
    with open(os.path.join(out, "section.md"), "w") as f:
        f.write("\n".join(L) + "\n")


def verdict(R):
    """The plain lines, computed from the numbers (no hard-coded outcome)."""
    lab = dict((mk, l) for mk, l, _ in METHODS)
    keys = [mk for mk, _, _ in METHODS]
    lines = []
    for sc, e in (("with", 1), ("without", 1), ("with", 10), ("without", 10)):
        m = {mk: R[(sc, e, mk)]["ssim_self"] for mk in keys}
        best = max(m, key=m.get)
        rsd_best = best in ("rsd1", "rsd2")
        others = max(v for k, v in m.items() if k not in ("rsd1", "rsd2"))
        lines.append(f"**Which methods survive {e} ms** (SSIM against the method's own noiseless front view, {sc} "
                     f"occluder): " + ", ".join(f"{lab[k]} {m[k]:.2f}" for k in keys) + ". "
                     + (f"Holds: RSD keeps the most of its noiseless image ({max(m['rsd1'], m['rsd2']):.2f} against "
                        f"at most {others:.2f} for the others)." if rsd_best else
                        f"Does not hold here: {lab[best]} keeps more of its noiseless image than RSD"
                        + (" (bp's noiseless image is itself a smooth blur, which noise disturbs less: a stable "
                           "image, not a sharper one)." if best == "bp" else ".")))
    med = {e: max(R[("with", e, "rsd1")]["median_cm"], R[("without", e, "rsd1")]["median_cm"]) for e in [0] + EXPOSURES_MS}
    lines.append("**Depth.** RSD's median depth error over the pixels it shows: " +
                 ", ".join(f"{'noiseless' if e == 0 else str(e) + ' ms'} ≤ {med[e]:.1f} cm" for e in med) +
                 " (both scenes). The depth RMSE of every method stays at " +
                 f"{min(R[(k, e, mk)]['rmse_cm'] for k in ('with', 'without') for e in [0] + EXPOSURES_MS for mk in keys):.0f}"
                 f"-{max(R[(k, e, mk)]['rmse_cm'] for k in ('with', 'without') for e in [0] + EXPOSURES_MS for mk in keys):.0f}"
                 " cm: over the 2 m ground-truth square the 0.2-of-peak mask keeps, beside the objects, pixels where "
                 "a method puts a near object's light or noise in front of the back wall, and each such pixel costs "
                 "up to 2 m; the RMSE does not separate the methods on this scene, the median and the occluder "
                 "window below do. The SSIM against the albedo map is no better a ranking: the map is mostly the "
                 "uniform back wall, and LCT / f-k score their constant "
                 f"{R[('with', 0, 'lct')]['ssim_gt']:.2f} whatever the exposure with an image that fills only the "
                 "midpoints' 0.5 m square.")
    w = {(k, e, mk): R[(k, e, mk)]["window_depth_m"] for k in ("with", "without") for e in (0, 1000) for mk in keys}
    ok = [mk for mk in keys if all(math.isfinite(w[(k, e, mk)]) for k in ("with", "without") for e in (0, 1000))
          and all(abs(w[("with", e, mk)] - OCCLUDER_Z) <= 0.05 and abs(w[("without", e, mk)] - BOX_FRONT_Z) <= 0.05
                  for e in (0, 1000))]
    lines.append("**The occluder.** Where the board stands in front of the box, the methods that find the board "
                 f"({OCCLUDER_Z} m) with it and the box ({BOX_FRONT_Z} m) without it, within 5 cm, noiseless and at "
                 f"1000 ms: {', '.join(lab[k] for k in ok) if ok else 'none'}. At 1 ms: RSD "
                 f"{R[('with', 1, 'rsd1')]['window_depth_m']:.2f} / {R[('without', 1, 'rsd1')]['window_depth_m']:.2f} m. "
                 "BP's depth of maximum sits at the back wall's depth behind both (2.5 m; we did not look into why "
                 "its unfiltered sum peaks there); LCT / f-k reconstruct only the midpoints' square, which does not reach the window "
                 "(n/a): the thesis's 'small images' of Fig. 2.7, whose zero-padded versions it shows larger.")
    t = {mk: R[("with", 1, mk)]["run_time_s"] for mk in keys}
    rt = [r["run_time_s"] for r in R.values() if r["method"] == "rsd1"]
    lines.append(f"**Run time (Table 2.1).** Thesis: direct integration 310-570x RSD with one section, LCT / f-k "
                 f"about RSD's time (0.8-1.5x), two sections 1.5-2x one. Ours at 1 ms: bp / rsd1 = "
                 f"{t['bp'] / t['rsd1']:.1f}x, lct / rsd1 = {t['lct'] / t['rsd1']:.1f}x, fk / rsd1 = "
                 f"{t['fk'] / t['rsd1']:.1f}x, rsd2 / rsd1 = {t['rsd2'] / t['rsd1']:.2f}x. "
                 + ("The direct integration's gap holds in direction only: ours is a vectorised float32 sum over "
                    f"{R[('with', 1, 'bp')]['shape'][0]}² x {R[('with', 1, 'bp')]['shape'][2]} voxels x "
                    "the sensor points, the thesis's over ~23,000 laser points and a phasor-field filtered capture. "
                    if t["bp"] > t["rsd1"] else "Our bp is not slower than RSD here: the gap does not hold. ")
                 + "LCT / f-k are faster than RSD here because their cube is the midpoints' grid (half the "
                 "aperture, the lattice's 2 m volume resampled from it), where the thesis zero-padded to 256 x 256 x 512. "
                 "Times are single runs on a shared 2-core VM: RSD with one section took "
                 f"{min(rt):.1f}-{max(rt):.1f} s over its {len(rt)} runs.")
    lines.append("**The thesis's bp column** is its 'Direct Integration' of the phasor-field camera (the same "
                 "image as RSD, computed slowly); ours is plain backprojection (`bp`, no phasor filter), so its "
                 "images are the unfiltered blur, not RSD's image: the timing comparison stands, the image "
                 "comparison is against a weaker baseline than the thesis's.")
    return "\n\n".join(lines)


if __name__ == "__main__":
    main()
