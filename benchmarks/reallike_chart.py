#!/usr/bin/python3
"""Real-like captures: do the default reconstructions hold up on captures that fail like a real one?

The class (scenes/stock/letter4_reallike.json, render/sensor.h): the stock letter "4", 64 x 64
confocal on the 1 m wall, 512 bins of 16 ps, 60 ps jitter, the first 300 bins zeroed (the wall's
light cut by the preparer, up to 33 bins before the letter's return), a floor varying 2x across the
wall (floor_variation 0.667) and drifting +-2.5 % over the window, and a slow tail of 0.3 of the
floor decaying over 250 bins from the first live bin. Cells: signal photons a point x floor counts
a bin (dark 5 %, ambient 95 % of it). Every cell is rendered by `nlos render` from the same seed,
so the expected H (a pure function of the seed) is the same noiseless render in each, and only the
sensor model differs.

Each method (rsd, lct, fk, fbp, pf-lct, bp) reconstructs every cell with its DEFAULT parameters
and with every setting of a grid:
  lct     snr {0.01, 0.1, 1, 10} x compensate_falloff {1, 0}
  rsd     wavelength {4, 6, 8, 12} x the wall spacing
  pf-lct  wavelength {4, 6, 8, 12} x the wall spacing x compensate_falloff {1, 0}
  fbp     filter laplacian x compensate_falloff, log x log_sigma {1, 2, 3} voxels x compensate_falloff
  fk, bp  compensate_falloff {1, 0}
scored against the capture's ground truth in bench_sweep (analysis/metrics.h, as `nlos analyze
metrics`): the shape IoU of the front view (above half its peak, against the true outline) and the
zero-mean NCC of the front view (max over z) with the ground-truth albedo resampled onto the
volume's x, y. Per cell and method: the default's scores, the grid's best setting for each score,
and the ratios default / best (above 1 when the default beats every setting of the grid).

Writes benchmarks/results/reallike.csv and reallike.md (per cell and method: the default's scores,
the best settings' and the ratios), reallike_settings.csv (every run), reallike_summary.md (the
ratios, one table per floor: benchmarks/README.md's block) and reallike.png (the ratios per method
over photons, one panel per floor, the 0.8 target line).
--quick: photons {20, 200, 2000} on each floor (results/quick/; 9 of the 15 cells, about 2.5 minutes
on the 2-core machine; the full run about 4).
Usage: benchmarks/reallike_chart.py [--quick | --full] [--build DIR] [--threads N]"""
import math
import os

import chartlib as cl
from chartlib import plt

opt = cl.Options()
Q = opt.quick
PHOTONS = [20, 200, 2000] if Q else [20, 60, 200, 600, 2000]
FLOORS = [0.5, 2.0, 5.0]
BUDGET = 120
METHODS = ["rsd", "lct", "fk", "fbp", "pf-lct", "bp"]
TARGET = 0.8

BASE = cl.stock_config("letter4_reallike")
GRID = BASE["scan"]["sensor_grid"][0]
SPACING = BASE["relay_wall"]["size"][0] / GRID  # the wall spacing (m), also the auto volume's voxel


def cell_config(photons, floor):
    return cl.with_changes(BASE, sensor={"photons_per_point": float(photons), "dark_counts_per_bin": 0.05 * floor,
                                         "ambient_per_bin": 0.95 * floor})


def settings():
    """(method, label, bench_sweep spec) of every default and grid setting."""
    out = [(m, "default", m) for m in METHODS]
    for snr in [0.01, 0.1, 1, 10]:
        for cf in [1, 0]:
            out.append(("lct", f"snr {snr:g}, falloff {cf}", cl.spec("lct", snr=snr, compensate_falloff=cf)))
    for f in [4, 6, 8, 12]:
        out.append(("rsd", f"wavelength {f}x", cl.spec("rsd", wavelength=f * SPACING)))
        for cf in [1, 0]:
            out.append(("pf-lct", f"wavelength {f}x, falloff {cf}",
                        cl.spec("pf-lct", wavelength=f * SPACING, compensate_falloff=cf)))
    for cf in [1, 0]:
        out.append(("fbp", f"laplacian, falloff {cf}", cl.spec("fbp", filter="laplacian", compensate_falloff=cf)))
        for s in [1, 2, 3]:
            out.append(("fbp", f"log sigma {s} vox, falloff {cf}",
                        cl.spec("fbp", filter="log", log_sigma=s * SPACING, compensate_falloff=cf)))
        out.append(("fk", f"falloff {cf}", cl.spec("fk", compensate_falloff=cf)))
        out.append(("bp", f"falloff {cf}", cl.spec("bp", compensate_falloff=cf)))
    return out


SETTINGS = settings()


def finite(v):
    return isinstance(v, (int, float)) and math.isfinite(v)


def ratio(d, b):
    return d / b if finite(d) and finite(b) and b > 0 else None


def summarise(floor, photons, rows):
    """One summary row per method from the cell's runs."""
    out = []
    for m in METHODS:
        mine = [r for r in rows if r["family"] == m]
        d = next(r for r in mine if r["setting"] == "default")
        grid = [r for r in mine if r["setting"] != "default" and r["status"] == "ok"]
        s = {"floor": floor, "photons": photons, "method": m, "status": d["status"], "error": d.get("error", ""),
             "settings": len([r for r in mine if r["setting"] != "default"]),
             "settings_failed": len([r for r in mine if r["setting"] != "default" and r["status"] != "ok"])}
        for key in ["shape_iou", "ncc"]:
            dv = d.get(key) if d["status"] == "ok" else None
            cand = [r for r in grid if finite(r.get(key))]
            best = max(cand, key=lambda r: r[key]) if cand else None
            s[f"default_{key}"] = dv
            s[f"best_{key}"] = best[key] if best else None
            s[f"best_{key}_setting"] = best["setting"] if best else ""
            s[f"{key}_ratio"] = ratio(dv, best[key]) if best else None
        s["default_ssim"] = d.get("ssim") if d["status"] == "ok" else None
        out.append(s)
    return out


run_rows, summary = [], []
for floor in FLOORS:
    for photons in PHOTONS:
        cap = os.path.join(opt.work, f"reallike_f{floor:g}_p{photons}.h5")
        secs = cl.render(opt, cell_config(photons, floor), cap)
        labels = [(f"{m} | {lab}", sp) for m, lab, sp in SETTINGS]
        rows = cl.sweep(opt, cap, labels, budget=BUDGET)
        for r in rows:
            fam, lab = r["method"].split(" | ", 1)
            r.update(family=fam, setting=lab, floor=floor, photons=photons)
        run_rows += rows
        cell = summarise(floor, photons, rows)
        summary += cell
        print(f"[{opt.elapsed():5.0f} s] floor {floor:g}, {photons} photons (render {secs:.1f} s): " +
              ", ".join(f"{s['method']} {cl.fmt(s['shape_iou_ratio'], 2)}/{cl.fmt(s['ncc_ratio'], 2)}" for s in cell),
              flush=True)
        os.remove(cap)

total = opt.elapsed()
cl.write_csv("reallike_settings", run_rows,
             ["floor", "photons", "family", "setting", "status", "seconds", "shape_iou", "ncc", "ssim",
              "depth_rmse_cm", "coverage", "error"])
KEYS = ["floor", "photons", "method", "status", "default_shape_iou", "best_shape_iou", "best_shape_iou_setting",
        "shape_iou_ratio", "default_ncc", "best_ncc", "best_ncc_setting", "ncc_ratio", "default_ssim", "settings",
        "settings_failed", "error"]
cl.write_csv("reallike", summary, KEYS)


def mark(v):
    """A ratio, bold below the target (three digits where two would round it up to the target)."""
    if v is None:
        return "n/a"
    t = f"{v:.2f}"
    if v < TARGET and float(t) >= TARGET:
        t = f"{v:.3f}"
    return f"**{t}**" if v < TARGET else t


below = [s for s in summary if any(s[k] is not None and s[k] < TARGET for k in ["shape_iou_ratio", "ncc_ratio"])
         or s["status"] != "ok"]
path = os.path.join(cl.RESULTS, "reallike.md")
with open(path, "w") as f:
    f.write(f"Real-like letter 4 (scenes/stock/letter4_reallike.json with the cell's photons and floor; {GRID} x {GRID}, "
            f"512 x 16 ps, first 300 bins zeroed, floor variation 0.667, drift 0.025, slow tail 0.3 / 250 bins), "
            f"{opt.mode} mode, {total:.0f} s. Cells: default / best of the grid (the best setting in brackets) for "
            f"the shape IoU and the NCC of the front view; ratio default / best in bold below {TARGET}. "
            f"{len(below)} of {len(summary)} (cell, method) pairs have a ratio below {TARGET} or a failing default.\n\n")
    f.write("| floor | photons | method | IoU default | IoU best (setting) | IoU ratio | NCC default | "
            "NCC best (setting) | NCC ratio |\n")
    f.write("|---|---|---|---|---|---|---|---|---|\n")
    for s in summary:
        if s["status"] != "ok":
            f.write(f"| {s['floor']:g} | {s['photons']} | {s['method']} | **{s['status']}**: {s['error'][:80]} "
                    f"| | | | | |\n")
            continue
        f.write(f"| {s['floor']:g} | {s['photons']} | {s['method']} | {cl.fmt(s['default_shape_iou'], 2)} | "
                f"{cl.fmt(s['best_shape_iou'], 2)} ({s['best_shape_iou_setting']}) | {mark(s['shape_iou_ratio'])} | "
                f"{cl.fmt(s['default_ncc'], 2)} | {cl.fmt(s['best_ncc'], 2)} ({s['best_ncc_setting']}) | "
                f"{mark(s['ncc_ratio'])} |\n")
    failed = [r for r in run_rows if r["status"] != "ok"]
    if failed:
        f.write("\nRuns that did not finish: " + "; ".join(
            f"floor {r['floor']:g}, {r['photons']} photons, {r['method']}: {r['status']} {r.get('error', '')[:80]}"
            for r in failed) + "\n")

# The compact form (benchmarks/README.md's block): per floor, method x photons, IoU ratio / NCC ratio.
path = os.path.join(cl.RESULTS, "reallike_summary.md")
with open(path, "w") as f:
    f.write(f"Real-like letter 4 ({GRID} x {GRID}, 512 x 16 ps, first 300 bins zeroed, floor variation 0.667, "
            f"drift 0.025, slow tail 0.3 / 250 bins), {opt.mode} mode, {total:.0f} s. Cells: default / best of "
            f"the method's grid for the front view's shape IoU, then for its NCC with the albedo; bold below "
            f"{TARGET}; (poor) where the grid's best IoU is itself below 0.3. Scores and settings: "
            f"results/reallike.md.\n")
    for floor in FLOORS:
        f.write(f"\nFloor {floor:g} counts a bin:\n\n| method | " +
                " | ".join(f"{p} photons" for p in PHOTONS) + " |\n")
        f.write("|---|" + "---|" * len(PHOTONS) + "\n")
        for m in METHODS:
            cells = []
            for p in PHOTONS:
                s_ = next((x for x in summary if x["floor"] == floor and x["photons"] == p and x["method"] == m),
                          None)
                if s_ is None:
                    cells.append("")
                elif s_["status"] != "ok":
                    cells.append(f"**{s_['status']}**")
                else:
                    poor = " (poor)" if finite(s_["best_shape_iou"]) and s_["best_shape_iou"] < 0.3 else ""
                    cells.append(f"{mark(s_['shape_iou_ratio'])} / {mark(s_['ncc_ratio'])}{poor}")
            f.write(f"| {m} | " + " | ".join(cells) + " |\n")

fig, axes = plt.subplots(1, len(FLOORS), figsize=(6 * len(FLOORS), 4.8), squeeze=False)
for ax, floor in zip(axes[0], FLOORS):
    bad = []
    for m in METHODS:
        c, mk = cl.STYLE.get(m if m != "fbp" else "fbp-log", ("k", "o"))
        pts = [s for s in summary if s["floor"] == floor and s["method"] == m]
        for key, ls, lab in [("shape_iou_ratio", "-", f"{m} IoU"), ("ncc_ratio", "--", f"{m} NCC")]:
            good = [s for s in pts if s[key] is not None]
            ax.plot([s["photons"] for s in good], [s[key] for s in good], marker=mk, color=c, ls=ls, label=lab,
                    mfc="none" if ls == "--" else c)
        bad += [(s["photons"], f"{m} {s['status']}") for s in pts if s["status"] != "ok"]
    ax.axhline(TARGET, color="k", lw=1.0, ls=":")
    ax.set_xscale("log")
    ax.set_xticks(PHOTONS)
    ax.set_xticklabels([str(p) for p in PHOTONS])
    ax.set_ylim(0, 1.3)
    ax.set_xlabel("signal photons per scan point (log)")
    ax.set_ylabel("default / best of the grid")
    ax.set_title(f"floor {floor:g} counts a bin")
    ax.grid(True, which="both", alpha=0.3)
    cl.mark_failures(ax, [b[0] for b in bad], [b[1] for b in bad], where="bottom")
axes[0][0].legend(fontsize=6, ncol=2, loc="lower right")
fig.suptitle("Real-like letter 4: each method's default reconstruction against the best setting of its grid\n"
             "(solid: shape IoU, dashed: front-view NCC; dotted: the 0.8 target)")
cl.footer(fig, opt, f"{GRID}x{GRID} confocal, 512 x 16 ps, 300 bins zeroed, floor variation 0.667, drift 0.025, "
                    f"tail 0.3 / 4000 ps; {total:.0f} s")
fig.tight_layout(rect=(0, 0.03, 1, 0.92))
cl.save(fig, "reallike")
print(f"reallike: {total:.0f} s, {len(below)} of {len(summary)} (cell, method) pairs below {TARGET} or failing",
      flush=True)
