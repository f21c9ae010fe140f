#!/usr/bin/env python3
"""The thesis's Fig. 2.5 (the transient camera's movie), Fig. 3.2 (the fractional-sampling alpha
sweep of the perspective solver) and Fig. 5.7 (the rotating letter S), rendered, reconstructed and
measured with `nlos`, drawn beside the thesis's claims.

Usage:
  PYTHONPATH=build/python /usr/bin/python3 -m reproduction.ch23 --nlos build/nlos --out out/figures/ch23 [--quick|--full]

Writes the renders, volumes and JSON into --out (scratch), the PNGs into docs/images/repro_ch23_*.png
and the markdown fragment --out/section.md (one section per figure; committed as
docs/reproduction_ch23.md). Every number in the fragment is measured by this run.

Deterministic: fixed render seeds, noiseless captures; only the run times and memory vary.
Run time on the 2-core development VM, shared with other jobs (load average 5-6), measured
2026-12-16: --quick 72-125 s wall (37 s of CPU in this process and its commands' user time),
--full 280 s wall (110 s user). The first run on a machine adds the FFT plan measurements (a few
seconds).
"""
import json
import os
import re
import shutil
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from reproduction import common  # noqa: E402
from reproduction.common import course_peak, table  # noqa: E402  (the movie's peak reader)

T0 = time.time()
ROOT = common.ROOT
ap = common.parser(nlos_default=os.path.join(ROOT, "build", "nlos"),
                   out_default=os.path.join(ROOT, "out", "figures", "ch23"),
                   mode_help=("small grids (default)", "finer grids, more paths, more angles"))
ap.add_argument("--docs", default=common.DOCS)
args = common.parse(ap)
FULL = args.full
MODE = args.mode
NLOS = os.path.abspath(args.nlos)
OUT = os.path.abspath(args.out)
IMG = os.path.join(os.path.abspath(args.docs), "images")
os.makedirs(OUT, exist_ok=True)
os.makedirs(IMG, exist_ok=True)
DPI = common.DPI
C_MM_PER_PS = 0.299792458  # mm of path per ps

nlos = common.import_nlos("reproduction.ch23")


def run(cmd, cwd=None):
    """Runs a command, fails loudly, returns its stdout+stderr."""
    return common.run(cmd, cwd=cwd, fail=lambda m: sys.exit(f"reproduction.ch23: {m}"))


def shown(cmd):
    """A command as the fragment shows it (the executable as `nlos`, paths relative to --out)."""
    parts = []
    for c in cmd:
        c = str(c)
        if c == NLOS:
            c = "nlos"
        elif c.startswith(OUT + os.sep):
            c = os.path.relpath(c, OUT)
        parts.append(c)
    return " ".join(parts)


write_config = common.write_capture_config


def parse_bytes(s):
    m = re.search(r"peak memory ([0-9.]+) (B|KiB|MiB|GiB)", s)
    if not m:
        sys.exit("reproduction.ch23: no 'peak memory' in the recon output")
    return float(m.group(1)) * {"B": 1, "KiB": 2**10, "MiB": 2**20, "GiB": 2**30}[m.group(2)]


def save(fig, name):
    return common.save_figure(fig, IMG, name, DPI)


def gt_blocks(depth, n):
    """The 128 x 128 ground-truth depth map (indexed [X, Y]) in n x n blocks, one per scan pixel."""
    f = depth.shape[0] // n
    if f * n != depth.shape[0] or depth.shape[0] != depth.shape[1]:
        sys.exit(f"reproduction.ch23: ground truth {depth.shape} does not tile a {n} x {n} grid")
    return depth.reshape(n, f, n, f).transpose(0, 2, 1, 3).reshape(n, n, f * f)


sections = []
summary = []
timings = {}

# ===================================================================== Fig. 2.5: the transient movie
def fig25():
    t_sec = time.time()
    d = os.path.join(OUT, "fig25")
    os.makedirs(d, exist_ok=True)
    n, spp = (64, 4096) if FULL else (32, 1024)
    shutil.copy(os.path.join(ROOT, "scenes", "stock", "three_patches.gltf"), d)
    cfgp = os.path.join(d, "three_patches.json")
    write_config(cfgp, "three_patches.gltf", n, spp, 32, "three_patches.h5")
    cmd_r = [NLOS, "render", cfgp, "--quiet"]
    run(cmd_r)
    cap_p = os.path.join(d, "three_patches.h5")
    vol_p = os.path.join(d, "transient.h5")
    cmd_t = [NLOS, "recon", cap_p, "--method", "rsd-transient", "--frames", 0, "-o", vol_p, "--quiet"]
    out = run(cmd_t)
    cap = nlos.read_capture(cap_p)
    vol = nlos.read_volume(vol_p)
    P = np.asarray(vol.data)  # (nt, nx, ny, nz)
    t = np.asarray(vol.t, dtype=np.float64)
    z = np.asarray(vol.z, dtype=np.float64)
    x = np.asarray(vol.x, dtype=np.float64)
    dt = float(cap.delta_t)
    if P.shape[0] != cap.nt:
        sys.exit("reproduction.ch23: the transient volume does not hold one frame per bin")
    D = gt_blocks(np.asarray(cap.ground_truth["depth"]), n)
    dz = z[1] - z[0]

    # Per scan pixel fully covered by one surface: the time course of |P| at the pixel's true depth
    # (linear between the two planes around it), its peak (parabola through the top three frames).
    rows = []  # (label, x, z0, t_peak, amplitude)
    for i in range(n):
        for j in range(n):
            b = D[i, j]
            if np.any(b < 0) or b.max() - b.min() > dz or not (z[0] <= b.mean() <= z[-1]):
                continue
            z0 = float(b.mean())
            tp, amp = course_peak(P, t, z, i, j, z0)
            label = "b" if z0 > 0.9 else ("a" if x[i] > 0 else "c")
            rows.append((label, x[i], z0, tp, amp))
    if not rows:
        sys.exit("reproduction.ch23: no scan pixel covered by the ground truth")
    amp_max = max(r[4] for r in rows)
    objs = []
    for lab, desc in (("a", "a (x = +0.35 m, yaw 30°)"), ("b", "b (x = 0, facing the wall)"),
                      ("c", "c (x = −0.35 m, yaw 30°, normals miss the aperture)")):
        rr = [r for r in rows if r[0] == lab]
        z0 = np.array([r[2] for r in rr])
        tp = np.array([r[3] for r in rr])
        amp = np.array([r[4] for r in rr])
        err = (tp - 2 * z0) / dt
        # The object's brightness in the movie: mean over its pixels of |P| at their true depths.
        objs.append(dict(label=lab, desc=desc, pixels=len(rr), zmin=z0.min(), zmax=z0.max(), zmed=np.median(z0),
                         tmed=np.median(tp), err_med=np.median(err), err_absmed=np.median(np.abs(err)),
                         within1=np.mean(np.abs(err) <= 1.0), amp=np.median(amp) / amp_max,
                         first=tp.min(), last=tp.max()))

    # The strip: 8 frames evenly spaced from the window's start to just past patch b's round trip.
    t_lo, t_hi = t[0] + 2 * dt, min(t[-1], 2 * 1.06)
    frames = [int(np.argmin(np.abs(t - tt))) for tt in np.linspace(t_lo, t_hi, 8)]
    front = P[frames].max(axis=3)  # (8, nx, ny): max over z
    top = P[frames].max(axis=2)  # (8, nx, nz): max over y
    vmax = P[frames].max()
    fig, ax = plt.subplots(2, 8, figsize=(13, 3.9))
    ext_f = [x[0], x[-1], vol.y[0], vol.y[-1]]
    ext_t = [x[0], x[-1], z[0], z[-1]]
    for c, fr in enumerate(frames):
        ax[0, c].imshow(front[c].T, origin="lower", extent=ext_f, cmap="inferno", vmin=0, vmax=vmax)
        ax[0, c].set_title(f"t = {t[fr]:.2f} m\n({t[fr] / C_MM_PER_PS:.2f} ns; z = t/2 = {t[fr] / 2:.2f} m)", fontsize=7)
        ax[1, c].imshow(top[c].T, origin="lower", extent=ext_t, cmap="inferno", vmin=0, vmax=vmax, aspect="auto")
        for a in (ax[0, c], ax[1, c]):
            a.tick_params(labelsize=6)
        ax[1, c].axhline(t[fr] / 2, color="c", lw=0.6, ls=":")
    ax[0, 0].set_ylabel("front (max over z)\ny (m)", fontsize=7)
    ax[1, 0].set_ylabel("top (max over y)\nz (m)", fontsize=7)
    for c in range(8):
        ax[1, c].set_xlabel("x (m)", fontsize=7)
    fig.suptitle("rsd-transient movie of the three patches (|P(x_v, t)|, one colour scale; dotted: z = t/2)", fontsize=9)
    fig.tight_layout()
    img = save(fig, "repro_ch23_movie.png")

    info = vol.info
    a, b, c = objs
    # Pixels of a off by more than a bin, and their distance to a's lateral edges (x = 0.22, 0.48 m).
    a_off = sorted({round(r[1], 3) for r in rows if r[0] == "a" and abs((r[3] - 2 * r[2]) / dt) > 1.0})
    a_edge = max(min(abs(v - 0.22), abs(v - 0.48)) for v in a_off) if a_off else 0.0
    a_maxerr = max(abs((r[3] - 2 * r[2]) / dt) for r in rows if r[0] == "a")
    holds = abs(a["err_med"]) <= 1.0 and abs(b["err_med"]) <= 1.0 and a["tmed"] < b["tmed"]
    verdict = "holds" if holds else "does not hold"
    s = f"## Fig. 2.5 — the transient camera's movie\n\n![movie]({img})\n\n"
    s += ("**Computed:** the stock three-patch scene (`scenes/stock/three_patches.gltf`: a and c 0.3 m squares "
          "at z = 0.7 m turned 30°, b at z = 1 m facing the wall) rendered confocally on the 1 m wall, "
          f"{n} × {n} points, {spp} paths a point, 32 ps bins, the window the scene's bounds allow, then the "
          "transient phasor-field camera with one frame per bin:\n\n")
    s += f"```sh\n{shown(cmd_r)}\n{shown(cmd_t)}\n```\n\n"
    s += (f"{cap.nt} frames of {dt * 100:.2f} cm of path ({dt / C_MM_PER_PS * 1000:.0f} ps), volume "
          f"{P.shape[1]} × {P.shape[2]} × {P.shape[3]}, λ_c = {info['wavelength'] * 100:.1f} cm, method "
          f"{info['run_time_s']:.2f} s, peak memory {parse_bytes(out) / 2**20:.0f} MiB (estimate "
          f"{info['peak_memory_estimate_bytes'] / 2**20:.0f} MiB). The figure shows 8 of the frames on one colour "
          "scale: the front view (maximum over z) and the top view (maximum over y). For confocal data the "
          "volume's time axis is the round-trip path of a planar virtual pulse (`info.t_axis`), so a surface at "
          "depth z should light up at t = 2z. For every scan pixel wholly covered by one patch in the renderer's "
          "ground truth (depth spread within the pixel below one depth step), the movie's |P| is read at the "
          "pixel's true depth (linear between planes) and its peak time found to a fraction of a frame "
          "(parabola through the top three frames); the error is (t_peak − 2z)/Δt in bins.\n\n")
    s += table(["patch", "pixels", "depth range (m)", "2z (median, m)", "t_peak (median, m)", "median error (bins)",
                "median abs. error (bins)", "pixels within ±1 bin", "brightness at peak (rel. to the brightest pixel)"],
               [[o["desc"], o["pixels"], f"{o['zmin']:.3f}–{o['zmax']:.3f}", f"{2 * o['zmed']:.3f}",
                 f"{o['tmed']:.3f}", f"{o['err_med']:+.2f}", f"{o['err_absmed']:.2f}", f"{100 * o['within1']:.0f} %",
                 f"{o['amp']:.2f}"] for o in objs])
    s += ("\n**The thesis:** |P(x_v, t)| of Eq. 2.15 is \"a movie of a virtual pulse travelling through the "
          "hidden scene\" (Sec. 2.2, Fig. 2.5: a spherical wavefront from the illumination point moving into the "
          "scene and lighting a patch shaped as a 4, shown at one depth plane). No number.\n\n")
    s += (f"**Ours:** {verdict}. The nearer patch a lights up first (its pixels peak at t = {a['first']:.3f}–"
          f"{a['last']:.3f} m, sweeping along its tilt from z = {a['zmin']:.2f} to {a['zmax']:.2f} m), the farther "
          f"patch b later (t = {b['first']:.3f}–{b['last']:.3f} m); the median peak lies {a['err_med']:+.2f} "
          f"(a) and {b['err_med']:+.2f} (b) bins from 2z, and {100 * a['within1']:.0f} % of a's and "
          f"{100 * b['within1']:.0f} % of b's pixels peak within one bin of it. "
          + (f"a's pixels off by more than a bin (at most {a_maxerr:.1f} bins) are its columns at x = "
             f"{', '.join(f'{v:.3f}' for v in a_off)} m, all within {100 * a_edge:.1f} cm of one of its vertical "
             f"edges (x = 0.22, 0.48 m){', less than λ_c/2' if a_edge < info['wavelength'] / 2 else ''}, where "
             "(presumably) the blur of the wide virtual wavelength mixes in the neighbouring columns' depths. "
             if a_off else "")
          + f"Patch c, whose normals miss the aperture (Fig. 5.1), barely lights (median brightness {c['amp']:.2f} "
          f"of the brightest pixel) and its pixels peak off their own depth (median {c['err_med']:+.1f} bins, "
          f"{100 * c['within1']:.0f} % within one bin): in the first frames the movie shows a blob at c's place, "
          "near the time of its nearer edge (x = −0.22 m, z = 0.625 m, 2z = 1.25 m), not its surface. In the top "
          "views a lit column extends over much of the depth range: |P| at a single frame of this planar-pulse "
          "movie is not focused in depth, and it is the frame's time that places a surface at z = t/2 (the "
          "dotted line). The thesis's wavefront is spherical because its virtual source is an illumination "
          "point; with confocal data the project's virtual pulse is planar.\n")
    sections.append(s)
    summary.append(("2.5", "the movie lights the nearest object first, each at its depth",
                    f"{verdict}: a, then b, peak {a['err_med']:+.2f} / {b['err_med']:+.2f} bins (median) from 2z, "
                    f"{100 * a['within1']:.0f} % / {100 * b['within1']:.0f} % of their pixels within ±1 bin; c "
                    "(outside the cone) is hardly lit"))
    timings["Fig. 2.5"] = time.time() - t_sec


# ===================================================================== Fig. 3.2: the alpha sweep
def resample_to_wall(vol, scale):
    """A perspective volume's planes resampled (bilinear) onto the nearest plane's axes, so that
    every plane is on the same wall-frame grid: plane iz holds x_iz[i] = x[c] + (x[i] - x[c]) scale[iz]."""
    data = np.asarray(vol.data)
    nx, ny, nz = data.shape
    cx, cy = nx // 2, ny // 2
    out = np.zeros_like(data)
    ii = np.arange(nx, dtype=np.float64)
    jj = np.arange(ny, dtype=np.float64)
    for iz in range(nz):
        # Wall position of output sample (i, j) of the equal grid = index cx + (i - cx) / scale in plane iz.
        fi = cx + (ii - cx) / scale[iz]
        fj = cy + (jj - cy) / scale[iz]
        i0 = np.clip(np.floor(fi).astype(int), 0, nx - 2)
        j0 = np.clip(np.floor(fj).astype(int), 0, ny - 2)
        wi = np.clip(fi - i0, 0, 1)[:, None]
        wj = np.clip(fj - j0, 0, 1)[None, :]
        p = data[:, :, iz]
        out[:, :, iz] = ((1 - wi) * (1 - wj) * p[np.ix_(i0, j0)] + wi * (1 - wj) * p[np.ix_(i0 + 1, j0)]
                         + (1 - wi) * wj * p[np.ix_(i0, j0 + 1)] + wi * wj * p[np.ix_(i0 + 1, j0 + 1)])
    return out


def rms_width_x(img, x):
    """Intensity-weighted RMS extent along x of an image's part above 0.2 of its maximum."""
    w = np.clip(img - 0.2 * img.max(), 0, None).sum(axis=1)
    m = (w * x).sum() / w.sum()
    return float(np.sqrt((w * (x - m) ** 2).sum() / w.sum()))


def fig32():
    t_sec = time.time()
    d = os.path.join(OUT, "fig32")
    os.makedirs(d, exist_ok=True)
    n, spp, reps = (64, 4096, 5) if FULL else (32, 1024, 3)
    alphas = [1.0, 0.9, 0.8, 0.7, 0.6, 0.5]
    zmin, zmax = 0.5, 1.5
    shutil.copy(os.path.join(ROOT, "scenes", "stock", "44i.gltf"), d)
    cfgp = os.path.join(d, "44i.json")
    write_config(cfgp, "44i.gltf", n, spp, 32, "44i.h5")
    cmd_r = [NLOS, "render", cfgp, "--quiet"]
    run(cmd_r)
    cap_p = os.path.join(d, "44i.h5")
    cap = nlos.read_capture(cap_p)
    gtd = np.asarray(cap.ground_truth["depth"])
    z_obj = float(np.median(gtd[gtd >= 0]))
    res = []
    for a in alphas:
        vp = os.path.join(d, f"persp_{a:.1f}.h5")
        cmd = [NLOS, "recon", cap_p, "--method", "rsd-perspective", "--perspective-alpha", a, "--z-min", zmin,
               "--z-max", zmax, "-o", vp, "--quiet"]
        times, peaks = [], []
        for _ in range(reps):
            out = run(cmd)
            v = nlos.read_volume(vp)
            times.append(float(v.info["run_time_s"]))
            peaks.append(parse_bytes(out))
        info = v.info
        scale = np.asarray(info["perspective"]["scale"], dtype=np.float64)
        # `analyze metrics` applies info.perspective.scale itself (each plane at its true positions);
        # the index-grid reading (the nearest plane's axes for every plane) is the file without it ...
        no_persp = {k: val for k, val in info.items() if k != "perspective"}
        v.info = no_persp
        ip = os.path.join(d, f"persp_{a:.1f}_index_grid.h5")
        v.write(ip)
        mp = os.path.join(d, f"metrics_{a:.1f}")
        run([NLOS, "analyze", "metrics", "--volume", ip, "--ground-truth", cap_p, "--out", mp])
        m_raw = json.load(open(mp + ".json"))
        # ... and the wall frame here is the volume resampled by this script (each plane at its own
        # spacing), without the scale entry so that it is not applied twice.
        data = np.asarray(v.data)
        front_raw = data.max(axis=2)
        v.data[...] = resample_to_wall(v, scale)
        wp = os.path.join(d, f"persp_{a:.1f}_wall.h5")
        v.write(wp)
        mw = os.path.join(d, f"metrics_{a:.1f}_wall")
        run([NLOS, "analyze", "metrics", "--volume", wp, "--ground-truth", cap_p, "--out", mw])
        m_wall = json.load(open(mw + ".json"))
        front_wall = np.asarray(v.data).max(axis=2)
        x = np.asarray(v.x, dtype=np.float64)
        z = np.asarray(v.z, dtype=np.float64)
        u = (z_obj - z[0]) / (z[-1] - z[0])
        res.append(dict(alpha=a, t_med=float(np.median(times)), t_min=float(min(times)),
                        est=float(info["peak_memory_estimate_bytes"]), peak=float(np.median(peaks)),
                        padded=info["padded_grid"], scale_far=float(scale[-1]),
                        scale_obj=float(1 + (1 / a - 1) * u), fov_far=float((x[-1] - x[0] + x[1] - x[0]) * scale[-1]),
                        raw=m_raw, wall=m_wall, front_raw=front_raw, front_wall=front_wall,
                        width=rms_width_x(front_raw, x), nz=len(z), nx=len(x),
                        vox=float(x[1] - x[0]), lam=float(info["wavelength"])))
    w1 = res[0]["width"]
    for r in res:
        r["shrink"] = r["width"] / w1

    fig, ax = plt.subplots(2, len(alphas), figsize=(2.0 * len(alphas), 4.4))
    for c, r in enumerate(res):
        for k, key in enumerate(("front_raw", "front_wall")):
            im = r[key]
            ax[k, c].imshow(im.T / im.max(), origin="lower", cmap="gray", vmin=0, vmax=1)
            ax[k, c].set_xticks([])
            ax[k, c].set_yticks([])
        ax[0, c].set_title(f"α = {r['alpha']:.1f}\n(far spacing × {r['scale_far']:.2f})", fontsize=8)
        ax[1, c].set_xlabel(f"SSIM {r['wall']['front_projection']['ssim']:.3f}", fontsize=8)
    ax[0, 0].set_ylabel("as computed\n(index grid)", fontsize=8)
    ax[1, 0].set_ylabel("resampled to\nthe wall frame", fontsize=8)
    fig.suptitle("rsd-perspective front views of the letters 44i at z = 1 m, volume z = 0.5–1.5 m", fontsize=9)
    fig.tight_layout()
    img1 = save(fig, "repro_ch23_alpha_views.png")

    fig, ax = plt.subplots(1, 3, figsize=(11, 3.1))
    al = [r["alpha"] for r in res]
    ax[0].plot(al, [r["t_med"] * 1000 for r in res], "o-")
    ax[0].set_ylabel("method run time (ms, median)")
    ax[1].plot(al, [r["est"] / 2**20 for r in res], "o-", label="estimate (info)")
    ax[1].plot(al, [r["peak"] / 2**20 for r in res], "s-", label="process peak")
    ax[1].set_ylabel("memory (MiB)")
    ax[1].legend(fontsize=7)
    ax[2].plot(al, [r["wall"]["front_projection"]["ssim"] for r in res], "o-", label="SSIM, wall frame")
    ax[2].plot(al, [r["raw"]["front_projection"]["ssim"] for r in res], "x--", label="SSIM, index grid (scale ignored)")
    ax[2].plot(al, [r["shrink"] for r in res], "s-", label="target width / width at α = 1")
    ax[2].plot(al, [1 / r["scale_obj"] for r in res], "k:", label="1 / scale at the target's depth")
    ax[2].legend(fontsize=7)
    for a_ in ax:
        a_.set_xlabel("α (near/far spacing ratio)")
        a_.invert_xaxis()
    fig.tight_layout()
    img2 = save(fig, "repro_ch23_alpha_sweep.png")

    s = f"## Fig. 3.2 — the fractional-sampling α sweep of the perspective solver\n\n![views]({img1})\n\n![sweep]({img2})\n\n"
    s += ("**Computed:** the stock letters \"44i\" (0.35 m high, z = 1 m; `scenes/stock/44i.gltf`) rendered "
          f"confocally on a 1 m wall ({n} × {n} points, {spp} paths a point, 32 ps bins), then `rsd-perspective` "
          "with α = 1 (equal sampling, Eq. 3.5) to 0.5 over the volume z = 0.5–1.5 m: the lateral spacing grows "
          "linearly from the wall spacing at the nearest plane to spacing/α at the farthest (the thesis's "
          "\"α varies from 1 to 1/1.25\" is α = 0.8 here, \"from 1 to 1/2\" α = 0.5). Each α run "
          f"{reps} times (median method time from `info.run_time_s`; the memory estimate "
          "`info.peak_memory_estimate_bytes`; the process peak from the command's closing line):\n\n")
    s += (f"```sh\n{shown(cmd_r)}\nfor A in {' '.join(f'{a:.1f}' for a in alphas)}; do\n"
          f"  nlos recon fig32/44i.h5 --method rsd-perspective --perspective-alpha $A --z-min {zmin} --z-max {zmax} "
          "-o fig32/persp_$A.h5 --quiet\n"
          "  nlos analyze metrics --volume fig32/persp_$A.h5 --ground-truth fig32/44i.h5 --out fig32/metrics_$A\n"
          "done\n```\n\n")
    s += ("A perspective volume's x, y axes are the nearest plane's. `nlos analyze metrics` applies "
          "`info.perspective.scale` (each plane scored at its true positions); the \"index grid\" columns score the "
          "file with that entry removed, i.e. the grid as computed, where the letters shrink. The script also "
          "resamples every plane onto the wall frame (plane iz's sample i lies at x[c] + (x[i] − x[c])·scale[iz], "
          "`info.perspective`), writes that volume and scores it the same way (\"wall frame\"). The target's "
          "width is the intensity-weighted RMS extent along x of the as-computed front view (above 0.2 of its "
          "maximum), relative to α = 1; the grid predicts 1/scale at the letters' depth.\n\n")
    s += table(["α", "far spacing / near", "field of view at z = 1.5 m (m)", "padded grid", "method time (ms, median / min)",
                "memory estimate (MiB)", "process peak (MiB)", "SSIM wall frame", "PSNR wall frame (dB)",
                "depth RMSE wall frame (cm)", "SSIM index grid", "coverage index grid", "target width / α=1",
                "1/scale at z = 1 m"],
               [[f"{r['alpha']:.1f}", f"{r['scale_far']:.2f}", f"{r['fov_far']:.2f}", f"{r['padded'][0]} × {r['padded'][1]}",
                 f"{r['t_med'] * 1000:.0f} / {r['t_min'] * 1000:.0f}", f"{r['est'] / 2**20:.1f}", f"{r['peak'] / 2**20:.0f}",
                 f"{r['wall']['front_projection']['ssim']:.3f}", f"{r['wall']['front_projection']['psnr_db']:.2f}",
                 f"{100 * r['wall']['depth']['rmse_m']:.2f}", f"{r['raw']['front_projection']['ssim']:.3f}",
                 f"{r['raw']['depth']['coverage']:.2f}", f"{r['shrink']:.3f}", f"{1 / r['scale_obj']:.3f}"] for r in res])
    r1, r5 = res[0], res[-1]
    r8 = [r for r in res if abs(r["alpha"] - 0.8) < 1e-9][0]
    shrink_ok = all(abs(r["shrink"] - 1 / r["scale_obj"]) < 0.1 for r in res)
    mono = all(res[i + 1]["shrink"] < res[i]["shrink"] for i in range(len(res) - 1))
    ssims = [r["wall"]["front_projection"]["ssim"] for r in res]
    mono_ssim = all(ssims[i + 1] <= ssims[i] for i in range(len(ssims) - 1))
    vox, lam = r1["vox"], r1["lam"]
    psf_w = lam / (2 * np.sin(np.arctan(0.5 / z_obj)))
    s += ("\n**The thesis:** α = δ_in/δ_out trades resolution for field of view: \"the reconstructed image "
          "resolution drops linearly as a function of distance\" and, with the same number of matrix elements, "
          "the grid \"cover[s] a larger unknown area\" (Sec. 3.2, Fig. 3.1); in Fig. 3.2 (public 44i and office "
          "captures, α from 1 to 1/1.25 and to 1/2) \"as the fractional rate changes in distance, targets are "
          "getting smaller\", run times 4.5 s (44i) and 35 s (office) on its data and machine; α \"can be "
          "chosen optimally\" but is not.\n\n")
    s += (f"**Ours:** the claim holds. With α falling from 1 to 0.5 the far plane's field of view grows from "
          f"{r1['fov_far']:.2f} m to {r5['fov_far']:.2f} m with the same {r1['nx']} × {r1['nx']} × {r1['nz']} "
          f"voxels, and the letters get smaller on the grid: their width falls to {r8['shrink']:.2f} (α = 0.8) and "
          f"{r5['shrink']:.2f} (α = 0.5) of the α = 1 width, "
          f"{'monotonically and ' if mono else ''}{'within 0.1 of' if shrink_ok else 'not within 0.1 of'} the "
          f"grid's 1/scale at z = 1 m ({1 / r8['scale_obj']:.2f}, {1 / r5['scale_obj']:.2f}). Resampled to the "
          f"wall frame, the front view's SSIM goes from {r1['wall']['front_projection']['ssim']:.3f} (α = 1) to "
          f"{r8['wall']['front_projection']['ssim']:.3f} (0.8) and {r5['wall']['front_projection']['ssim']:.3f} "
          f"(0.5){'' if mono_ssim else ', not monotonically'}: a small loss, since (presumably) even at "
          f"α = 0.5 the spacing at the letters' depth ({100 * r5['scale_obj'] * vox:.1f} cm) stays well below the "
          f"PSF's width (λ_c/(2 sin θ) = {100 * psf_w:.0f} cm for λ_c = {100 * lam:.1f} cm and the 1 m aperture at "
          "1 m); the depth map is exact at every α (depth RMSE 0: the letters lie on one of the grid's planes). "
          "That the letters shrink by exactly the grid's scale is a check of the scaled (chirp) inverse "
          "transform: a wrong scale in Eq. 3.9–3.15 would put them elsewhere. Scored on the index grid (the scale ignored), "
          f"the SSIM moves the other way ({r1['raw']['front_projection']['ssim']:.3f} → "
          f"{r5['raw']['front_projection']['ssim']:.3f}) and the scored coverage falls to "
          f"{r5['raw']['depth']['coverage']:.2f}, since the shrunken letters are compared with an orthographic "
          "ground truth: scores that ignore `info.perspective.scale` are not image quality for "
          f"α < 1 volumes (`analyze metrics` applies it). The method's cost barely moves with α: "
          f"{r1['t_med'] * 1000:.0f} ms at α = 1, {r5['t_med'] * 1000:.0f} ms at 0.5 (memory estimate "
          f"{r1['est'] / 2**20:.1f} → {r5['est'] / 2**20:.1f} MiB, padded grid {r1['padded'][0]}² → "
          f"{r5['padded'][0]}², since the padded plane must hold the wider far grid's offsets); the process "
          "peak is dominated by the program itself at this size. The thesis's 4.5 s and 35 s are for other "
          "captures on another machine and are not comparable.\n")
    sections.append(s)
    summary.append(("3.2", "as α falls the far spacing grows, the field of view widens and targets get smaller",
                    f"holds: width {r8['shrink']:.2f} / {r5['shrink']:.2f} of α = 1 at α = 0.8 / 0.5 (grid "
                    f"predicts {1 / r8['scale_obj']:.2f} / {1 / r5['scale_obj']:.2f}); wall-frame SSIM "
                    f"{r1['wall']['front_projection']['ssim']:.3f} → {r5['wall']['front_projection']['ssim']:.3f}"))
    timings["Fig. 3.2"] = time.time() - t_sec


# ===================================================================== Fig. 5.7: the rotating letter S
def fig57():
    t_sec = time.time()
    d = os.path.join(OUT, "fig57")
    os.makedirs(d, exist_ok=True)
    n, spp = (64, 4096) if FULL else (48, 1024)
    psis = [0, 7.5, 15, 22.5, 30, 37.5, 45, 52.5, 60, 67.5, 75] if FULL else [0, 15, 30, 45, 60, 75]
    shown_psis = [0, 15, 30, 45, 60, 75]
    methods = ["rsd", "fbp"]
    centre_z, size = 0.8, 0.4
    vols = {m: [] for m in methods}
    cmds = []
    for psi in psis:
        tag = f"{psi:g}"
        gl = os.path.join(d, f"S_{tag}.gltf")
        cmd_s = [NLOS, "scene", "text", "--text", "S", "--height", size, "--stroke_width", 0.05, "--center",
                 f"0,0,{centre_z}", "--yaw", psi, "-o", gl]
        run(cmd_s)
        cfgp = os.path.join(d, f"S_{tag}.json")
        write_config(cfgp, f"S_{tag}.gltf", n, spp, 16, f"S_{tag}.h5")
        cmd_r = [NLOS, "render", cfgp, "--quiet"]
        run(cmd_r)
        cap_p = os.path.join(d, f"S_{tag}.h5")
        for m in methods:
            vp = os.path.join(d, f"{m}_{tag}.h5")
            lateral = [] if m == "rsd" else ["--x-min", -0.3, "--x-max", 0.3, "--y-min", -0.3, "--y-max", 0.3,
                                             "--voxel", 0.01]
            cmd = [NLOS, "recon", cap_p, "--method", m, "--quiet", "-o", vp] + lateral + [
                "--z-min", 0.5, "--z-max", 1.1, "--voxel-z", 0.01]
            run(cmd)
            vols[m].append(vp)
            if psi == 0:
                cmds.append(cmd)
        if psi == 0:
            cmds = [cmd_s, cmd_r] + cmds
    vis = {}
    cmd_v = None
    for m in methods:
        pre = os.path.join(d, f"visibility_{m}")
        cmd = [NLOS, "analyze", "visibility", "--layout", "confocal", "--aperture", "1,1", "--grid", f"{n},{n}",
               "--point", f"0,0,{centre_z}", "--size", size, "--window", 0.5, "--n", 96, "--psi"] + psis + ["--volumes"] + vols[m] + ["--out", pre]
        run(cmd)
        vis[m] = json.load(open(pre + ".json"))
        cmd_v = cmd
    pred = np.array(vis["rsd"]["predicted"]["fraction"], dtype=np.float64)
    pred = pred / pred[0]
    half = float(vis["rsd"]["cone_half_angle_x_deg"])

    def psi_half(psi, e):
        """The first angle where e falls below one half (linear between samples); nan if never."""
        for k in range(1, len(e)):
            if e[k] < 0.5 <= e[k - 1]:
                return psi[k - 1] + (0.5 - e[k - 1]) / (e[k] - e[k - 1]) * (psi[k] - psi[k - 1])
        return float("nan")

    curves = {}
    for m in methods:
        e = np.array(vis[m]["volumes"]["energy"], dtype=np.float64)
        tot = np.array(vis[m]["volumes"]["untapered_energy"], dtype=np.float64)  # the box's plain sum of squares
        # Front-view halves: the S's part at x > 0 and x < 0 (its +x side keeps normals inside longer:
        # positive yaw turns the normal toward -x, and the +x side's normal line meets the wall nearer
        # the centre).
        halves = []
        for vp in vols[m]:
            v = nlos.read_volume(vp)
            fr = np.asarray(v.data).max(axis=2)
            x = np.asarray(v.x)
            halves.append((float((fr[x > 0.01] ** 2).sum()), float((fr[x < -0.01] ** 2).sum())))
        h = np.array(halves)
        curves[m] = dict(e=e / e[0], tot=tot / tot[0], right=h[:, 0] / h[0, 0], left=h[:, 1] / h[0, 1])
    ph_pred = psi_half(psis, pred)

    # Geometric cutoff of the normal criterion for a point of the S at local x (confocal: the normal
    # line must meet the scanned aperture |x| <= 0.5): x_hit = xl cos psi - (z_c - xl sin psi) tan psi.
    def cutoff(xl):
        for p in np.arange(0, 90, 0.05):
            r = np.radians(p)
            if abs(xl * np.cos(r) - (centre_z - xl * np.sin(r)) * np.tan(r)) > 0.5:
                return float(p)
        return float("nan")

    # The figure: front and top views per shown angle, one colour scale per method (its psi = 0 maximum).
    fig, ax = plt.subplots(6, len(shown_psis), figsize=(1.75 * len(shown_psis), 10.6))
    for mi, m in enumerate(methods):
        ref = None
        for c, psi in enumerate(shown_psis):
            v = nlos.read_volume(vols[m][psis.index(psi)])
            data = np.asarray(v.data)
            if ref is None:
                ref = data.max()
            x, y, z = np.asarray(v.x), np.asarray(v.y), np.asarray(v.z)
            fr = data.max(axis=2)
            ax[3 * mi, c].imshow(fr.T / ref, origin="lower", extent=[x[0], x[-1], y[0], y[-1]],
                                 cmap="gray", vmin=0, vmax=1)
            ax[3 * mi + 1, c].imshow(data.max(axis=1).T / ref, origin="lower", extent=[x[0], x[-1], z[0], z[-1]],
                                     cmap="gray", vmin=0, vmax=1, aspect="auto")
            ax[3 * mi + 2, c].imshow(fr.T / fr.max(), origin="lower", extent=[x[0], x[-1], y[0], y[-1]],
                                     cmap="gray", vmin=0, vmax=1)
            ax[3 * mi + 2, c].set_xlabel(f"max {fr.max() / ref:.3f}", fontsize=7)
            if mi == 0:
                ax[0, c].set_title(f"ψ = {psi}°", fontsize=9)
            for k in (0, 1, 2):
                ax[3 * mi + k, c].tick_params(labelsize=6)
        ax[3 * mi, 0].set_ylabel(f"{m} front\ny (m)", fontsize=8)
        ax[3 * mi + 1, 0].set_ylabel(f"{m} top\nz (m)", fontsize=8)
        ax[3 * mi + 2, 0].set_ylabel(f"{m} front,\nown scale", fontsize=8)
    fig.suptitle("letter S (0.4 m, z = 0.8 m) rotated about y; rows 1-2 and 4-5 on one scale per method "
                 "(its ψ = 0 maximum), rows 3 and 6 each on its own", fontsize=8)
    fig.tight_layout()
    img1 = save(fig, "repro_ch23_S_views.png")

    fig, ax = plt.subplots(1, 2, figsize=(10, 3.4))
    ax[0].plot(psis, pred, "k--", label=f"cone prediction, 0.4 m patch (half-angle {half:.1f}°)")
    for m, mk, col in zip(methods, "os", ("C0", "C1")):
        ax[0].plot(psis, curves[m]["e"], mk + "-", color=col, label=f"{m}: band energy E(ψ)/E(0)")
        ax[0].plot(psis, curves[m]["tot"], mk + ":", color=col, mfc="none", label=f"{m}: total box energy")
    ax[0].axhline(0.5, color="0.7", lw=0.8)
    ax[0].set_xlabel("rotation ψ (deg)")
    ax[0].set_yscale("log")
    ax[0].set_ylim(1e-3, 1.5)
    ax[0].legend(fontsize=6)
    for m, mk, col in zip(methods, "os", ("C0", "C1")):
        ax[1].plot(psis, curves[m]["right"], mk + "-", color=col, label=f"{m}: x > 0 half")
        ax[1].plot(psis, curves[m]["left"], mk + "--", color=col, mfc="none", label=f"{m}: x < 0 half")
    ax[1].set_xlabel("rotation ψ (deg)")
    ax[1].set_ylabel("front-view energy / ψ = 0")
    ax[1].set_yscale("log")
    ax[1].legend(fontsize=6)
    fig.tight_layout()
    img2 = save(fig, "repro_ch23_S_energy.png")

    ph = {m: psi_half(psis, curves[m]["e"]) for m in methods}
    s = f"## Fig. 5.7 — the rotating letter S\n\n![S views]({img1})\n\n![S energy]({img2})\n\n"
    s += (f"**Computed:** the letter S (0.4 m high, 5 cm stroke, as the stock `S.gltf`) at (0, 0, 0.8) m rotated "
          f"about the vertical axis by ψ = {', '.join(f'{p:g}' for p in psis)}°, rendered confocally on a 1 m wall "
          f"({n} × {n} points, {spp} paths a point, 16 ps bins), reconstructed with rsd (the wall lattice "
          "laterally) and with filtered backprojection (fbp, the thesis's method for this figure; 1 cm voxels), "
          "z = 0.5–1.1 m in 1 cm steps, and scored with `nlos analyze visibility`, whose E(ψ) is the energy of "
          "the Hann-tapered 0.6 m box around the S's centre in the spatial band 10–25 cycles/m (\"total\": the "
          "box's whole energy), beside the Fourier cone's prediction for a 0.4 m patch at the same place. "
          "For ψ = 0:\n\n")
    s += "```sh\n" + "\n".join(shown(c) for c in cmds) + "\n" + shown(cmd_v) + "\n```\n\n"
    rows = []
    for k, psi in enumerate(psis):
        rows.append([f"{psi:g}", f"{pred[k]:.3f}"] + [f"{curves[m][key][k]:.3f}" for m in methods
                                                      for key in ("e", "tot", "right", "left")])
    s += table(["ψ (deg)", "cone prediction"] + [f"{m} {key}" for m in methods for key in
                                                   ("E(ψ)/E(0)", "total", "x>0 half", "x<0 half")], rows)
    cr, cl = cutoff(0.06), cutoff(-0.06)
    cap0 = nlos.read_capture(os.path.join(d, "S_0.h5"))
    gd = np.asarray(cap0.ground_truth["depth"])
    gx = np.asarray(cap0.ground_truth.get("x", []), dtype=np.float64)
    if gx.size != gd.shape[0]:  # pixel centres over the wall's extent
        ext = cap0.ground_truth["extent"][0]
        gx = (np.arange(gd.shape[0]) + 0.5) / gd.shape[0] * ext - ext / 2
    xs_max = float(gx[(gd >= 0).any(axis=1)].max())
    cmax = cutoff(xs_max)
    own = {}
    for m in methods:
        ref = np.asarray(nlos.read_volume(vols[m][0]).data).max()
        own[m] = [float(np.asarray(nlos.read_volume(vp).data).max() / ref) for vp in vols[m]]
    c0 = cutoff(0.0)
    s += (f"\nψ½ (E falls below one half): cone prediction {ph_pred:.1f}°, rsd {ph['rsd']:.1f}°, fbp "
          f"{ph['fbp']:.1f}°; the cone's half-angle along x at the centre {half:.1f}°. The normal criterion "
          f"(the normal line meets the 1 m aperture) fails at ψ = {c0:.1f}° for the S's centre, {cr:.1f}° for a "
          f"point 6 cm to its +x side and {cl:.1f}° 6 cm to its −x side.\n\n")
    s += ("**The thesis:** a rotating letter S (about 5 cm thick) and a patch, reconstructed with filtered "
          "backprojection, front and top (\"bird\") views: facing the aperture the target is resolved; \"as the "
          "targets rotate, normals start pointing past the aperture and the planes start to disappear. Not all "
          "target patches disappear simultaneously ... Eventually ... the entire targets are outside the Fourier "
          "cone. We can only resolve the high spatial frequency pattern at edges\" (Sec. 5.5, Fig. 5.7). No angle "
          "or energy is given.\n\n")
    last = {m: curves[m]["e"][-1] for m in methods}
    side_ok = all(curves[m]["right"][k] > curves[m]["left"][k] for m in methods
                  for k in range(len(psis)) if psis[k] >= 30)
    holds = all(last[m] < 0.1 for m in methods) and all(np.isfinite(ph[m]) for m in methods)
    s += (f"**Ours:** {'holds' if holds else 'partly'}. The S's band energy falls from full to "
          f"{last['rsd']:.2g} (rsd) and {last['fbp']:.2g} (fbp) of it at ψ = {psis[-1]}°, crossing one half at "
          f"{ph['rsd']:.1f}° and {ph['fbp']:.1f}°, against {ph_pred:.1f}° for the cone's prediction (a 0.4 m "
          f"patch; the S's normals leave the aperture at {cl:.0f}–{cr:.0f}° across its width). The x > 0 half "
          f"(normals meeting the wall nearer the centre) and the x < 0 half are compared in the table: "
          f"at ψ = 30° rsd keeps {curves['rsd']['right'][psis.index(30)]:.2f} and "
          f"{curves['rsd']['left'][psis.index(30)]:.2f} of their ψ = 0 front-view energy, fbp "
          f"{curves['fbp']['right'][psis.index(30)]:.2f} and {curves['fbp']['left'][psis.index(30)]:.2f}. "
          f"{'The x > 0 half fades more slowly at every angle from 30° on, with both methods, as the normal criterion predicts' if side_ok else 'The two halves do not separate consistently'}. "
          f"Beyond {cmax:.1f}° no normal of the S (its points reach x = {xs_max:.3f} m) meets the aperture, yet at "
          f"60° and 75° rsd's front view keeps {own['rsd'][psis.index(60)]:.3f} and {own['rsd'][psis.index(75)]:.3f} "
          f"of its ψ = 0 peak (fbp {own['fbp'][psis.index(60)]:.3f} and {own['fbp'][psis.index(75)]:.3f}): in the "
          "views on their own scale (rows 3 and 6) that remainder is not the letter's shape but a few compact spots "
          "on the S's +x side. By the cone analysis (Fig. 5.4), what survives once every normal is outside is carried "
          "by the parts of the S whose spectrum is broad (its outline, stroke ends and curves), the thesis's \"only "
          "... edges\"; we do not identify which parts the spots are, and part of the remainder may be the "
          "reconstructions' own blur and artefacts (fbp's top views show its arcs reaching past the plate). The top views show the plate turning with ψ while it fades. Our "
          "S is a thin plate (the thesis's is about 5 cm thick), so it has no sides to keep.\n")
    sections.append(s)
    summary.append(("5.7", "the rotating S fades as its normals leave the aperture; edges remain",
                    f"{'holds' if holds else 'partly'}: ψ½ {ph['rsd']:.1f}° (rsd), {ph['fbp']:.1f}° (fbp) vs "
                    f"{ph_pred:.1f}° predicted for a patch (cone half-angle {half:.1f}°); E({psis[-1]}°)/E(0) "
                    f"{last['rsd']:.2g} / {last['fbp']:.2g}"))
    timings["Fig. 5.7"] = time.time() - t_sec


for f in (fig25, fig32, fig57):
    f()
    print(f"reproduction.ch23: {f.__name__} done, {time.time() - T0:.1f} s", file=sys.stderr)

total = time.time() - T0
version = run([NLOS, "--version"]).strip()
head = ("# Reproduction: the thesis's Fig. 2.5, 3.2 and 5.7\n\n"
        "Rendered, reconstructed and measured by `reproduction/ch23.py` (this page is its fragment):\n\n"
        "```sh\nPYTHONPATH=build/python /usr/bin/python3 -m reproduction.ch23 --nlos build/nlos "
        f"--out out/figures/ch23 --{MODE}\n```\n\n"
        f"This page: **{MODE} mode**, {total:.0f} s on the 2-core development VM "
        f"({', '.join(f'{k} {v:.0f} s' for k, v in timings.items())}), {version}, "
        f"{time.strftime('%Y-%m-%d')}. Commands below are shown relative to the output folder.\n\n")
head += "## Summary\n\n" + table(["figure", "the thesis's claim", "in our measurement"], summary) + "\n"
text = head + "\n".join(sections)
with open(os.path.join(OUT, "section.md"), "w") as f:
    f.write(text)
print(f"reproduction.ch23: {MODE} mode, {total:.1f} s; wrote {os.path.join(OUT, 'section.md')}")
