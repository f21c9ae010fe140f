#!/usr/bin/python3
"""Stability where methods fail: sweeps of one variable each, every method scored against the
renderer's ground truth (masked depth RMSE, SSIM of the front projection), failures drawn at the
chart edge. Sweeps (--only NAME to run one):
  exposure  letter 4 under the sensor model (render/sensor.h): photon budget, dark counts and
            ambient light all proportional to an exposure of 1..1000 ms, 60 ps jitter;
  ambient   the same at 100 ms with the ambient light at 0..10x;
  regularisers  lct's Wiener snr and pf-lct's wavelength swept on noiseless to 1 ms captures
            (whether the best setting follows the noise; a table, no chart);
  bounces   the stock room (occluder, 0.5-2.5 m) with max bounce order 3..6;
  lambda    wall sampling against the phasor wavelength: letter 4 at wall spacings d with the
            phasor methods' lambda_c fixed, x = lambda_c / (2 d) (aliasing below 1), and at a fixed
            wall the rsd family's lambda_c swept through 2 d;
  midpoint  non-confocal (single laser) letter 4 (scenes/stock/letter4_nonconfocal.json) with the
            laser moved off the centre: lct / f-k / pf-lct through the midpoint approximation
            against the methods that take the geometry as it is (rsd*, bp, fbp);
  rotation  the missing cone: a 0.2 m patch rotated by psi, energy recovered E(psi)/E(0) per method
            (nlos analyze visibility --volumes, as scripts/visibility_experiment.sh) with the cone's
            prediction.
Writes benchmarks/results/stability_<sweep>.{csv,md,png} (regularisers: csv and md).
Usage: benchmarks/stability_chart.py [--quick | --full] [--build DIR] [--only SWEEP]"""
import json
import math
import os
import sys

import chartlib as cl
from chartlib import plt

only = None
if "--only" in sys.argv:
    i = sys.argv.index("--only")
    only = sys.argv[i + 1]
    del sys.argv[i:i + 2]
opt = cl.Options()
Q = opt.quick
BUDGET = 60 if Q else 120
# Base letter-4 capture of the sweeps: 32 x 32 (quick: 24 x 24) on the 1 m wall; stock time window.
GRID = 24 if Q else 32
BINS, BIN_PS = (256, 64) if Q else (512, 32)
SPP = 1024 if Q else 4096
ALL = [lab for lab, _ in cl.METHODS]
KEYS = ["sweep", "x", "method", "status", "seconds", "depth_rmse_cm", "depth_mae_cm", "coverage", "psnr_db", "ssim",
        "shape_iou",
        "error"]
MD_COLS = [("x", "x"), ("method", "method"), ("depth_rmse_cm", "depth RMSE (cm)"), ("coverage", "coverage"),
           ("psnr_db", "PSNR (dB)"), ("ssim", "SSIM"), ("seconds", "time (s)"), ("status", "status")]


def letter4(n=GRID, **changes):
    c = cl.stock_config("letter4")
    c = cl.with_changes(c, scan={"sensor_grid": [n, n]}, time={"bins": BINS, "bin_width_ps": BIN_PS},
                        render={"samples_per_point": SPP})
    return cl.with_changes(c, **changes)


# The defaults before the background model (recon/background.h): no floor removed, so no falloff
# cap either, fbp's Laplacian (fbp-log and fbp-laplacian name their filter), lct's snr 0.1.
NOISE_METHODS = ["rsd", "bp", "fbp-laplacian", "fbp-log", "lct", "fk", "pf-lct"]


def earlier_defaults(labels):
    return [(f"{lab} earlier defaults", cl.spec(lab, background="none", **({"snr": 0.1} if lab == "lct" else {})))
            for lab in labels]


def score(sweep, x, cap, specs, name=None, ssim=True):
    """Runs `specs` on the capture `cap`: its rows, tagged with sweep and x, each printed as it comes
    (under `name`, the sweep's name unless given)."""
    rows = cl.sweep(opt, cap, specs, budget=BUDGET)
    for r in rows:
        r.update(sweep=sweep, x=x)
        quality = f"ssim {cl.fmt(r.get('ssim'))} " if ssim else ""
        print(f"[{opt.elapsed():5.0f} s] {name or sweep} {x} {r['method']}: {r['status']} "
              f"rmse {cl.fmt(r.get('depth_rmse_cm'))} {quality}{r.get('error', '')}", flush=True)
    return rows


def run_point(sweep, x, cfg, labels=ALL, keys=None, tag=None, extra=()):
    cap = os.path.join(opt.work, f"{sweep}_{tag or x}.h5")
    cl.render(opt, cfg, cap)
    specs = [(lab, cl.spec(lab, **(keys(lab) if keys else {}))) for lab in labels] + list(extra)
    rows = score(sweep, x, cap, specs)
    os.remove(cap)
    return rows


def chart(name, rows, xlabel, title, logx=False, note="", xticks=None, vline=None):
    cl.write_csv(f"stability_{name}", rows, KEYS)
    cl.write_pivot(f"stability_{name}", rows, "method", "x",
                   lambda r: f"{cl.fmt(r['depth_rmse_cm'], 2)} / {r['ssim']:.2f} / {cl.fmt(r.get('shape_iou'), 2)}",
                   f"{title}. {opt.mode} mode. {note}. Columns: {xlabel}; cells: depth RMSE (cm) / SSIM / shape IoU "
                   f"(SSIM punishes background noise more than blur; the IoU of the view above half its peak "
                   f"ignores noise below that level: read the two together).")
    fig, axes = plt.subplots(1, 3, figsize=(18, 5))
    series = []
    for r in rows:
        if r["method"] not in series:
            series.append(r["method"])
    for ax, key, lab in [(axes[0], "depth_rmse_cm", "depth RMSE (cm, log)"), (axes[1], "ssim", "SSIM of the front projection"),
                         (axes[2], "shape_iou", "shape IoU of the front projection (above half its peak)")]:
        bad = []
        for m in series:
            c, mk = cl.STYLE.get(m.split(" ")[0], ("k", "o"))
            pts = [r for r in rows if r["method"] == m]
            good = [r for r in pts if r["status"] == "ok"]
            ls = "--" if "midpoint" in m or "fixed wall" in m or "earlier" in m else "-"
            ax.plot([r["x"] for r in good], [r[key] for r in good], marker=mk, color=c, ls=ls, label=m)
            bad += [(r["x"], f"{m} {r['status']}") for r in pts if r["status"] != "ok"]
        if key == "depth_rmse_cm":
            ax.set_yscale("log")
        else:
            ax.set_ylim(-0.05, 1)
        if logx:
            ax.set_xscale("log")
        if xticks:
            ax.set_xticks(xticks)
        if vline is not None:
            ax.axvline(vline, color="k", lw=0.8, ls=":")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(lab)
        ax.grid(True, which="both", alpha=0.3)
        cl.mark_failures(ax, [b[0] for b in bad], [b[1] for b in bad], where="top" if key == "depth_rmse_cm" else "bottom",
                         text=key == "depth_rmse_cm")
    axes[1].legend(fontsize=7, ncol=2, loc="upper left")
    fig.suptitle(title)
    cl.footer(fig, opt, note)
    fig.tight_layout(rect=(0, 0.02, 1, 0.95))
    cl.save(fig, f"stability_{name}")


def exposure():
    ms = [1, 30, 1000] if Q else [1, 3, 10, 30, 100, 300, 1000]
    rows = []
    for e in ms:
        cfg = letter4(sensor=cl.photon_budget_sensor(e))
        rows += run_point("exposure", e, cfg, extra=earlier_defaults(NOISE_METHODS))
    chart("exposure", rows, "exposure (ms, log)", "Photon budget: letter 4 under Poisson noise, dark counts, ambient light",
          logx=True, note="20 photons/point/ms, ambient 0.01 and dark 0.001 counts/bin/ms, 60 ps jitter; "
                          "dashed: the earlier defaults (no background model)")


def ambient():
    # At 100 ms (2000 signal photons a point), ambient from 0 to 10x the exposure sweep's 0.01/bin/ms.
    factors = [0, 1, 10] if Q else [0, 0.5, 1, 2, 5, 10]
    rows = []
    for a in factors:
        cfg = letter4(sensor={"photons_per_point": 2000.0, "ambient_per_bin": 1.0 * a, "dark_counts_per_bin": 0.1,
                              "jitter_fwhm_ps": 60})
        rows += run_point("ambient", a, cfg, extra=earlier_defaults(NOISE_METHODS))
    chart("ambient", rows, "ambient light (x 1 count/bin; 2000 signal photons/point)",
          "Ambient light at a fixed exposure: letter 4, 100 ms", note="dark 0.1 counts/bin, 60 ps jitter; dashed: the "
          "earlier defaults (no background model)")


def regularisers():
    # Whether a regulariser should follow the noise level: LCT's Wiener snr and pf-lct's wavelength
    # (its band-pass; cycles fixed) on captures from noiseless to 1 ms, and at 10x the ambient light.
    # A noise-driven default is worth having only if the best setting moves with the noise.
    spacing = 1.0 / GRID
    snrs = [0.01, 0.1, 1, 10] if Q else [0.01, 0.03, 0.1, 0.3, 1, 3, 10, 100]
    lams = [2, 4, 8] if Q else [2, 3, 4, 6, 8, 12]
    specs = [(f"lct snr {v:g}", cl.spec("lct", snr=v)) for v in snrs] + [("lct snr auto", cl.spec("lct", snr="nan"))]
    specs += [(f"pf-lct lambda {f:g}x", cl.spec("pf-lct", wavelength=f * spacing)) for f in lams]
    caps = [("noiseless", {})] + [
        (f"{e} ms", cl.photon_budget_sensor(e)) for e in ([1, 100] if Q else [1, 10, 100, 1000])] + [
        ("100 ms, 10x ambient", {"photons_per_point": 2000.0, "ambient_per_bin": 10.0, "dark_counts_per_bin": 0.1,
                                 "jitter_fwhm_ps": 60})]
    rows = []
    for i, (name, sensor) in enumerate(caps):
        cap = os.path.join(opt.work, f"regularisers_{i}.h5")
        cl.render(opt, letter4(sensor=sensor) if sensor else letter4(), cap)
        for r in cl.sweep(opt, cap, specs, budget=BUDGET):
            r.update(sweep="regularisers", x=name)
            print(f"[{opt.elapsed():5.0f} s] regularisers {name} {r['method']}: {r['status']} "
                  f"ssim {cl.fmt(r.get('ssim'))}", flush=True)
            rows.append(r)
        os.remove(cap)
    cl.write_csv("stability_regularisers", rows, KEYS)
    best = {"ssim": {}, "shape_iou": {}}
    for r in rows:
        if r["status"] == "ok":
            fam = r["method"].split(" ")[0]
            for key, b in best.items():
                if (fam, r["x"]) not in b or r[key] > b[(fam, r["x"])][key]:
                    b[(fam, r["x"])] = r

    def cell(r):
        k = (r["method"].split(" ")[0], r["x"])
        ssim = f"**{r['ssim']:.2f}**" if best["ssim"].get(k) is r else f"{r['ssim']:.2f}"
        iou = f"_{r['shape_iou']:.2f}_" if best["shape_iou"].get(k) is r else f"{r['shape_iou']:.2f}"
        return f"{cl.fmt(r['depth_rmse_cm'], 2)} / {ssim} / {iou}"

    cl.write_pivot("stability_regularisers", rows, "method", "x", cell,
                   f"Regularisers against the noise: letter 4, {GRID}^2, {opt.mode} mode. Exposure captures as in the "
                   f"photon-budget sweep (20 photons/point/ms, ambient 0.01 and dark 0.001 counts/bin/ms, 60 ps "
                   f"jitter); pf-lct's wavelength in wall spacings ({spacing * 100:.2f} cm; default 4x), lct's snr "
                   f"default auto (Morozov's discrepancy alpha, snr at most 0.8). Cells: depth RMSE (cm) / SSIM / shape IoU "
                   f"(the front view above half its peak against the ground truth's outline, analysis/metrics.h "
                   f"shape_iou); per method and capture the best SSIM in bold, the best IoU in italics.",
                   row_order=[lab for lab, _ in specs])


RGRID = 16 if Q else 32


RGRID = 16 if Q else 32


def bounces():
    orders = [3, 6] if Q else [3, 4, 5, 6]
    rows = []
    base = cl.stock_config("room")
    for b in orders:
        cfg = cl.with_changes(base, render={"max_bounces": b, "samples_per_point": 1024 if Q else 4096},
                              scan={"sensor_grid": [RGRID, RGRID]})
        rows += run_point("bounces", b, cfg)
    chart("bounces", rows, "max bounce order",
          f"Multibounce light: the stock room (occluder, 0.5-2.5 m), {RGRID} x {RGRID} x 1024",
          xticks=orders, note="each order rendered with the same seed")


def lam():
    rows = []
    wall_n = [16, 24, 32] if Q else [16, 20, 24, 32, 40, 48, 64]
    lam_c = 0.1  # m: 2 d = lambda_c at N = 20 on the 1 m wall
    phasor = {"rsd", "rsd-photo", "rsd-perspective", "rsd-fresnel", "pf-lct"}
    for n in wall_n:
        x = lam_c / (2.0 / n)
        rows += run_point("lambda", round(x, 3), letter4(n), keys=lambda lab: {"wavelength": lam_c, "allow_aliasing": 1} if lab in phasor else {},
                          tag=f"n{n}")
    # fixed wall (32 x 32, d = 3.125 cm): lambda_c swept for the phasor methods
    d = 1.0 / GRID
    ratios = [0.5, 1.0, 2.0] if Q else [0.5, 0.75, 1.0, 1.5, 2.0, 3.0]
    cap = os.path.join(opt.work, "lambda_fixed.h5")
    cl.render(opt, letter4(GRID), cap)
    for rt in ratios:
        specs = [(f"{lab} fixed wall", cl.spec(lab, wavelength=2 * d * rt, allow_aliasing=1)) for lab in sorted(phasor)]
        rows += score("lambda", rt, cap, specs, name="lambda fixed", ssim=False)
    os.remove(cap)
    chart("lambda", rows, "lambda_c / (2 x wall spacing)",
          "Wall sampling against the phasor wavelength (letter 4, 1 m wall)", logx=True, vline=1.0,
          note=f"solid: lambda_c = {lam_c} m fixed, wall {wall_n} points a side (other methods on the same captures); "
               f"dashed: {GRID}^2 wall, lambda_c swept")


def midpoint():
    base = json.load(open(os.path.join(cl.STOCK, "letter4_nonconfocal.json")))
    base["scene"] = os.path.join(cl.STOCK, base["scene"])
    base.pop("output", None)
    base = cl.with_changes(base, time={"bins": BINS, "bin_width_ps": BIN_PS}, render={"samples_per_point": SPP},
                           scan={"sensor_grid": [GRID, GRID]})
    offsets = [0.0, 0.25, 0.5] if Q else [0.0, 0.125, 0.25, 0.375, 0.5]
    labels = ["rsd", "rsd-photo", "rsd-perspective", "rsd-fresnel", "bp", "fbp-laplacian", "fbp-log"]
    rows = []
    for off in offsets:
        cfg = json.loads(json.dumps(base))
        cfg["scan"]["laser_points"] = [[off, 0.0, 0.0]]
        rows += run_point("midpoint", off, cfg, labels=labels,
                          extra=[(f"{lab} midpoint", cl.spec(lab, midpoint=1)) for lab in ["lct", "fk", "pf-lct"]])
    chart("midpoint", rows, "laser offset from the wall centre (m)",
          f"Non-confocal letter 4 (one laser, {GRID} x {GRID} sensors): midpoint approximation vs native geometry",
          note="dashed: confocal methods through --midpoint")


def rotation():
    psis = [0, 20, 40, 60] if Q else [0, 10, 20, 30, 40, 50, 60]
    grid = 32 if Q else 48
    vols = {lab: [] for lab in ALL}
    rows = []
    box = {"x_min": -0.15, "x_max": 0.15, "y_min": -0.15, "y_max": 0.15, "z_min": 0.65, "z_max": 0.95,
           "voxel": 0.01, "voxel_z": 0.01}
    for psi in psis:
        g = os.path.join(opt.work, f"patch{psi}.gltf")
        rc, txt = cl.run([opt.nlos, "scene", "patch", "--width", "0.2", "--height", "0.2", "--center", "0,0,0.8",
                          "--yaw", str(psi), "-o", g])
        if rc != 0:
            raise RuntimeError(txt)
        cfg = {"scene": g, "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [1, 1],
                                          "albedo": 0.8},
               "scan": {"type": "confocal", "sensor_grid": [grid, grid]},
               "time": {"bins": 512, "bin_width_ps": 16, "start_ps": 0},
               "render": {"samples_per_point": 1024, "max_bounces": 3, "seed": 1}, "sensor": {"jitter_fwhm_ps": 66}}
        cap = os.path.join(opt.work, f"patch{psi}.h5")
        cl.render(opt, cfg, cap)
        prefix = os.path.join(opt.work, f"rot{psi}")
        # rsd, rsd-photo, rsd-fresnel compute on the wall lattice: their box is the wall points
        # within +-0.15 m at the wall spacing (the scored band reaches the lattice's Nyquist limit
        # at 48 points a side)
        d = 1.0 / grid
        h = (math.floor(0.15 / d - 0.5) + 0.5) * d
        lattice = {"x_min": -h, "x_max": h, "y_min": -h, "y_max": h, "z_min": 0.65, "z_max": 0.95, "voxel_z": 0.01}
        specs = [(lab, cl.spec(lab, **(lattice if lab in ("rsd", "rsd-photo", "rsd-fresnel") else box))) for lab in ALL]
        exe = os.path.join(opt.build, "benchmarks", "bench_sweep")
        rc, txt = cl.run([exe, cap, *[f"{a}={b}" for a, b in specs], "--threads", str(opt.threads), "--save", prefix],
                         timeout=BUDGET * len(specs))
        for line in (txt or "").splitlines():
            f = line.split(",")
            if len(f) >= 13 and f[0] in vols:
                vols[f[0]].append((psi, f[1], f"{prefix}_{f[0]}.h5", ",".join(f[12:])))
        os.remove(cap)
    pred = None
    for lab in ALL:
        got = vols[lab]
        okv = [v for v in got if v[1] != "failed" and os.path.exists(v[2])]
        if len(okv) != len(psis):
            why = next((v[3] for v in got if v[1] == "failed"), "no result (crash or over the budget)")
            for psi in psis:
                rows.append({"sweep": "rotation", "x": psi, "method": lab, "status": "failed", "error": why[:160]})
            continue
        out = os.path.join(opt.work, f"visibility_{lab}")
        rc, txt = cl.run([opt.nlos, "analyze", "visibility", "--layout", "confocal", "--aperture", "1,1", "--grid",
                          f"{grid},{grid}", "--point", "0,0,0.8", "--size", "0.2", "--psi", *map(str, psis),
                          "--volumes", *[v[2] for v in okv], "--out", out])
        if rc != 0:
            for psi in psis:
                rows.append({"sweep": "rotation", "x": psi, "method": lab, "status": "failed", "error": txt.strip()[-150:]})
            continue
        j = json.load(open(out + ".json"))
        pred = j["predicted"]["relative"]
        rel = j["volumes"]["relative"]
        half = j["volumes"]["psi_half_deg"]
        for psi, e in zip(psis, rel):
            ok = e is not None and math.isfinite(e)
            rows.append({"sweep": "rotation", "x": psi, "method": lab, "status": "ok" if ok else "diverged",
                         "energy_rel": e, "psi_half_deg": half, "error": "" if ok else "E(psi) is NaN"})
        for v in okv:
            os.remove(v[2])
    keys = ["sweep", "x", "method", "status", "energy_rel", "psi_half_deg", "error"]
    if pred:
        rows += [{"sweep": "rotation", "x": p, "method": "cone prediction", "status": "ok", "energy_rel": e}
                 for p, e in zip(psis, pred)]
    cl.write_csv("stability_rotation", rows, keys)
    half = {r["method"]: r.get("psi_half_deg") for r in rows if r.get("psi_half_deg") is not None}
    for r in rows:
        if r["method"] in half:
            r["psi_1/2"] = half[r["method"]]
    cl.write_pivot("stability_rotation", rows + [{"method": m, "x": "psi_1/2 (deg)", "status": "ok", "energy_rel": h}
                                                 for m, h in half.items()], "method", "x",
                   lambda r: cl.fmt(r["energy_rel"], 2),
                   f"Rotating 0.2 m patch at 0.8 m, confocal {grid} x {grid} on a 1 m wall, 16 ps bins, 66 ps jitter. "
                   f"{opt.mode} mode. Columns: psi (deg); cells: E(psi)/E(0); last column: the angle where E falls to 1/2.")
    fig, ax = plt.subplots(figsize=(8, 5))
    bad = []
    for lab in ALL + ["cone prediction"]:
        pts = [r for r in rows if r["method"] == lab]
        good = [r for r in pts if r["status"] == "ok"]
        c, mk = cl.STYLE.get(lab, ("k", "none"))
        ax.plot([r["x"] for r in good], [r["energy_rel"] for r in good], marker=mk, color=c,
                lw=2.5 if lab == "cone prediction" else 1.2, label=lab)
        bad += [(r["x"], f"{lab} {r['status']}") for r in pts if r["status"] != "ok"]
    ax.axhline(0.5, color="k", lw=0.6, ls=":")
    ax.set_xlabel("patch rotation psi (deg)")
    ax.set_ylabel("energy recovered E(psi) / E(0)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    cl.mark_failures(ax, [b[0] for b in bad], [b[1] for b in bad])
    ax.set_title("Missing cone: rotating patch, every method (band 10-25 cycles/m)")
    cl.footer(fig, opt)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    cl.save(fig, "stability_rotation")


SWEEPS = {"exposure": exposure, "ambient": ambient, "regularisers": regularisers, "bounces": bounces, "lambda": lam, "midpoint": midpoint,
          "rotation": rotation}
if only and only not in SWEEPS:
    sys.exit(f"error: --only must be one of {', '.join(SWEEPS)}")
for name, fn in SWEEPS.items():
    if only is None or only == name:
        t = opt.elapsed()
        fn()
        print(f"stability {name}: {opt.elapsed() - t:.0f} s", flush=True)
