"""Shared pieces of the chart benchmarks (benchmarks/*_chart.py): drive `nlos render`, `nlos recon`
and `nlos analyze metrics`, take medians, write CSV / markdown / PNG into benchmarks/results/ (full mode) or benchmarks/results/quick/ (quick mode).

Renders are `nlos render` processes, timed by the tracing time they report; reconstructions run
in bench_sweep (all methods on one capture in one process, scored in process with analysis/
metrics.h, as `nlos analyze metrics`) or bench_recon (scaling: one process a run), timed by the
method's own time, so process start-up and file I/O are left out.
A method that exits non-zero, exceeds its time budget or scores NaN is kept as a failing row
(status != "ok") and drawn as failing, never dropped."""
import copy
import csv
import json
import math
import os
import re
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RESULTS = os.path.join(ROOT, "benchmarks", "results")
STOCK = os.path.join(ROOT, "scenes", "stock")

# Every reconstruction method as (label, the equivalent `nlos recon` arguments, to reproduce a row
# by hand). fbp appears once per filter.
METHODS = [
    ("rsd", ["--method", "rsd"]),
    ("rsd-photo", ["--method", "rsd-photo"]),
    ("rsd-perspective", ["--method", "rsd-perspective"]),
    ("rsd-fresnel", ["--method", "rsd-fresnel"]),
    ("bp", ["--method", "bp"]),
    ("fbp-laplacian", ["--method", "fbp", "--filter", "laplacian"]),
    ("fbp-log", ["--method", "fbp", "--filter", "log"]),
    ("lct", ["--method", "lct"]),
    ("fk", ["--method", "fk"]),
    ("pf-lct", ["--method", "pf-lct"]),
]
# The same for bench_sweep: LABEL=METHOD[,key=value...]
METHOD_SPECS = {"fbp-laplacian": "fbp,filter=laplacian", "fbp-log": "fbp,filter=log"}


def spec(label, **keys):
    """bench_sweep spec of a method label (METHODS) with extra Params keys."""
    s = METHOD_SPECS.get(label, label)
    return s + "".join(f",{k}={v}" for k, v in keys.items())
STYLE = {  # colour, marker: fixed per method so every chart reads the same
    "rsd": ("C0", "o"), "rsd-photo": ("C1", "v"), "rsd-perspective": ("C2", "^"), "rsd-fresnel": ("C3", "<"),
    "bp": ("C4", "s"), "fbp-laplacian": ("C5", "D"), "fbp-log": ("C6", "P"), "lct": ("C7", "*"),
    "fk": ("C8", "h"), "pf-lct": ("C9", "X"),
}
# O(voxels x wall points): methods that run by direct integration on the charts' captures. None
# since bp and fbp take confocal data through the light cone (their --direct form is timed by
# bench_recon, results/recon.csv).
SLOW = set()


class Options:
    """Command-line options every chart script takes: --quick | --full, --build DIR, --threads N."""

    def __init__(self, argv=None):
        import argparse
        ap = argparse.ArgumentParser(description=sys.modules["__main__"].__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
        g = ap.add_mutually_exclusive_group()
        g.add_argument("--quick", action="store_true", help="small sizes, one or two repeats (smoke test)")
        g.add_argument("--full", action="store_true", help="the published charts")
        ap.add_argument("--build", default=os.path.join(ROOT, "build"), help="build directory holding nlos")
        ap.add_argument("--threads", type=int, default=2, help="threads per run (default 2)")
        ap.add_argument("--work", default=None, help="scratch directory (default out/charts/<name>)")
        a = ap.parse_args(argv)
        self.quick = not a.full
        self.mode = "quick" if self.quick else "full"
        self.build = os.path.abspath(a.build)
        self.nlos = os.path.join(self.build, "nlos")
        self.threads = a.threads
        name = os.path.splitext(os.path.basename(sys.modules["__main__"].__file__))[0]
        self.name = name
        self.work = a.work or os.path.join(ROOT, "out", "charts", name)
        os.makedirs(self.work, exist_ok=True)
        # quick runs (smoke tests) never overwrite the published full-mode results
        global RESULTS
        if self.quick:
            RESULTS = os.path.join(ROOT, "benchmarks", "results", "quick")
        os.makedirs(RESULTS, exist_ok=True)
        if not os.path.exists(self.nlos):
            sys.exit(f"error: {self.nlos} not found (build first, or pass --build)")
        self.t0 = time.time()

    def elapsed(self):
        return time.time() - self.t0


_UNITS = {"ms": 1e-3, "s": 1.0, "min": 60.0}


def _seconds(m):
    return float(m.group(1)) * _UNITS[m.group(2)]


def run(cmd, timeout=None):
    """(returncode, stdout + stderr); returncode None on timeout."""
    try:
        r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, ""
    return r.returncode, r.stdout + r.stderr


def stock_config(scene):
    """The stock config of `scene` with its paths made absolute (it is written elsewhere)."""
    c = json.load(open(os.path.join(STOCK, f"{scene}.json")))
    c["scene"] = os.path.join(STOCK, c["scene"])
    c.pop("output", None)
    return c


def photon_budget_sensor(ms):
    """The sensor of the photon-budget captures at an exposure of `ms` milliseconds: per ms, 20
    signal photons a scan point, 0.01 ambient and 0.001 dark counts a bin; 60 ps jitter."""
    return {"photons_per_point": 20.0 * ms, "ambient_per_bin": 0.01 * ms, "dark_counts_per_bin": 0.001 * ms,
            "jitter_fwhm_ps": 60}


def with_changes(cfg, **sections):
    """A copy of cfg with sections updated: with_changes(c, scan={"sensor_grid": [32, 32]})."""
    c = copy.deepcopy(cfg)
    for k, v in sections.items():
        c.setdefault(k, {}).update(v)
    return c


def render(opt, cfg, path, seed=None):
    """Renders cfg to path. Returns the tracing seconds (the renderer's own time)."""
    cpath = os.path.splitext(path)[0] + ".json"
    with open(cpath, "w") as f:
        json.dump(cfg, f, indent=1)
    cmd = [opt.nlos, "render", cpath, "-o", path, "--threads", str(opt.threads)]
    if seed is not None:
        cmd += ["--seed", str(seed)]
    rc, txt = run(cmd)
    if rc != 0:
        raise RuntimeError(f"render {cpath} failed: {txt.strip()[-400:]}")
    m = re.search(r"in [0-9.]+ (?:ms|s|min) \(tracing ([0-9.]+) (ms|s|min)\)", txt)
    return _seconds(m) if m else float("nan")


class _LineReader:
    """Lines from a pipe with a deadline per line (select on the raw fd, no hidden buffering)."""

    def __init__(self, fd):
        self.fd, self.buf = fd, b""

    def line(self, timeout):
        """A line (str), "" at end of file, None on timeout."""
        import select
        deadline = time.time() + timeout
        while b"\n" not in self.buf:
            left = deadline - time.time()
            if left <= 0 or not select.select([self.fd], [], [], left)[0]:
                return None
            chunk = os.read(self.fd, 65536)
            if not chunk:
                return ""
            self.buf += chunk
        line, self.buf = self.buf.split(b"\n", 1)
        return line.decode()


def sweep(opt, cap, specs, budget=120, repeats=1, repeat_budget=0):
    """Reconstructs cap with each (label, spec) in one bench_sweep process and scores it. A method
    that has not finished its runs after budget x repeats seconds is killed and recorded as
    "timeout"; one that
    has taken repeat_budget seconds (0: no limit) is not repeated further; one that
    crashes the process as "failed" (exit status); the rest run in a new process."""
    exe = os.path.join(opt.build, "benchmarks", "bench_sweep")
    rows, todo = [], list(specs)

    def num(x):
        return float(x) if x not in ("", "nan", "-nan", "inf") else None

    while todo:
        cmd = [exe, cap, *[f"{lab}={sp}" for lab, sp in todo], "--repeats", str(repeats), "--threads", str(opt.threads),
               "--repeat-budget", str(repeat_budget)]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, bufsize=0)
        rd = _LineReader(proc.stdout.fileno())
        done = 0
        for lab, sp in todo:
            line = rd.line(budget * repeats)
            done += 1
            if line is None:
                proc.kill()
                rows.append({"method": lab, "status": "timeout", "seconds": float(budget),
                             "error": f"over the {budget:.0f} s budget"})
                break
            if not line:
                rc = proc.wait()
                err = proc.stderr.read().decode(errors="replace").strip().splitlines()
                rows.append({"method": lab, "status": "failed", "seconds": float("nan"),
                             "error": (err[-1] if err else f"process exit {rc}")[:200]})
                break
            f = line.split(",", 12)
            row = {"method": lab, "status": f[1], "seconds": num(f[2]), "repeats": int(f[3]),
                   "peak_mib": (num(f[4]) or float("nan")) / 2**20, "error": f[12]}
            if f[1] != "failed":
                rmse, mae = num(f[5]), num(f[6])
                row.update(depth_rmse_cm=None if rmse is None else 100 * rmse,
                           depth_mae_cm=None if mae is None else 100 * mae,
                           coverage=num(f[7]), psnr_db=num(f[8]), ssim=num(f[9]), shape_iou=num(f[10]),
                           ncc=num(f[11]))
            rows.append(row)
        if done < len(todo) and proc.poll() is None:
            proc.kill()
        proc.wait()
        proc.stdout.close()
        proc.stderr.close()
        todo = todo[done:]
    return rows


def fmt(v, nd=3):
    if v is None:
        return ""
    if isinstance(v, float):
        if not math.isfinite(v):
            return ""
        return f"{v:.{nd}g}" if abs(v) < 10 ** nd else f"{v:.0f}"
    return str(v)


def write_csv(name, rows, keys):
    path = os.path.join(RESULTS, name + ".csv")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: fmt(r.get(k), 6) if isinstance(r.get(k), float) else r.get(k, "") for k in keys})
    return path


def write_md(name, rows, cols, header_note=""):
    """Markdown table of rows; cols = [(key, heading)]. header_note: a line above the table."""
    path = os.path.join(RESULTS, name + ".md")
    with open(path, "w") as f:
        if header_note:
            f.write(header_note.rstrip() + "\n\n")
        f.write("| " + " | ".join(h for _, h in cols) + " |\n")
        f.write("|" + "---|" * len(cols) + "\n")
        for r in rows:
            cells = []
            for k, _ in cols:
                v = r.get(k)
                if k == "status" and v != "ok":
                    v = f"**{v}**" + (f": {r.get('error')}" if r.get("error") else "")
                cells.append(fmt(v))
            f.write("| " + " | ".join(cells) + " |\n")
    return path


def write_pivot(name, rows, row_key, col_key, cell, header_note="", col_label=str, row_order=None):
    """Compact markdown table: one row per row_key value, one column per col_key value, cells
    cell(row) for status "ok" and the status otherwise (failures' messages listed below)."""
    cols, rws = [], []
    for r in rows:
        if r[col_key] not in cols:
            cols.append(r[col_key])
        if r[row_key] not in rws:
            rws.append(r[row_key])
    try:
        cols.sort(key=float)
    except (TypeError, ValueError):
        pass
    if row_order:
        rws = [x for x in row_order if x in rws] + [x for x in rws if x not in row_order]
    at = {(r[row_key], r[col_key]): r for r in rows}
    notes = []
    path = os.path.join(RESULTS, name + ".md")
    with open(path, "w") as f:
        if header_note:
            f.write(header_note.rstrip() + "\n\n")
        f.write(f"| {row_key} | " + " | ".join(col_label(c) for c in cols) + " |\n")
        f.write("|" + "---|" * (len(cols) + 1) + "\n")
        for rk in rws:
            cells = []
            for c in cols:
                r = at.get((rk, c))
                if r is None:
                    cells.append("")
                elif r.get("status", "ok") == "ok":
                    cells.append(cell(r))
                else:
                    msg = r.get("error") or ""
                    if r["status"] != "skipped" and msg and msg not in notes:
                        notes.append(msg)
                    tag = f" [{notes.index(msg) + 1}]" if r["status"] != "skipped" and msg in notes else ""
                    cells.append(("*skipped*" if r["status"] == "skipped" else f"**{r['status']}**") + tag)
            f.write(f"| {rk} | " + " | ".join(cells) + " |\n")
        for i, m in enumerate(notes):
            f.write(f"\n[{i + 1}] {m}\n")
    return path


def pareto_front(points):
    """Indices of the points (x, y) not dominated when both are minimised, sorted by x."""
    idx = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], float("inf")
    for i in idx:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def mark_failures(ax, xs, labels, where="top", text=True):
    """Draws failing runs at the axis edge (X in the method's colour, red edge, clip off) at their
    x, stacked when several share an x, and lists them ("label" = "method status") in a box."""
    if not xs:
        return
    import matplotlib.transforms as mtransforms
    # the failing x's may lie outside the successful runs' range: widen the axis to hold them
    x0, x1 = ax.get_xlim()
    fx = [float(x) for x in xs if isinstance(x, (int, float)) and math.isfinite(x)]
    if fx:
        if ax.get_xscale() == "log":
            fx = [x for x in fx if x > 0] or [x0]
            ax.set_xlim(min(x0, min(fx) / 1.15), max(x1, max(fx) * 1.15))
        else:
            pad = 0.05 * (max(x1, max(fx)) - min(x0, min(fx)) or 1.0)
            ax.set_xlim(min(x0, min(fx) - pad), max(x1, max(fx) + pad))
    lo, hi = ax.get_ylim()
    y = hi if where == "top" else lo
    seen = {}
    for x, lab in zip(xs, labels):
        k = seen.get(x, 0)
        seen[x] = k + 1
        c, _ = STYLE.get(lab.split(" ")[0], ("k", "x"))
        off = mtransforms.offset_copy(ax.transData, fig=ax.figure, x=0, y=(-7 if where == "top" else 7) * k,
                                      units="points")
        ax.plot([x], [y], marker="X", ms=9, mfc=c, mec="red", mew=1.2, clip_on=False, zorder=5, ls="none",
                transform=off)
    if text:
        groups = {}
        for x, lab in zip(xs, labels):
            groups.setdefault(lab, []).append(fmt(float(x)) if isinstance(x, (int, float)) else str(x))
        lines = [f"{lab} at {', '.join(v)}" for lab, v in groups.items()]
        if len(lines) > 8:
            lines = lines[:8] + [f"... {len(lines) - 8} more (see the table)"]
        ax.text(0.99, 0.02 if where == "top" else 0.98, "failing (X at the edge):\n" + "\n".join(lines),
                transform=ax.transAxes, fontsize=5.5, color="red", ha="right", va="bottom" if where == "top" else "top",
                bbox={"facecolor": "white", "alpha": 0.8, "edgecolor": "red", "lw": 0.5}, zorder=6)


def footer(fig, opt, extra=""):
    host = os.uname().nodename
    fig.text(0.01, 0.005, f"{opt.mode} mode, {os.cpu_count()} cores, {opt.threads} threads, {host}, "
             f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}. {extra}", fontsize=6, color="0.4")


def save(fig, name):
    path = os.path.join(RESULTS, name + ".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def load_h(path):
    """H of a tal HDF5 capture as a float64 numpy array (time on axis 0)."""
    import h5py
    import numpy as np
    with h5py.File(path, "r") as f:
        return np.asarray(f["H"], dtype=np.float64)
