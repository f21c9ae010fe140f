#!/usr/bin/python3
"""Parsimony: what asking for more than the scene needs costs and buys.
Renderer (letter 4, 32 x 32 confocal, the stock 512 bins of 32 ps, max 3 bounces): the default
against more bounces (6), a wider time window (1024 bins of 32 ps) and finer bins (1024 of 16 ps),
each at the same paths per point. Error = ||H - H_ref|| / ||H_ref|| on the default's bins (wider
window: its first 512 bins; finer bins: pairs summed), H_ref the default config at 16x the paths
with another seed; "change of the mean" = the same distance between the variant's and the
default's high-sample references (what the extra work adds to the expected signal).
RSD (letter 4, 64 x 64): the automatic frequency band (pulse spectrum above 1e-3 of its peak)
against narrower and wider thresholds, and the automatic volume (the wall's extent, so the padded
grid M = 2N - 1 per side) against laterally wider volumes (larger padded grids); time (median of
repeats), depth RMSE and SSIM. rsd has no separate padding knob: the padding follows the volume.
Writes benchmarks/results/parsimony_render.{csv,md} and parsimony_rsd.{csv,md} and parsimony.png.
Usage: benchmarks/parsimony_chart.py [--quick | --full] [--build DIR]"""
import os
import statistics

import numpy as np

import chartlib as cl
from chartlib import plt

opt = cl.Options()
Q = opt.quick
SPP, REPEATS = (512, 2) if Q else (4096, 3)
base = cl.with_changes(cl.stock_config("letter4"), scan={"sensor_grid": [32, 32]}, render={"samples_per_point": SPP})
VARIANTS = [
    ("default (3 bounces, 512 x 32 ps)", {}, None),
    ("6 bounces", {"render": {"max_bounces": 6}}, None),
    ("wider window (1024 x 32 ps)", {"time": {"bins": 1024}}, "crop"),
    ("finer bins (1024 x 16 ps)", {"time": {"bins": 1024, "bin_width_ps": 16}}, "pairs"),
]


def to_default(h, how):
    if how == "crop":
        return h[:512]
    if how == "pairs":
        return h[0::2] + h[1::2]
    return h


def variant_cfg(ch, spp):
    c = cl.with_changes(base, **ch)
    c["render"]["samples_per_point"] = spp
    return c


refs = {}
for name, ch, how in VARIANTS:
    p = os.path.join(opt.work, f"ref_{len(refs)}.h5")
    cl.render(opt, variant_cfg(ch, 16 * SPP), p, seed=1000)
    refs[name] = to_default(cl.load_h(p), how)
ref = refs[VARIANTS[0][0]]
rn = np.linalg.norm(ref)
rrows = []
for i, (name, ch, how) in enumerate(VARIANTS):
    secs, errs = [], []
    for r in range(REPEATS):
        p = os.path.join(opt.work, f"var_{i}.h5")
        secs.append(cl.render(opt, variant_cfg(ch, SPP), p, seed=1 + r))
        errs.append(float(np.linalg.norm(to_default(cl.load_h(p), how) - ref) / rn))
    rrows.append({"variant": name, "seconds": statistics.median(secs), "rel_error": statistics.median(errs),
                  "mean_change": float(np.linalg.norm(refs[name] - ref) / rn), "spp": SPP})
    print(f"[{opt.elapsed():5.0f} s] {name}: {rrows[-1]}", flush=True)
t0 = rrows[0]["seconds"]
for r in rrows:
    r["time_ratio"] = r["seconds"] / t0
cl.write_csv("parsimony_render", rrows, ["variant", "spp", "seconds", "time_ratio", "rel_error", "mean_change"])
cl.write_md("parsimony_render", rrows, [("variant", "render config"), ("seconds", "tracing (s)"),
                                        ("time_ratio", "time / default"), ("rel_error", "error vs default reference"),
                                        ("mean_change", "change of the mean")],
            f"Letter 4, 32 x 32 confocal, {SPP} paths per point, median of {REPEATS} seeds. {opt.mode} mode.")

# RSD knobs on one capture.
N = 32 if Q else 64
cap = os.path.join(opt.work, "rsd_letter4.h5")
cl.render(opt, cl.with_changes(cl.stock_config("letter4"), scan={"sensor_grid": [N, N]},
                               render={"samples_per_point": 1024 if Q else 4096}), cap)
thresholds = [1e-1, 1e-2, 1e-3, 1e-5, 1e-7] if not Q else [1e-2, 1e-3, 1e-6]
widen = [1.0, 1.5, 2.0] if not Q else [1.0, 2.0]
specs = [(f"threshold {t:g}" + (" (auto)" if t == 1e-3 else ""), cl.spec("rsd", spectrum_threshold=t))
         for t in thresholds]
for w in widen:
    if w == 1.0:
        continue
    # the stock wall is 1 m (auto x, y range: the wall points, +-(N/2 - 1/2) d); rsd needs the
    # volume's samples on the wall lattice, so the wider range is the lattice extended outwards
    d = 1.0 / N
    h = (round(0.5 * w / d - 0.5) + 0.5) * d
    specs.append((f"volume x{w:g} wider", cl.spec("rsd", x_min=-h, x_max=h, y_min=-h, y_max=h)))
srows = cl.sweep(opt, cap, specs, budget=120, repeats=REPEATS)
for r in srows:
    print(f"[{opt.elapsed():5.0f} s] {r['method']}: {r['status']} {cl.fmt(r.get('seconds'))} s "
          f"rmse {cl.fmt(r.get('depth_rmse_cm'))} ssim {cl.fmt(r.get('ssim'))}", flush=True)
os.remove(cap)
cl.write_csv("parsimony_rsd", srows, ["method", "status", "seconds", "repeats", "peak_mib", "depth_rmse_cm",
                                      "coverage", "psnr_db", "ssim", "error"])
cl.write_md("parsimony_rsd", srows, [("method", "rsd setting"), ("seconds", "time (s)"), ("peak_mib", "peak (MiB)"),
                                     ("depth_rmse_cm", "depth RMSE (cm)"), ("psnr_db", "PSNR (dB)"), ("ssim", "SSIM"),
                                     ("status", "status")],
            f"rsd on letter 4, {N} x {N} x 512, median of {REPEATS} runs. {opt.mode} mode.")

fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
ax = axes[0]
for r, mk in zip(rrows, "osD^"):
    ax.plot(r["seconds"], r["rel_error"], mk, ms=8, label=f"{r['variant']} (change of the mean {r['mean_change']:.2g})")
ax.set_ylim(0, 1.3 * max(r["rel_error"] for r in rrows))
ax.legend(fontsize=7, loc="lower right")
ax.set_xlabel("tracing time (s)")
ax.set_ylabel("relative L2 error vs default reference")
ax.set_title(f"renderer: more than needed (letter 4, {SPP} paths/point)")
ax.grid(True, alpha=0.3)
ax = axes[1]
ok = [r for r in srows if r["status"] == "ok"]
for r, mk in zip(ok, "osD^v<>ph"):
    ax.plot(r["seconds"], r["ssim"], mk, ms=8, label=f"{r['method']}: depth RMSE {cl.fmt(r['depth_rmse_cm'])} cm")
ax.legend(fontsize=7)
cl.mark_failures(ax, [r["seconds"] or 0 for r in srows if r["status"] != "ok"],
                 [r["method"] for r in srows if r["status"] != "ok"], where="bottom")
ax.set_xlabel("rsd time (s)")
ax.set_ylabel("SSIM of the front projection")
ax.set_title(f"rsd: frequency band and volume/padding (letter 4, {N}^2)")
ax.grid(True, alpha=0.3)
cl.footer(fig, opt)
fig.tight_layout(rect=(0, 0.03, 1, 1))
cl.save(fig, "parsimony")
print(f"parsimony: {opt.elapsed():.0f} s")
