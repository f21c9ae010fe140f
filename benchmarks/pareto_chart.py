#!/usr/bin/python3
"""Speed against accuracy: the stock letter "4" rendered at several wall resolutions and bin counts
(same 4.9 m time window, so fewer bins are wider bins), reconstructed by every method with its
defaults, scored against the renderer's ground truth (masked depth RMSE, SSIM of the front
projection) and plotted against the method's own run time (median over repeats), with the Pareto
front over all runs. Failing runs (error, NaN, over the time budget) are drawn at the top edge.
Writes benchmarks/results/pareto.{csv,md,png}.
Usage: benchmarks/pareto_chart.py [--quick | --full] [--build DIR]"""
import math
import os

import chartlib as cl
from chartlib import plt

opt = cl.Options()
if opt.quick:
    WALLS, BINS, REPEATS, SPP, BUDGET = [32, 64], [128, 512], 3, 1024, 60
    REPEAT_BUDGET = 1  # s: no further repeat once a method's runs add up to this
    SKIP = set()
else:
    WALLS, BINS, REPEATS, SPP, BUDGET = [32, 64, 128], [128, 256, 512], 3, 2048, 60
    REPEAT_BUDGET = 10  # s: no further repeat once a method's runs add up to this
    SKIP = {(m, 128) for m in cl.SLOW}  # direct-integration methods at 128^2 x 512 (none now)
WINDOW_PS = 512 * 32  # the stock config's window

base = cl.stock_config("letter4")
rows = []
timed_out = {}
for n in WALLS:
    for bins in BINS:
        cfg = cl.with_changes(base, scan={"sensor_grid": [n, n]},
                              time={"bins": bins, "bin_width_ps": WINDOW_PS / bins},
                              render={"samples_per_point": SPP})
        cap = os.path.join(opt.work, f"letter4_{n}_{bins}.h5")
        cl.render(opt, cfg, cap)
        run = [lab for lab, _ in cl.METHODS if (lab, n) not in SKIP and (lab, n) not in timed_out]
        got = {r["method"]: r for r in cl.sweep(opt, cap, [(lab, cl.spec(lab)) for lab in run], budget=BUDGET,
                                                 repeats=REPEATS, repeat_budget=REPEAT_BUDGET)}
        for lab, r in got.items():
            if r["status"] == "timeout":  # more bins would take longer still
                timed_out[(lab, n)] = bins
        for label, _ in cl.METHODS:
            row = {"wall": n, "bins": bins}
            why = (f"not run: over the budget at {timed_out[(label, n)]} bins" if (label, n) in timed_out
                   else "not run at this size (see README)")
            row.update(got.get(label, {"method": label, "status": "skipped", "error": why}))
            rows.append(row)
            print(f"[{opt.elapsed():6.0f} s] {n}^2 x {bins}: {label}: {row['status']} "
                  f"{cl.fmt(row.get('seconds'))} s rmse {cl.fmt(row.get('depth_rmse_cm'))} cm "
                  f"ssim {cl.fmt(row.get('ssim'))} {row.get('error', '')}", flush=True)
        os.remove(cap)

keys = ["method", "wall", "bins", "status", "seconds", "repeats", "peak_mib", "depth_rmse_cm", "depth_mae_cm",
        "coverage", "psnr_db", "ssim", "error"]
cl.write_csv("pareto", rows, keys)
ok = [r for r in rows if r["status"] == "ok"]
front_rmse = cl.pareto_front([(r["seconds"], r["depth_rmse_cm"]) for r in ok])
front_ssim = cl.pareto_front([(r["seconds"], -r["ssim"]) for r in ok])
for i in front_rmse:
    ok[i]["front"] = "depth"
for i in front_ssim:
    ok[i]["front"] = (ok[i].get("front", "") + " ssim").strip()
for r in rows:
    r["size"] = f"{r['wall']}² × {r['bins']}"
cl.write_pivot("pareto", rows, "method", "size",
               lambda r: f"{cl.fmt(r['seconds'], 2)} s · {cl.fmt(r['depth_rmse_cm'], 2)} cm · {r['ssim']:.2f}"
                         + (" ·**P**" if r.get("front") else ""),
               "Cells: method time · depth RMSE · SSIM; **P**: on the Pareto front (depth or SSIM against time). "
               f"letter4, {opt.mode} mode, median of up to {REPEATS} runs (no further repeat once they add up to {REPEAT_BUDGET} s), "
               f"budget {REPEATS} x {BUDGET} s a method and size, {SPP} paths per point.")

fig, axes = plt.subplots(1, 2, figsize=(13, 5.5))
for ax, key, front, ylab in [(axes[0], "depth_rmse_cm", front_rmse, "depth RMSE (cm, log)"),
                             (axes[1], "ssim", front_ssim, "SSIM of the front projection")]:
    for label, _ in cl.METHODS:
        c, mk = cl.STYLE[label]
        pts = [r for r in ok if r["method"] == label]
        if not pts:
            ax.plot([], [], marker=mk, color=c, ls="none", label=label + " (no successful run)")
            continue
        # marker size: wall resolution; filled: most bins, hollow: fewer
        for r in pts:
            ax.plot(r["seconds"], r[key], marker=mk, color=c, ms=4 + 2 * math.log2(r["wall"] / 16),
                    mfc=c if r["bins"] == max(BINS) else "none", ls="none")
        ax.plot([], [], marker=mk, color=c, ls="none", label=label)
    fx = [ok[i]["seconds"] for i in front]
    fy = [ok[i][key] for i in front]
    ax.step(fx, fy, where="post", color="k", lw=1.2, ls="--", label="Pareto front (all runs)")
    ax.set_xscale("log")
    if key == "depth_rmse_cm":
        ax.set_yscale("log")
    ax.set_xlabel("method run time (s, log)")
    ax.set_ylabel(ylab)
    ax.grid(True, which="both", alpha=0.3)
    bad = [r for r in rows if r["status"] not in ("ok", "skipped")]
    if key == "ssim":
        ax.set_ylim(-0.05, 1)
    xs = [r["seconds"] if r["seconds"] and math.isfinite(r["seconds"]) else ax.get_xlim()[1] for r in bad]
    cl.mark_failures(ax, xs, [f"{r['method']} {r['wall']}^2x{r['bins']} {r['status']}" for r in bad],
                     where="top" if key == "depth_rmse_cm" else "bottom")
axes[0].set_title("depth error against time (lower left is better)")
axes[1].set_title("front-view similarity against time (upper left is better)")
axes[1].legend(fontsize=7, loc="lower right", ncol=2)
fig.suptitle(f"letter 4: walls {WALLS} (marker size), bins {BINS} (filled: {max(BINS)}), every method")
cl.footer(fig, opt, "Failing runs: red-edged X at the edge. Skipped: " +
          (", ".join(sorted({f'{m} at {n}^2' for m, n in SKIP})) or "none"))
fig.tight_layout(rect=(0, 0.02, 1, 0.96))
cl.save(fig, "pareto")
print(f"pareto: {len(rows)} rows in {opt.elapsed():.0f} s")
