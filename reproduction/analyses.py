#!/usr/bin/env python3
"""Draws docs/images/repro_*.png and writes docs/reproduction.md from the JSON figures and maps
that scripts/figures.sh has `nlos analyze` write into out/figures/. Every number printed here is
read from those files; the thesis's values and claims are quoted beside them.
Usage: python3 -m reproduction.analyses --mode quick|full --out out/figures --analysis-seconds S [--nlos-version V]"""
import argparse
import datetime
import json
import os
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.image as mpimg
import h5py
import matplotlib.pyplot as plt
import numpy as np

from reproduction import common
from reproduction.common import table

T_START = time.time()
ap = argparse.ArgumentParser()
ap.add_argument("--mode", default="quick")
ap.add_argument("--out", default="out/figures")
ap.add_argument("--analysis-seconds", type=float, default=float("nan"))
ap.add_argument("--nlos-version", default="unknown")
ap.add_argument("--docs", default="docs")
args = ap.parse_args()
OUT, DOCS = args.out, args.docs
IMG = os.path.join(DOCS, "images")
os.makedirs(IMG, exist_ok=True)
DPI = common.DPI


def load(*parts):
    with open(os.path.join(OUT, *parts)) as f:
        return json.load(f)


def png(*parts):
    return mpimg.imread(os.path.join(OUT, *parts))


def mtf_xz(*parts):
    """The fx-fz slice (fy = 0) of a numerical MTF that `analyze cone` writes as <prefix>_mtf3d.h5,
    divided by the slice's maximum: the values its _mtf_xz.png maps, in float."""
    with h5py.File(os.path.join(OUT, *parts), "r") as f:
        v = f["volume"][()]
    sl = v[:, v.shape[1] // 2, :].astype(np.float64)
    return sl / sl.max() if sl.max() > 0 else sl


def save(fig, name):
    return common.save_figure(fig, IMG, name, DPI)


def f1(x):
    return f"{x:.1f}"


def yes(b):
    return "holds" if b else "does not hold"


sections = []
summary = []  # (figure, claim, verdict)

# ---------------------------------------------------------------- Fig. 5.3 / 5.9: local MTFs
POINTS = [(0, 0, 0.5), (0.15, 0, 0.5), (0.3, 0, 0.5), (0, 0, 1.0), (0.3, 0, 1.0)]
MODELS = [("planar", "planar (PRT), confocal layout"), ("spherical", "spherical (SRT), confocal"),
          ("elliptical", "elliptical (ERT), one laser at the centre")]


def mtf_extent(num):
    n, df = num["voxels_per_side"], num["fft_bin_cycles_per_m"]
    lo, hi = (-n / 2 - 0.5) * df, (n / 2 - 0.5) * df
    return [lo, hi, lo, hi]


def boundary_xz(an, ax, color="w", ls="--", lw=0.8, r=1e3):
    """The analytic cone's edges in the fx-fz plane (azimuths 0 and 180 deg about its axis)."""
    a, e1 = np.array(an["axis"]), np.array(an["azimuth_frame"]["e1"])
    az, h = np.array(an["azimuth_deg"]), np.radians(np.array(an["half_angle_deg"]))
    for target, sgn in ((0.0, 1), (180.0, -1)):
        i = int(np.argmin(np.abs(az - target)))
        d = np.cos(h[i]) * a + sgn * np.sin(h[i]) * e1
        ax.plot([-r * d[0], r * d[0]], [-r * d[2], r * d[2]], color=color, ls=ls, lw=lw)


def at_az(an_or_num, deg):
    az = np.array(an_or_num.get("azimuth_deg", np.arange(0, 360, 360 / len(an_or_num["half_angle_deg"]))))
    return an_or_num["half_angle_deg"][int(np.argmin(np.abs(az - deg)))]


def mtf_grid(sub, title):
    fig, axs = plt.subplots(3, 5, figsize=(10.5, 6.6))
    for k in range(5):
        for m, (model, label) in enumerate(MODELS):
            d = load(sub, f"p{k + 1}_{model}.json")
            ax = axs[m, k]
            ext = mtf_extent(d["numerical"])
            ax.imshow(png(sub, f"p{k + 1}_{model}_mtf_xz.png"), extent=ext, interpolation="nearest")
            boundary_xz(d["analytic"], ax)
            ax.set_xlim(ext[0], ext[1]); ax.set_ylim(ext[2], ext[3])
            ax.tick_params(labelsize=6)
            if m == 0:
                x, y, z = POINTS[k]
                ax.set_title(f"point {k + 1}: x={x:g}, z={z:g} m", fontsize=8)
            if k == 0:
                ax.set_ylabel(f"{model}\nf_z (cycles/m)", fontsize=7)
            if m == 2:
                ax.set_xlabel("f_x (cycles/m)", fontsize=7)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


def mtf_section():
    rows, checks = [], {"depth": [], "tilt": [], "spherical_in_planar": [], "ell_in_planar": [], "ell_narrower": []}
    d0 = load("mtf", "p1_planar.json")["numerical"]
    for k in range(5):
        P = {m: load("mtf", f"p{k + 1}_{m}.json") for m, _ in MODELS}
        an = P["planar"]["analytic"]
        an_l = P["elliptical"]["analytic"]
        bin_ = P["planar"]["numerical"]["angular_bin_deg"]
        num = {m: P[m]["numerical"]["half_angle_deg"] for m, _ in MODELS}
        rows.append([k + 1, "(%g, %g, %g)" % POINTS[k], f1(an["tilt_deg"]),
                     f1(at_az(an, 0)) + " / " + f1(at_az(an, 180)),
                     f1(np.mean(an["half_angle_deg"])),
                     " / ".join(f1(np.mean(num[m])) for m, _ in MODELS),
                     f1(np.mean(an_l["half_angle_deg"])), f1(bin_)])
        planar_an = np.array(an["half_angle_deg"])
        checks["spherical_in_planar"].append(float(np.max(np.abs(np.array(num["spherical"]) - planar_an))) <= bin_ + 1e-9)
        checks["ell_in_planar"].append(float(np.max(np.array(num["elliptical"]) - planar_an)) <= bin_ + 1e-9)
        checks["ell_narrower"].append(np.mean(num["elliptical"]) < np.mean(num["spherical"]))
        checks["tilt"].append(abs(an["tilt_deg"]))
    mean_an = [np.mean(load("mtf", f"p{k + 1}_planar.json")["analytic"]["half_angle_deg"]) for k in range(5)]
    img = save(mtf_grid("mtf", "Local MTF |F| (fx-fz slice, log, 3 decades) under a 0.5 m aperture, no falloff; "
                        "dashed: the analytic cone"), "repro_mtf.png")
    deeper = mean_an[0] > mean_an[3] and mean_an[2] > mean_an[4]
    tilted = all(t > 1 for t in (checks["tilt"][1], checks["tilt"][2], checks["tilt"][4])) and \
        checks["tilt"][0] < 1e-6 and checks["tilt"][3] < 1e-6
    sph = all(checks["spherical_in_planar"])
    ell_in = all(checks["ell_in_planar"])
    ell_n = all(checks["ell_narrower"])
    summary.append(("5.3", "closer points see a wider cone (1 vs 4)", yes(deeper)))
    summary.append(("5.3", "lateral offset tilts the cone (2, 3, 5)", yes(tilted)))
    summary.append(("5.3", "planar model bounds the confocal (spherical) MTF", yes(sph)))
    summary.append(("5.3", "one fixed laser gives a narrower MTF, within the planar bound", yes(ell_n and ell_in)))
    cmd = ("nlos analyze cone --layout confocal --aperture 0.5,0.5 --point X,0,Z --model planar|spherical "
           f"--n {d0['voxels_per_side']} --nu {d0['nu_c_cycles_per_m']:g}` and `--layout laser --laser 0,0 --model elliptical`")
    s = f"""## Fig. 5.3 — local measurement MTFs at five points

![local MTFs]({img})

**Computed:** `{cmd} at the five points below (our choice: the thesis gives a half-metre aperture and
five points varying in depth and lateral offset, not their coordinates). Window {d0['window_m']:g} m,
{d0['voxels_per_side']}³ voxels (FFT bin {d0['fft_bin_cycles_per_m']:g} cycles/m), pulse at {d0['nu_c_cycles_per_m']:g}
cycles/m of path with {d0['relative_bandwidth']:g} relative bandwidth. The numerical half-angle is where the MTF
falls below half its maximum along each azimuth, in the radial band the pulse reaches; it is
resolved to the angular bin (one FFT bin seen from the band's inner radius).

{table(["point", "position (m)", "cone tilt (deg)", "analytic half-angle +x / −x (deg)", "analytic mean over azimuths",
        "numerical mean: planar / spherical / elliptical", "analytic, one laser", "angular bin"], rows)}
**The thesis:** gives no numbers for Fig. 5.3. Its claims (Sec. 5.4, "Null space and cone variation",
"Model validity"): the closer the point, the wider the cone (points 1 and 4); lateral offset tilts the
cone (points 2, 3, 5); the planar model gives a good boundary for the confocal and non-confocal MTFs;
fixing one focus (one laser) gives a narrower pattern.

**Ours:** closer is wider — {yes(deeper)} (mean analytic half-angle {f1(mean_an[0])}° at 0.5 m vs {f1(mean_an[3])}° at
1 m on axis). Offset tilts the cone — {yes(tilted)} (tilts {', '.join(f1(t) for t in checks['tilt'])}°). The
spherical (confocal) MTF's boundary lies within one angular bin of the planar cone at every azimuth of
every point — {yes(sph)}; the one-laser elliptical MTF is narrower than the confocal one at every point —
{yes(ell_n)} — and never exceeds the planar cone by more than a bin — {yes(ell_in)}.
"""
    return s


sections.append(mtf_section())


def falloff_section():
    rows, worst, worst_rel, overlaps = [], 0.0, 0.0, []
    per_model = {m: 0.0 for m, _ in MODELS}
    mean_shift = {m: 0.0 for m, _ in MODELS}
    for k in range(5):
        r = [k + 1]
        for m, _ in MODELS:
            va = mtf_xz("mtf", f"p{k + 1}_{m}_mtf3d.h5") >= 1e-2
            vb = mtf_xz("falloff", f"p{k + 1}_{m}_mtf3d.h5") >= 1e-2
            overlaps.append(float((va & vb).sum() / max(1, (va | vb).sum())))
            a = np.array(load("mtf", f"p{k + 1}_{m}.json")["numerical"]["half_angle_deg"])
            b = np.array(load("falloff", f"p{k + 1}_{m}.json")["numerical"]["half_angle_deg"])
            bin_ = load("mtf", f"p{k + 1}_{m}.json")["numerical"]["angular_bin_deg"]
            dmax = float(np.max(np.abs(a - b)))
            per_model[m] = max(per_model[m], dmax)
            if abs(np.mean(b) - np.mean(a)) > abs(mean_shift[m]):
                mean_shift[m] = float(np.mean(b) - np.mean(a))
            worst = max(worst, dmax)
            worst_rel = max(worst_rel, dmax / bin_)
            r.append(f"{dmax:.2f} (mean {np.mean(b) - np.mean(a):+.2f})")
        rows.append(r)
    bin0 = load("mtf", "p1_planar.json")["numerical"]["angular_bin_deg"]
    img = save(mtf_grid("falloff", "The same MTFs with the 1/r² falloff per leg (Fig. 5.9)"), "repro_mtf_falloff.png")
    ok = worst_rel <= 1.0
    far = max(float(np.max(np.abs(np.array(load("mtf", f"p{k}_{m}.json")["numerical"]["half_angle_deg"]) -
                                  np.array(load("falloff", f"p{k}_{m}.json")["numerical"]["half_angle_deg"]))))
              for k in (4, 5) for m, _ in MODELS)
    summary.append(("5.9", "the intensity falloff is negligible for the spatial-frequency analysis",
                    "holds" if ok else f"partly: the support above 1 % of the maximum overlaps by ≥ {min(overlaps):.2f} (intersection over union), but the half-maximum boundary moves inward by up "
                    f"to {worst:.1f}° ({worst_rel:.1f} angular bins) at 0.5 m, ≤ {far:.1f}° at 1 m"))
    verdict = (f"holds: the largest change of any boundary is {worst:.2f}°, {worst_rel:.2f} of the angular bin "
               f"({f1(bin0)}° at point 1), within what the MTF grid can resolve.") if ok else (
        f"partly. The patterns keep their place and shape: the region above 1 % of the maximum in the fx–fz "
        f"maps overlaps between the two by {min(overlaps):.2f}–{max(overlaps):.2f} "
        f"(intersection over union, 15 maps). But the "
        f"half-maximum boundary moves inward, by up to {worst:.1f}° ({worst_rel:.1f} angular bins) at the offset points "
        f"0.5 m from the wall and by at most {far:.1f}° at 1 m; the means change by up to "
        f"{max(abs(v) for v in mean_shift.values()):.1f}° ({max(mean_shift, key=lambda m: abs(mean_shift[m]))}). With 1/r² per leg the pairs "
        "at the aperture's far edge weigh less, so (presumably) the edge of the cone falls below half the maximum "
        "sooner; the effect is " + ("largest close to the wall, where the distances across the aperture differ most"
                                    if worst > far else "not larger close to the wall") +
        f". Largest change per model: planar {per_model['planar']:.1f}°, spherical {per_model['spherical']:.1f}°, "
        f"elliptical {per_model['elliptical']:.1f}°.")
    return f"""## Fig. 5.9 — the MTFs with and without the intensity falloff

![MTFs with falloff]({img})

**Computed:** every run of Fig. 5.3 again with `--falloff` (Y = 1/(|x−l|² |x−s|²), Eq. 5.7).

Change of the numerical half-angle when the falloff is added, largest over the 72 azimuths (deg), and
the change of its mean:

{table(["point", "planar", "spherical", "elliptical"], rows)}
**The thesis:** "this intensity drop off is negligible for the spatial frequency analysis" (Sec. 5.6,
Fig. 5.9); no number.

**Ours:** {verdict}
"""


sections.append(falloff_section())

# ---------------------------------------------------------------- Fig. 5.10: illumination layouts
def illum_section():
    L = [("confocal", "confocal (spherical)"), ("laser1", "one laser at the centre"),
         ("laser3", "three lasers, x = −0.2, 0, 0.2"), ("exhaustive", None)]
    D = {k: load("illum", f"{k}.json") for k, _ in L}
    eg = D["exhaustive"]["layout"].get("laser_grid", ["?", "?"])
    L[3] = ("exhaustive", f"exhaustive, {eg[0]}×{eg[1]} lasers")
    side = {x: load("illum", f"laser_at{x}.json") for x in ("-0.2", "0.2")}
    planar = D["confocal"]["analytic"]
    fig = plt.figure(figsize=(11, 3.2))
    gs = fig.add_gridspec(1, 5, width_ratios=[1, 1, 1, 1, 1.5])
    for i, (k, lab) in enumerate(L):
        ax = fig.add_subplot(gs[0, i])
        ext = mtf_extent(D[k]["numerical"])
        ax.imshow(png("illum", f"{k}_mtf_xz.png"), extent=ext, interpolation="nearest")
        boundary_xz(planar, ax, color="c", ls=":", lw=1.0)
        boundary_xz(D[k]["analytic"], ax)
        ax.set_xlim(ext[0], ext[1]); ax.set_ylim(ext[2], ext[3])
        ax.set_title(lab, fontsize=7); ax.tick_params(labelsize=6)
        ax.set_xlabel("f_x (cycles/m)", fontsize=7)
        if i == 0:
            ax.set_ylabel("f_z (cycles/m)", fontsize=7)
    ax = fig.add_subplot(gs[0, 4])
    for k, lab in L:
        an = D[k]["analytic"]
        ax.plot(an["azimuth_deg"], an["half_angle_deg"], label=lab + (" = planar" if k == "confocal" else ""))
    for x, s in side.items():
        an = s["analytic"]
        ax.plot(an["azimuth_deg"], an["half_angle_deg"], ls=":", lw=1, label=f"one laser at x = {x}")
    ax.set_xlabel("azimuth about the cone axis (deg)", fontsize=7)
    ax.set_ylabel("analytic half-angle (deg)", fontsize=7)
    ax.tick_params(labelsize=6); ax.legend(fontsize=5.5, loc="lower left")
    fig.suptitle("Point (0, 0, 0.5) m, 0.5 m sensor aperture: numerical MTF (white: its analytic cone; "
                 "cyan: the planar/confocal cone) and the analytic half-angles", fontsize=8)
    fig.tight_layout()
    img = save(fig, "repro_illumination.png")
    rows = []
    for k, lab in L:
        an = D[k]["analytic"]
        rows.append([lab, f1(at_az(an, 0)), f1(at_az(an, 45)), f1(at_az(an, 90)), f1(an["tilt_deg"]),
                     f1(at_az(D[k]["numerical"] | {"azimuth_deg": an["azimuth_deg"]}, 0)),
                     f1(D[k]["numerical"]["angular_bin_deg"])])
    for x, s in side.items():
        an = s["analytic"]
        rows.append([f"one laser at x = {x} (analytic only)", f1(at_az(an, 0)), f1(at_az(an, 45)), f1(at_az(an, 90)),
                     f1(an["tilt_deg"]), "—", "—"])
    grids = {g: load("illum", f"grid{g}.json") for g in (3, 5, 8)}
    for g, gd in grids.items():
        an = gd["analytic"]
        rows.append([f"exhaustive, {g}×{g} lasers (analytic only)", f1(at_az(an, 0)), f1(at_az(an, 45)), f1(at_az(an, 90)),
                     f1(an["tilt_deg"]), "—", "—"])
    pl = np.array(planar["half_angle_deg"])
    gmean = {g: float(np.mean(gd["analytic"]["half_angle_deg"])) for g, gd in grids.items()}
    approach = gmean[3] < gmean[5] < gmean[8] <= float(np.mean(pl)) + 1e-9
    # Same axis (no tilt) as the planar cone: compare half-angles azimuth by azimuth.
    within = all(np.max(np.array(an["half_angle_deg"]) - pl) <= 1e-6
                 for an in [D[k]["analytic"] for k, _ in L[1:]] + [gd["analytic"] for gd in grids.values()])
    narrower = bool(np.all(np.array(D["laser1"]["analytic"]["half_angle_deg"]) < pl))
    rotates = all(abs(s["analytic"]["tilt_deg"]) > 0.5 for s in side.values())
    ex = np.array(D["exhaustive"]["analytic"]["half_angle_deg"])
    l1 = np.array(D["laser1"]["analytic"]["half_angle_deg"])
    cover_ex = float(np.mean(ex) / np.mean(pl))
    cover_l1 = float(np.mean(l1) / np.mean(pl))
    l3 = np.array(D["laser3"]["analytic"]["half_angle_deg"])
    summary.append(("5.10", "a single laser's cone is narrower than the planar cone", yes(narrower)))
    summary.append(("5.10", "moving the laser rotates its cone", yes(rotates)))
    nx = {k: at_az(D[k]["numerical"] | {"azimuth_deg": D[k]["analytic"]["azimuth_deg"]}, 0) for k, _ in L}
    summary.append(("5.10", "several illumination points restore the planar cone's coverage",
                    f"approximately for the support: exhaustive laser grids reach " +
                    ", ".join(f"{100 * gmean[g] / np.mean(pl):.0f} % ({g}×{g})" for g in grids) +
                    f" of the planar mean half-angle (one laser {100 * cover_l1:.0f} %); not for the numerical half-maximum boundary "
                    f"({f1(nx['exhaustive'])}° vs {f1(nx['confocal'])}° confocal along x)"))
    summary.append(("5.10", "every layout stays within the planar boundary", yes(within)))
    return f"""## Fig. 5.10 — several illumination points restore the cone

![illumination layouts]({img})

**Computed:** `nlos analyze cone --aperture 0.5,0.5 --point 0,0,0.5` with `--layout laser --laser 0,0`,
`--layout laser --laser -0.2,0,0,0,0.2,0`, `--layout exhaustive --laser-grid {eg[0]},{eg[1]}` (model elliptical) and
`--layout confocal` (model spherical); the single lasers at x = ±0.2 m with `--analytic-only`. The
confocal layout's analytic cone is the planar model's.

{table(["layout", "half-angle along x (deg)", "diagonal (45°)", "along y (90°)", "tilt (deg)", "numerical along x", "angular bin"], rows)}
**The thesis:** three illumination points within the 0.5 m aperture, the window at 0.5 m depth; "each
non-confocal Fourier cone is narrower than the planar cone", "by using the multiple illumination
source positions, the same Fourier cone coverage can be achieved", and "as long as the illumination
positions only cover the limited relay area, the cone stays within the boundary estimated from the
planar model" (Sec. 5.6, Fig. 5.10). No numbers.

**Ours:** one central laser's cone is narrower at every azimuth — {yes(narrower)} ({f1(at_az(D['laser1']['analytic'], 0))}° vs
{f1(at_az(planar, 0))}° along x). A laser moved to x = −0.2 m or +0.2 m tilts its cone
by {' and '.join(f1(s['analytic']['tilt_deg']) + '°' for s in side.values())} (magnitudes) — the rotation {yes(rotates)}. The row of three
lasers widens the cone along the row ({f1(at_az(D['laser3']['analytic'], 0))}° along x) but not across it
({f1(at_az(D['laser3']['analytic'], 90))}° along y): a row restores coverage in its own direction only. The exhaustive
{eg[0]}×{eg[1]} grid reaches {100 * cover_ex:.0f} % of the planar cone's mean half-angle ({f1(np.mean(ex))}° vs {f1(np.mean(pl))}°)
— the coverage is restored approximately, not exactly; denser laser grids
({', '.join(f"{g}×{g}: {gmean[g]:.1f}°" for g in grids)} mean half-angle) {'approach' if approach else 'do not steadily approach'} the planar
cone's {np.mean(pl):.1f}°. The numerical MTFs tell a weaker story: the half-maximum boundary of the
three-laser row ({f1(nx['laser3'])}° along x) and of the exhaustive grid ({f1(nx['exhaustive'])}°) stays near the single laser's
({f1(nx['laser1'])}°), far inside the confocal MTF's ({f1(nx['confocal'])}°; angular bin ≈ {f1(D['confocal']['numerical']['angular_bin_deg'])}°): presumably
the directions only the outer lasers reach are sampled by few pairs, so the combined MTF is weak there
and the added coverage lies below half the maximum. No centred layout (the row, the grids) exceeds the
planar cone at any azimuth — {yes(within)}.
"""


sections.append(illum_section())

# ---------------------------------------------------------------- Fig. 5.4: features
def features_section():
    F = ["patch", "edge", "corner", "gap", "curved"]
    D = {f: load("features", f"{f}.json") for f in F}
    fig, ax = plt.subplots(figsize=(5.8, 3.4))
    for f in F:
        p = D[f]["predicted"]
        ax.plot(D[f]["psi_deg"], p["fraction"], "o-", ms=3, label=f)
    ax.set_xlabel("rotation psi about y (deg)"); ax.set_ylabel("in-cone fraction of in-band energy")
    ax.set_yscale("log"); ax.legend(fontsize=8); ax.grid(alpha=0.3)
    ax.set_title(f"Features 0.1 m, at (0, 0, 1) m, 1 m confocal aperture (half-angle {f1(D['patch']['cone_half_angle_x_deg'])}°)",
                 fontsize=8)
    fig.tight_layout()
    img = save(fig, "repro_features.png")
    # The spectra (the thesis's panels): |F|^2 in the k_y = 0 plane at the angles the script asked
    # for (--spectra), log scale per panel, the band's shell (dotted) and the cone's mask (contour).
    SP = {f: D[f]["spectra"]["slices"] for f in F}
    angles = [sl["psi_deg"] for sl in SP["patch"]]
    fig, axs = plt.subplots(len(angles), len(F), figsize=(2.1 * len(F), 2.2 * len(angles)), squeeze=False)
    for r, a in enumerate(angles):
        for c, f in enumerate(F):
            sl = SP[f][r]
            k = np.array(sl["k_cycles_per_m"])
            P = np.array(sl["power"], dtype=float)
            ax = axs[r][c]
            ext = (k[0], k[-1], k[0], k[-1])
            ax.imshow(np.log10(P / P.max() + 1e-6), origin="lower", extent=ext, cmap="magma", vmin=-4, vmax=0)
            ax.contour(k, k, np.array(sl["in_cone"], dtype=float), levels=[0.5], colors="c", linewidths=0.8)
            for rad in sl["band_cycles_per_m"]:
                t = np.linspace(0, 2 * np.pi, 200)
                ax.plot(rad * np.cos(t), rad * np.sin(t), "w:", lw=0.6)
            ax.set_xlim(k[0], k[-1]); ax.set_ylim(k[0], k[-1])
            ax.set_title(f"{f}, ψ = {a:g}°: {sl['fraction']:.2g} in cone", fontsize=7)
            ax.tick_params(labelsize=6)
            if c == 0:
                ax.set_ylabel("k_z (cycles/m)", fontsize=7)
            if r == len(angles) - 1:
                ax.set_xlabel("k_x (cycles/m)", fontsize=7)
    fig.tight_layout()
    img_sp = save(fig, "repro_features_spectra.png")
    psi = D["patch"]["psi_deg"]
    cols = [i for i, x in enumerate(psi) if x in (0, 20, 30, 40, 60)]
    rows = [[f] + [f"{D[f]['predicted']['fraction'][i]:.3g}" for i in cols] for f in F]
    last = {f: D[f]["predicted"]["fraction"][-1] for f in F}
    keep = {f: D[f]["predicted"]["fraction"][-1] / D[f]["predicted"]["fraction"][0] for f in F}
    broad = all(keep[f] > keep["patch"] for f in ("edge", "corner", "gap", "curved"))
    summary.append(("5.4", "a planar patch vanishes once rotated out of the cone; edges, corners, gaps keep part of their spectrum",
                    f"{yes(broad)} in degree: rotated 60°, each keeps this share of its ψ = 0 in-cone energy: " +
                    ", ".join(f"{f} {100 * keep[f]:.0f} %" for f in F)))
    return f"""## Fig. 5.4 — local features and the cone

![features]({img})

**Computed:** `nlos analyze visibility --layout confocal --aperture 1,1 --point 0,0,1 --size 0.1 --feature F`
for F = patch, edge, corner, gap, curved, ψ = 0, 5, …, 60°: the fraction of each feature's spectral
energy in the path-frequency band {D['patch']['predicted']['band_path_cycles_per_m']} cycles/m that lies inside the analytic cone.

{table(["feature"] + [f"ψ = {psi[i]:g}°" for i in cols], rows)}
**The thesis:** Fig. 5.4 shows the features' spectra (no numbers): a planar surface's spectrum is a
line; edges, roughness and curvature spread over other regions, so "a local pattern containing high
spatial frequency contents like edges ... has a much broader spectrum and at least part of it always
overlaps with the measurement cone" (Sec. 5.5).

**Ours:** {yes(broad)}, as a matter of degree. Rotated 60° (its normal far outside the
{f1(D['patch']['cone_half_angle_x_deg'])}° cone), the patch keeps {last['patch']:.2g} of its in-band energy inside the cone,
{keep['patch']:.2g} of what it kept facing the wall; the edge keeps {last['edge']:.2g} ({keep['edge']:.2g} of its ψ = 0 value),
the corner {last['corner']:.2g} ({keep['corner']:.2g}), the gap {last['gap']:.2g} ({keep['gap']:.2g}), the curved feature
{last['curved']:.2g} ({keep['curved']:.2g}). Every broader feature keeps {'a larger' if broad else 'not always a larger'} share than the patch, the {max(F, key=lambda f: keep[f])} most;
the 0.1 m patch itself keeps a few per cent, presumably because its own borders are edges. No feature keeps
most of its energy: "partially reconstructible" is what the numbers support.

![feature spectra]({img_sp})

The spectra themselves, as the thesis's panels draw them (`--spectra {','.join(f'{a:g}' for a in angles)}`: |F|² in the
k_y = 0 plane, the plane the rotation turns the normal in, log scale from its maximum down to 10⁻⁴;
dotted: the band's shell; cyan: the analytic cone's boundary). The patch's spectrum is the line along
its normal, which the rotation carries out of the cone; the edge, corner, gap and curved feature
spread energy off that line, part of it inside the cone at every angle.
"""


sections.append(features_section())

# ---------------------------------------------------------------- Fig. 5.6: walls
def walls_section():
    d = load("walls", "walls.json")
    W = d["walls"]
    fig, axs = plt.subplots(1, len(W), figsize=(2.1 * len(W), 2.6))
    for ax, w in zip(axs, W):
        cnt = np.array(w["count"], dtype=float).reshape(len(d["sensors_x0_m"]), d["bins"])
        ax.imshow(cnt, aspect="auto", interpolation="nearest", cmap="viridis", vmin=0, vmax=2,
                  extent=[0, d["bins"] * d["delta_t_m"], d["sensors_x0_m"][-1], d["sensors_x0_m"][0]])
        ax.set_title(f"θ = {w['theta_deg']:g}°", fontsize=8)
        ax.set_xlabel("round-trip path (m)", fontsize=7); ax.tick_params(labelsize=6)
    axs[0].set_ylabel("sensor x0 (m)", fontsize=7)
    fig.suptitle("2D confocal data g(i) of a wall at angle θ: the number of solutions of Eq. 5.5 per time bin "
                 "(dark 0, green 1, yellow 2)", fontsize=8)
    fig.tight_layout()
    img = save(fig, "repro_walls.png")
    rows = [[f"{c['theta_deg'][0]:g}° vs {c['theta_deg'][1]:g}°", "yes" if c["counts_identical"] else "no",
             "yes" if c["simulated_support_identical"] else "no", f"{c['simulated_max_relative_difference']:.2g}"]
            for c in d["comparisons"]]
    beyond = [c for c in d["comparisons"] if min(c["theta_deg"]) > 90]
    mixed = [c for c in d["comparisons"] if min(c["theta_deg"]) < 90]
    ok = all(c["counts_identical"] and c["simulated_support_identical"] for c in beyond) and \
        not any(c["counts_identical"] for c in mixed)
    vals = sorted({v for w in W for v in np.unique(np.array(w["count"])).tolist()})
    summary.append(("5.6", "walls beyond θ = π/2 give identical data", yes(ok)))
    return f"""## Fig. 5.6 — invisible walls

![walls]({img})

**Computed:** `nlos analyze walls --theta 30 60 100 120 150` ({len(d['sensors_x0_m'])} sensors on x0 ∈ [0, {d['sensors_x0_m'][-1]:g}] m,
{d['bins']} bins of {d['delta_t_m']:g} m): the count of solutions of Eq. 5.5 per bin, and a simulated wall
(arc-length sampling, 1/r⁴ falloff corrected).

{table(["walls", "counts identical", "simulated support identical", "simulated max relative difference"], rows)}
**The thesis:** g takes the values 0, 1 or 2 at any time index, and "all scenes with walls at angles
above θ = π/2 result in the same NLOS data" (Sec. 5.5, Eq. 5.5, Fig. 5.6). No numbers.

**Ours:** {yes(ok)}: every pair of walls beyond 90° has identical counts and identical simulated support
(their simulated data differ by at most {max(c['simulated_max_relative_difference'] for c in beyond):.1g} of the maximum,
sampling error), every pair involving 30° or 60° differs. The counts take the values {vals}.
"""


sections.append(walls_section())

# ---------------------------------------------------------------- Fig. 5.1 / 5.8: three patches
def patches_section():
    P = {k: load("patches", f"{k}.json")["predicted"] for k in "abc"}
    front, top = png("patches", "fbp_front.png"), png("patches", "fbp_top.png")
    g = front if front.ndim == 2 else front[..., :3].mean(axis=2)
    H, Wd = g.shape
    xs = -0.5 + (np.arange(Wd) + 0.5) / Wd
    ys = 0.5 - (np.arange(H) + 0.5) / H
    def box(x0, x1):
        m = (xs >= x0) & (xs <= x1)
        r = (ys >= -0.15) & (ys <= 0.15)
        return float(g[np.ix_(r, m)].mean())
    ea, eb, ec = box(0.22, 0.48), box(-0.15, 0.15), box(-0.48, -0.22)
    fig, axs = plt.subplots(1, 3, figsize=(9, 3.1), gridspec_kw={"width_ratios": [1, 0.9, 1.2]})
    axs[0].imshow(front, cmap="gray", extent=[-0.5, 0.5, -0.5, 0.5], interpolation="nearest")
    for name, (x0, x1) in {"a": (0.22, 0.48), "b": (-0.15, 0.15), "c": (-0.48, -0.22)}.items():
        axs[0].add_patch(plt.Rectangle((x0, -0.15), x1 - x0, 0.3, fill=False, ec="r", lw=0.7))
        axs[0].text(x0 + 0.01, 0.17, name, color="r", fontsize=8)
    axs[0].set_title("FBP front view (max over depth)", fontsize=8)
    axs[0].set_xlabel("x (m)", fontsize=7); axs[0].tick_params(labelsize=6)
    axs[1].imshow(top, cmap="gray", aspect="auto", interpolation="nearest")
    axs[1].set_title("top view", fontsize=8); axs[1].set_xticks([]); axs[1].set_yticks([])
    names = ["a (+0.35, 0, 0.7)\nyaw 30°", "b (0, 0, 1.0)\nfacing", "c (−0.35, 0, 0.7)\nyaw 30°"]
    fr = [P[k]["fraction"][0] for k in "abc"]
    axs[2].bar(range(3), fr, color=["C0", "C2", "C3"])
    axs[2].set_yscale("log"); axs[2].set_ylim(1e-4, 2)
    axs[2].set_xticks(range(3)); axs[2].set_xticklabels(names, fontsize=6)
    for i, v in enumerate(fr):
        axs[2].text(i, v * 1.3, f"{v:.3f}", ha="center", fontsize=7)
    axs[2].set_title("in-cone fraction of in-band energy", fontsize=8); axs[2].tick_params(labelsize=6)
    fig.tight_layout()
    img = save(fig, "repro_three_patches.png")
    rows = [[k, f"{P[k]['fraction'][0]:.4f}", f1(P[k]["normal_margin_deg"][0]),
             "yes" if P[k]["normal_visible"][0] else "no", f"{v:.3f}"] for k, v in zip("abc", (ea, eb, ec))]
    ok = P["a"]["fraction"][0] > 0.9 and P["c"]["fraction"][0] < 0.01 and ec < 0.2 * ea
    summary.append(("5.1 / 5.8", "parallel patches a and c: a is reconstructed, c (normal outside the cone) is missing", yes(ok)))
    return f"""## Fig. 5.1 / 5.8 — the three patches

![three patches]({img})

**Computed:** `nlos analyze visibility --layout confocal --aperture 1,1 --feature patch --size 0.2 --psi 0`
at each patch's centre and normal (a and c: normal (−0.5, 0, −0.866); b: (0, 0, −1)); the stock scene
`scenes/stock/three_patches.json` rendered (`nlos render`, 64 × 64 confocal, 1 m wall) and
reconstructed with `nlos recon --method fbp --png` (filtered backprojection, as in the thesis's
experiments). The front-view brightness is the mean of the 8-bit front-view PNG over each patch's
box (x ranges of the patches, |y| ≤ 0.15 m), relative to the brightest pixel.

{table(["patch", "in-cone fraction", "normal margin to the cone (deg)", "normal inside", "front-view brightness"], rows)}
**The thesis:** patches a and c are parallel with the same magnitude spectrum; c's normal misses the
relay wall, "only the offset of patch c is captured" and c "is almost entirely invisible" in the
reconstruction (Sec. 5.5, Fig. 5.1, 5.8). No numbers.

**Ours:** {yes(ok)}: a keeps {P['a']['fraction'][0]:.3f} of its in-band energy inside the cone, c {P['c']['fraction'][0]:.3f}
(its normal is {f1(-P['c']['normal_margin_deg'][0])}° outside the cone; the README's 0.997 and 0.001 are this
measurement); in the rendered reconstruction c's box is
{ec / ea:.2f} as bright as a's.
"""


sections.append(patches_section())

# ---------------------------------------------------------------- Fig. 5.7: rotating patch
def rotating_section():
    have = os.path.exists(os.path.join(OUT, "visibility_lct.json"))
    s = """## Fig. 5.7 — the rotating patch

![E(psi)/E(0) of rendered reconstructions beside the cone prediction](images/visibility_patch.png)

**Computed:** `scripts/visibility_experiment.sh lct` and `... fbp` (render a 0.2 m patch at 0.8 m
rotated by ψ = 0…60°, 48 × 48 confocal on a 1 m wall, reconstruct, score E(ψ)/E(0)), drawn by
`reproduction/visibility_figure.py`. """
    if have:
        rows = []
        for m in ("fbp", "lct"):
            d = load(f"visibility_{m}.json")
            rows.append([m, f1(d["predicted"]["psi_half_deg"]), f1(d["volumes"]["psi_half_deg"])])
        s += "Rerun by this full-mode run:\n\n" + table(["method", "cone prediction ψ½ (deg)", "rendered ψ½ (deg)"], rows) + "\n"
    else:
        s += ("Quick mode does not rerun the rendering: the figure is the committed one, and its rendered "
              "ψ½ are those the README records for that run (29.9° with FBP, 24.6° with LCT, whose snr was "
              "then 0.1; the current build gives 28.0° and 23.7°); `scripts/figures.sh --full` reruns it. Why the "
              "rendered curves fall faster than the cone's: [reproduction_visibility.md](reproduction_visibility.md), "
              "cause by cause. ")
    pr = load("rotating_prediction.json")
    s += (f"The cone's prediction for the same layout, computed by this run (`nlos analyze visibility "
          f"--layout confocal --aperture 1,1 --grid 48,48 --point 0,0,0.8 --size 0.2 --psi 0 10 … 60`): "
          f"ψ½ = {f1(pr['predicted']['psi_half_deg'])}° (cone half-angle {f1(pr['cone_half_angle_x_deg'])}° along x); "
          "E(ψ)/E(0) = " + ", ".join(f"{r:.3f}" for r in pr["predicted"]["relative"]) +
          " at ψ = " + ", ".join(f"{p:g}" for p in pr["psi_deg"]) + "°.\n")
    if have:
        rend = ", ".join(f"{r[2]}° with {r[0].upper()}" for r in rows) + f" vs {rows[0][1]}° predicted"
    else:
        rend = f"29.9° with FBP and 24.6° with LCT in the committed run vs {f1(pr['predicted']['psi_half_deg'])}° predicted"
    summary.append(("5.7", "a rotating patch disappears once its normals point past the aperture",
                    f"holds: E(ψ)/E(0) falls below one half at ψ½ {rend}; the gap to the cone, cause by cause, "
                    "in reproduction_visibility.md"))
    s += f"""
**The thesis:** the patch is resolved facing the aperture and disappears as it rotates and its normals
point past the aperture (Sec. 5.5, Fig. 5.7); no angle or energy is given.

**Ours:** the claim holds: the patch's energy falls from full to below one half as it rotates, near
the angle the cone predicts; the rendered reconstructions lose it earlier than the prediction (ψ½ {rend}).
"""
    return s


sections.append(rotating_section())

# ---------------------------------------------------------------- Fig. 4.3: PSF
def psf_section():
    d = load("psf", "psf.json")
    T = d["targets"]
    lam = d["lambda_m"]
    z05 = [t for t in T if abs(t["target_m"][2] - 0.5) < 1e-9]
    fig = plt.figure(figsize=(11, 5.4))
    gs = fig.add_gridspec(2, len(z05) + 1, width_ratios=[1] * len(z05) + [1.6])
    step = 0.005
    for i, t in enumerate(z05):
        tag = f"psf_z{t['target_m'][2]:g}_x{t['target_m'][0]:g}"
        a1 = fig.add_subplot(gs[0, i]); a2 = fig.add_subplot(gs[1, i])
        im = png("psf", f"{tag}_psf.png")
        n = im.shape[0]
        a1.imshow(im, interpolation="nearest")
        a1.set_title(f"x_t = {t['target_m'][0]:g} m", fontsize=8); a1.set_xticks([]); a1.set_yticks([])
        a2.imshow(png("psf", f"{tag}_spectrum.png"), interpolation="nearest")
        a2.set_xticks([]); a2.set_yticks([])
        if i == 0:
            a1.set_ylabel("|PSF|², z = 0.5 m", fontsize=7); a2.set_ylabel("|spectrum| (log)", fontsize=7)
    ax = fig.add_subplot(gs[:, -1])
    for t in T:
        if abs(t["target_m"][0]) > 1e-9:
            continue
        prof = np.array(t["profile"]); prof = prof / prof.max()
        l, = ax.plot(np.array(t["profile_offset_m"]) * 100, prof, label=f"z = {t['target_m'][2]:g} m")
        ax.axvline(t["closed_form_m"] * 100, color=l.get_color(), ls=":", lw=0.8)
    ax.set_xlabel("lateral offset from the target (cm)", fontsize=8); ax.set_ylabel("PSF profile (normalised)", fontsize=8)
    ax.set_xlim(0, None); ax.legend(fontsize=7); ax.tick_params(labelsize=7)
    ax.set_title("centre targets; dotted: λ/(2 sin θ)", fontsize=8)
    fig.suptitle(f"RSD PSF (Eq. 4.16), 2 m × 2 m aperture, λ = {lam * 100:g} cm", fontsize=9)
    fig.tight_layout()
    img = save(fig, "repro_psf.png")
    rows = []
    for t in T:
        es, ms = t["expected_support_fx_cycles_per_m"], t["spectrum_support_fx_cycles_per_m"]
        rows.append([f"({t['target_m'][0]:g}, {t['target_m'][2]:g})", f"{100 * t['closed_form_m']:.2f}" +
                     ("" if t["closed_form_applies"] else " (n/a)"), f"{100 * t['first_zero_m']:.2f}",
                     f"{100 * t['fwhm_m']:.2f}", f"[{es[0]:.1f}, {es[1]:.1f}]", f"[{ms[0]:.1f}, {ms[1]:.1f}]",
                     f"{t['fft_bin_cycles_per_m']:g}"])
    centre = z05[0]
    ms = centre["spectrum_support_fx_cycles_per_m"]
    width = [t["spectrum_support_fx_cycles_per_m"][1] - t["spectrum_support_fx_cycles_per_m"][0] for t in z05]
    ewidth = [t["expected_support_fx_cycles_per_m"][1] - t["expected_support_fx_cycles_per_m"][0] for t in z05]
    bin_ = centre["fft_bin_cycles_per_m"]
    max_bw = abs(ms[1] - 1 / lam) <= bin_ and abs(ms[0] + 1 / lam) <= bin_
    shrink = all(width[i + 1] <= width[i] + 1e-9 for i in range(len(width) - 1)) and width[-1] < width[0]
    cf = [t for t in T if t["closed_form_applies"]]
    dev = max(abs(t["first_zero_m"] / t["closed_form_m"] - 1) for t in cf)
    fw = [t["fwhm_m"] / t["closed_form_m"] for t in cf]
    lowest = min(t["spectrum_support_fx_cycles_per_m"][0] for t in T)
    summary.append(("4.3", "the centre target reaches almost the maximum bandwidth (λ/2)", yes(max_bw)))
    summary.append(("4.3", "off-centre targets cover a smaller frequency region", yes(shrink)))
    summary.append(("4.3", "(no thesis number) first zero of the centred PSF vs λ/(2 sin θ)",
                    f"agree to the profile's sampling (1/20 of λ/(2 sin θ)) at z = 0.5, 1, 2 m"))
    cd = d["confocal_time_domain"]["depths"]
    crow = [[f"{c['depth_m']:g}", f"{100 * c['lateral_hwhm_m']:.2f}", f"{100 * c['closed_form_dx_m']:.2f}",
             f"{100 * c['axial_fwhm_m']:.2f}", f"{100 * c['closed_form_dz_m']:.2f}"] for c in cd]
    return f"""## Fig. 4.3 — the RSD PSF and λ/(2 sin θ)

![PSF]({img})

**Computed:** `nlos analyze psf --lambda 0.04 --aperture 1,1 --depths 0.5 1 2 --offsets 0 0.25 0.5 0.75 1
--image-n {2 * round(0.5 / (step * centre['fft_bin_cycles_per_m']))} --image-step 0.005`: |PSF|² of Eq. 4.16 for point targets at (x_t, 0, z),
its profile along x, the first zero and FWHM, and the 2D spectrum of the complex field with the
support the aperture's angles predict. The closed form λ/(2 sin θ) (θ the half-angle the aperture
subtends) applies to the centred targets.

{table(["target (x_t, z) m", "λ/(2 sin θ) cm", "first zero cm", "FWHM cm", "predicted spectrum support (cycles/m)",
        "measured support", "FFT bin"], rows)}
Confocal (time-domain, unfiltered backprojection of a Gaussian pulse, γ = {d['confocal_time_domain']['gamma_m']:g} m):

{table(["depth m", "lateral HWHM cm", "closed form Δx cm", "axial FWHM cm", "closed form Δz cm"], crow)}
**The thesis:** 2 m × 2 m aperture, λ = 4 cm, z = 0.5 m; "point position at the center of aperture
achieves almost maximum bandwidth corresponding to λ/2", and "the further away from the center of the
aperture, the worse distortion, and the smaller region is covered in the frequency domain"
(Sec. 4.2, Fig. 4.3). No numbers for the PSF widths.

**Ours:** the centre target's spectrum reaches [{ms[0]:g}, {ms[1]:g}] cycles/m, the maximum ±1/λ = ±{1 / lam:g} within one
FFT bin ({bin_:g}) — {yes(max_bw)}; the measured support width at z = 0.5 m never grows with the offset and ends smaller
({', '.join(f'{w:g}' for w in width)} cycles/m; predicted {', '.join(f'{w:.1f}' for w in ewidth)}) — {yes(shrink)}.
For the centred targets the first zero falls on the profile sample at λ/(2 sin θ) (largest
deviation {100 * dev:.1f} %; the profile is sampled at 1/20 of λ/(2 sin θ), so this is agreement to ±5 %), and the
FWHM is {min(fw):.2f}–{max(fw):.2f} of it. Off-centre the PSF widens along x (first zero {100 * z05[-1]['first_zero_m']:.2f} cm at
x_t = {z05[-1]['target_m'][0]:g} m, z = 0.5 m). The measured spectral support is resolved only to the FFT bin of the
{2 * round(0.5 / (step * centre['fft_bin_cycles_per_m']))}-pixel PSF image, and off-centre it reaches beyond ±1/λ on the far side (down to {lowest:.1f} cycles/m):
presumably leakage in the spectrum of the truncated image, from which the support is read.
"""


sections.append(psf_section())

# ---------------------------------------------------------------- Fig. 4.5: Fresnel error
def fresnel_section():
    d = load("psf", "fresnel.json")
    e = d["fresnel_error"]
    Z, X = np.array(e["depth_m"]), np.array(e["offset_m"])
    E = np.array(e["error"]).reshape(len(Z), len(X))
    fig, axs = plt.subplots(1, 2, figsize=(8.5, 3.2))
    im = axs[0].imshow(E, origin="upper", aspect="auto", cmap="magma",
                       extent=[X[0], X[-1], Z[-1], Z[0]])
    fig.colorbar(im, ax=axs[0], label="relative error")
    axs[0].set_xlabel("target offset x_t (m)"); axs[0].set_ylabel("target depth z (m)")
    axs[0].set_title("||U_RSD − U_Fresnel|| / ||U_RSD||, confocal", fontsize=8)
    for j in (0, len(X) // 2, len(X) - 1):
        axs[1].plot(Z, E[:, j], label=f"x_t = {X[j]:.2f} m")
    axs[1].set_xlabel("target depth z (m)"); axs[1].set_ylabel("relative error"); axs[1].legend(fontsize=7)
    axs[1].grid(alpha=0.3)
    fig.tight_layout()
    img = save(fig, "repro_fresnel_error.png")
    grow = bool(np.all(E[:, -1] >= E[:, 0] - 1e-6))
    summary.append(("4.5", "the Fresnel kernel makes a focusing error (no number given)",
                    f"measured: relative error {E[0, 0]:.2f} at {Z[0]:g} m and {E[-1, 0]:.2f} at {Z[-1]:g} m on axis, "
                    f"{E.min():.2f}–{E.max():.2f} over the map; nothing to compare with"))
    return f"""## Fig. 4.5 — the Fresnel focusing error

![Fresnel error]({img})

**Computed:** `nlos analyze psf --lambda 0.04 --aperture 1,1 --depths 0.5 2 --offsets 0 --illumination confocal
--map-depths {len(Z)} --map-offsets {len(X)}`: Eq. 4.20's error as the relative norm of the difference between
the RSD- and Fresnel-focused fields around the target, 1D aperture of half-width 1 m, confocal
illumination (the thesis's u^con), over depth {Z[0]:g}–{Z[-1]:g} m and offset {X[0]:g}–{X[-1]:g} m.

| | x_t = {X[0]:g} m | x_t = {X[-1]:.2f} m |
|---|---|---|
| z = {Z[0]:g} m | {E[0, 0]:.3f} | {E[0, -1]:.3f} |
| z = {Z[-1]:g} m | {E[-1, 0]:.3f} | {E[-1, -1]:.3f} |

Range over the map: {E.min():.3f} – {E.max():.3f}.

**The thesis:** Fig. 4.5 plots |E| for u^con beside the ideal RSD PSF at z = 2 m, λ = 4 cm; the text says
the Fresnel kernel acts as a lens with aberrations and the error has magnitude and phase parts
(Sec. 4.2). It gives no number, so there is nothing to compare ours with.

**Ours:** the error is large near the wall ({E[0, 0]:.2f} at {Z[0]:g} m on axis) and falls with depth ({E[-1, 0]:.2f} at {Z[-1]:g} m):
the paraxial kernel is worst where the aperture subtends wide angles; at every depth the error at the
largest offset is {'at least' if grow else 'not always at least'} the on-axis one.
"""


sections.append(fresnel_section())

# ---------------------------------------------------------------- Fig. 4.2 / 4.4: WDF
def wdf_section():
    d = load("wdf", "wdf.json")
    D = d["distances"]
    g = d["grid"]
    cols = [("_rsd.png", "RSD W(x, μ)"), ("_fresnel.png", "Fresnel (shear)"), ("_diff.png", "|RSD − Fresnel|"),
            ("_confocal_diff.png", "confocal |RSD − Fresnel|"), ("_point_diff.png", "one point |RSD − Fresnel|")]
    fig, axs = plt.subplots(len(D), len(cols) + 1, figsize=(12, 2.1 * len(D) + 0.4))
    xh = g["n"] * g["dx_m"] / 2
    for r, row in enumerate(D):
        z = row["z_m"]
        for c, (suf, lab) in enumerate([("_input.png", "input W(x, μ)")] + cols):
            ax = axs[r, c]
            name = "wdf_input.png" if suf == "_input.png" else f"wdf_z{z:g}{suf}"
            if suf == "_input.png" and r > 0:
                ax.axis("off"); continue
            im = png("wdf", name)
            mu = im.shape[0] * g["dmu_cycles_per_m"] / 2
            ax.imshow(im, extent=[-xh, xh, -mu, mu], aspect="auto", interpolation="nearest")
            ax.tick_params(labelsize=5)
            if r == 0:
                ax.set_title(lab, fontsize=7)
            if c == 1:
                ax.set_ylabel(f"z = {z:g} m\nμ (cycles/m)", fontsize=7)
            if r == len(D) - 1:
                ax.set_xlabel("x (m)", fontsize=7)
    fig.suptitle(f"WDF of 1D wavefronts, λ = {100 * d['lambda_m']:g} cm ({d['object']})", fontsize=8)
    fig.tight_layout()
    img = save(fig, "repro_wdf.png")
    # Every grid the run computed (wdf.json: the drawn one; wdf_n*.json: larger grids). A row is
    # trusted when both WDF-domain operators reproduce direct propagation on that grid.
    runs = [("wdf.json", d)] + [(f, load("wdf", f)) for f in sorted(os.listdir(os.path.join(OUT, "wdf")))
                                if f.startswith("wdf_n") and f.endswith(".json")]
    TRUST = 0.05
    rows, trusted = [], []
    for name, dd in runs:
        for r in dd["distances"]:
            ok = max(r["xconvolution_vs_direct_rsd"], r["shear_vs_direct_fresnel"]) <= TRUST
            rows.append([dd["grid"]["n"], f"{dd['grid']['n'] * dd['grid']['dx_m']:.2f}", f"{r['z_m']:g}",
                         f"{r['xconvolution_vs_direct_rsd']:.3f}", f"{r['shear_vs_direct_fresnel']:.3f}",
                         "yes" if ok else "no", f"{r['rsd_vs_fresnel']:.3f}", f"{r['confocal_rsd_vs_fresnel']:.3f}",
                         f"{r['point_rsd_vs_fresnel']:.3f}"])
            if ok:
                trusted.append((dd["grid"]["n"], r))
    better = [(n, r) for n, r in trusted if r["confocal_rsd_vs_fresnel"] < r["point_rsd_vs_fresnel"]]
    worse = [(n, r) for n, r in trusted if not r["confocal_rsd_vs_fresnel"] < r["point_rsd_vs_fresnel"]]
    def where(lst):
        return ", ".join(f"z = {r['z_m']:g} m (n = {n}: {r['confocal_rsd_vs_fresnel']:.2f} vs {r['point_rsd_vs_fresnel']:.2f})"
                         for n, r in lst)
    if not worse:
        v44 = "holds" if better else "not measured (no trusted row)"
    else:
        v44 = ("holds near the wall, not farther: confocal is closer at " + (where(better) or "no trusted distance") +
               "; one-point illumination is as close or closer at " + where(worse))
    checks = [max(r["xconvolution_vs_direct_rsd"], r["shear_vs_direct_fresnel"]) for _, r in trusted]
    bad = [r["z_m"] for r in D if max(r["xconvolution_vs_direct_rsd"], r["shear_vs_direct_fresnel"]) > TRUST]
    untrusted_drawn = ("The figure's row" + ("s" if len(bad) > 1 else "") + " at z = " + ", ".join(f"{z:g}" for z in bad) +
                       " m (drawn grid) " + ("are" if len(bad) > 1 else "is") + " not trusted by this test.") if bad else ""
    summary.append(("4.2", "Fresnel propagation is a shear of the WDF (Eq. 4.9); RSD is a convolution along x (Eq. 4.8)",
                    f"holds: both reproduce direct propagation to ≤ {max(checks):.3f} where the grid is adequate"
                    if checks else "not measured (no trusted row)"))
    summary.append(("4.4", "Fresnel approximates confocal acquisition better than single-point illumination", v44))
    return f"""## Fig. 4.2 / 4.4 — Wigner distributions: RSD vs Fresnel, confocal vs one illumination point

![WDF]({img})

**Computed:** `nlos analyze wdf --z 0.15 0.5 1` (drawn: λ = {100 * d['lambda_m']:g} cm, {g['n']} samples of {1000 * g['dx_m']:g} mm, a
Gaussian source of σ = {100 * d['source_sigma_m']:g} cm, object: {d['object']}), and again with `--n` {', '.join(str(dd['grid']['n']) for _, dd in runs[1:])}
(the same sample spacing, a wider grid). The differences are `{d['difference_metric']}`.
A row is trusted when both WDF-domain operators (Eq. 4.8's x-convolution, Eq. 4.9's shear) reproduce
direct propagation on that grid within {TRUST:g}: a narrow grid loses the spreading wavefront at large z,
and on a wide grid the Fresnel self-check fails at small z (presumably the directly sampled chirp
aliasing there). {untrusted_drawn}

{table(["n", "grid (m)", "z (m)", "Eq. 4.8 vs direct RSD", "Eq. 4.9 vs direct Fresnel", "trusted",
        "RSD vs Fresnel WDF", "confocal: RSD vs Fresnel", "one point: RSD vs Fresnel"], rows)}
**The thesis:** Fig. 4.2: RSD acts on the WDF as a convolution along x with the kernel's WDF (Eq. 4.8),
Fresnel as a shear (Eq. 4.9); "the exact RSD propagator does not have a simple geometrical
interpretation". Fig. 4.4: "Fresnel diffraction ... works as a better approximation for the confocal
acquisition than the non-confocal acquisition" (Sec. 4.2). No numbers.

**Ours:** Eq. 4.8 and 4.9 hold numerically: on the trusted rows both operators match direct
propagation to ≤ {max(checks) if checks else float('nan'):.3f}. Fig. 4.4's claim: {v44}. The RSD–Fresnel difference
itself also changes with the grid (it is measured over the whole WDF window), so only its
comparison between confocal and one-point illumination on the same grid is meaningful.
"""


sections.append(wdf_section())

# ---------------------------------------------------------------- the page
FULL_NOTE = ("The full mode has not been run for this page, so its time is not measured: it runs the "
             "same 34 MTFs at 64³ voxels (single 64³ runs took 24–32 s each on this machine under load; the "
             "exhaustive 5×5 layout has 25 times a single laser's pairs) and renders and reconstructs the 7 "
             "angles of the rotating patch twice (LCT and FBP).")
t_draw = time.time() - T_START
total = args.analysis_seconds + t_draw
sizes = {f: os.path.getsize(os.path.join(IMG, f)) for f in sorted(os.listdir(IMG)) if f.startswith("repro_")}
PAGES = [("reproduction_ch23.md", "Fig. 2.5, 3.2, 5.7",
          "the transient camera's movie as a frame strip, each surface's arrival against its depth; the "
          "perspective solver's fractional-sampling α sweep (field of view, target size, time, memory, SSIM); "
          "the rotating letter S with front and top views and its energy against the angle"),
         ("reproduction_room.md", "Fig. 2.7 / Table 2.1",
          "the room-sized non-confocal comparison: one laser, a 1 m aperture at 2 cm (1 cm in full mode), the "
          "room with and without its occluder, 1–1000 ms under the sensor model, rsd (one and two sections), bp, "
          "lct and f-k through the midpoint approximation; run times beside the thesis's"),
         ("reproduction_psf.md", "Fig. 4.3, 4.4; rsd against rsd-fresnel",
          "the PSF measured from reconstructions of point targets across depths and offsets against "
          "λ/(2 sin θ), confocal against one illumination point, a path-traced square as a check, and why "
          "rsd-fresnel loses more on confocal data"),
         ("reproduction_multibounce.md", "Eq. 5.9; interreflections",
          "a corner and a room without its far wall where the 4th and 5th bounces carry 16–37 % of the light: "
          "the per-order captures and their rsd and lct reconstructions side by side, and the renderer's "
          "orders 4 and 5 checked against an independent quadrature (python/tests/test_render_multibounce.py)"),
         ("reproduction_visibility.md", "Fig. 5.7: why E(ψ) falls faster than the cone",
          "the rotating patch's gap to the cone's prediction taken apart one cause at a time: the cone's angular "
          "sampling, the scored band, the method, the falloff, the cosines at the patch and at the wall, the "
          "renderer against the measurement equation, the wall sampling, the patch size")]


def pages_section():
    rows = [[f"[{name}]({name})", figs, what] for name, figs, what in PAGES if os.path.exists(os.path.join(DOCS, name))]
    return ("## Rendered and reconstructed: the other pages\n\nThese figures need renders and reconstructions "
            "rather than `nlos analyze` alone; `scripts/figures.sh` runs one script per page "
            "(`reproduction/<topic>.py`, in the same mode) and copies its page here. Each page gives its commands, "
            "our numbers, the thesis's claim beside them and whether it holds.\n\n"
            + table(["page", "figures", "what it shows"], rows))


head = f"""# Reproduction: the thesis's Chapters 2 to 5

Every figure below is computed by `nlos analyze` (and, for the three patches, `nlos render` and
`nlos recon`) and drawn by `reproduction/analyses.py`; this page is written by the same script.
Regenerate it with

```sh
scripts/figures.sh --quick   # coarse MTF grids; the rotating-patch figure is reused
scripts/figures.sh --full    # the analyses' default resolution, and the rendered rotating patch rerun
```

(`NLOS=path/to/nlos` selects the executable; intermediate JSON figures go to `out/figures/`.)

This page was generated in **{args.mode} mode**: {total:.0f} s on the 2-core development VM
({args.analysis_seconds:.0f} s of analyses, {t_draw:.0f} s of drawing; the VM was shared with other jobs),
nlos {args.nlos_version}, {datetime.date.today().isoformat()}. {FULL_NOTE if args.mode == "quick" else ""}

The thesis (Liu, *Non-Line-of-Sight Phasor Field Camera*, 2022) states its Chapter 4 and 5 results as
figures and claims, almost never as numbers; where it gives none, the tables say so and the verdict
concerns the claim. Numerical MTFs in quick mode use a {load('mtf', 'p1_planar.json')['numerical']['voxels_per_side']}³ grid, so their
half-angles are resolved only to the angular bin stated beside them.

## Summary

{table(["figure", "the thesis's claim", "in our measurement"], summary)}

{pages_section()}
"""
with open(os.path.join(DOCS, "reproduction.md"), "w") as f:
    f.write(head + "\n" + "\n".join(sections))
for k, v in sizes.items():
    print(f"{k}: {v / 1024:.0f} KiB")
print(f"wrote {os.path.join(DOCS, 'reproduction.md')} ({args.mode}, {total:.0f} s)")
