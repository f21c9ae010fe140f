"""What the reproduction pages share: their arguments, the process helpers (running `nlos`, failing
loudly, timing the steps), the Python module's import, and the render-and-score steps (a capture
config, `nlos analyze metrics`, the markdown tables and figures of the fragments, a movie's peak)."""
import argparse
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs")
IMAGES = os.path.join(DOCS, "images")
DPI = 72  # the fragments' figures


# ------------------------------------------------------------------------------------- arguments
def parser(description=None, nlos_default=None, out_default=None, mode_help=(None, None)):
    """The pages' common arguments: --nlos (the executable; required unless nlos_default), --out
    (the scratch folder; required unless out_default), and --quick (the default) / --full, exclusive.
    The caller adds its own (--docs, --images, --report-only, ...) and calls parse()."""
    ap = argparse.ArgumentParser(description=description)
    if nlos_default is None:
        ap.add_argument("--nlos", required=True, help="the nlos executable")
    else:
        ap.add_argument("--nlos", default=nlos_default)
    if out_default is None:
        ap.add_argument("--out", required=True, help="scratch folder (renders, volumes, section.md)")
    else:
        ap.add_argument("--out", default=out_default)
    g = ap.add_mutually_exclusive_group()
    g.add_argument("--quick", action="store_true", help=mode_help[0])
    g.add_argument("--full", action="store_true", help=mode_help[1])
    return ap


def parse(ap):
    """ap's arguments, with .mode ("quick" or "full")."""
    args = ap.parse_args()
    args.mode = "full" if args.full else "quick"
    return args


# ------------------------------------------------------------------------------ process helpers
class Page:
    """One page's run: its name (in messages), the nlos executable, and the timers of its steps."""

    def __init__(self, name, nlos, timers=()):
        self.name = name
        self.nlos = nlos
        self.timers = {k: 0.0 for k in timers}

    def fail(self, msg):
        sys.exit(f"{self.name}: {msg}")

    def tick(self, key, t):
        """Adds the time since t to the step `key`."""
        self.timers[key] += time.time() - t

    def cli(self, *a):
        """`nlos a...`: its stdout; fails with its stderr if it does not exit with 0."""
        p = subprocess.run([self.nlos, *map(str, a)], capture_output=True, text=True)
        if p.returncode != 0:
            self.fail(f"nlos {' '.join(map(str, a))} failed ({p.returncode}): {p.stderr.strip()}")
        return p.stdout


def run(cmd, cwd=None, fail=None, log=None, merge=False, keep_stderr=True):
    """Runs cmd (any values, as strings) and returns its stdout (with stderr appended, or merged in
    order with merge; without it if not keep_stderr). If it fails: what it printed goes to stderr,
    and fail(message) ends the run (default: exit with the message). log: a file that records the
    command and its output."""
    cmd = [str(c) for c in cmd]
    if log:
        log.write("$ " + " ".join(cmd) + "\n")
        log.flush()
    if merge:
        r = subprocess.run(cmd, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        out = r.stdout
    else:
        r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
        out = r.stdout + r.stderr
    if log:
        log.write(out)
    if r.returncode != 0:
        sys.stderr.write(out)
        (fail or sys.exit)(f"command failed ({r.returncode}): {' '.join(cmd)}")
    return r.stdout if not keep_stderr and not merge else out


def import_nlos(name, nlos_exe=None, prefer_beside=False, estimate_plans=False):
    """The nlos Python module: as PYTHONPATH finds it, else from the folder `python` beside
    nlos_exe (that one first with prefer_beside). estimate_plans: FFTW's estimated plans in this
    process and the commands it starts, unless NLOS_FFT_PLANNER says otherwise (no once-per-machine
    measuring, and every run plans alike: core/fft.h). Exits naming the page if there is none."""
    if estimate_plans:
        os.environ.setdefault("NLOS_FFT_PLANNER", "estimate")
    beside = os.path.join(os.path.dirname(os.path.abspath(nlos_exe)), "python") if nlos_exe else None
    if prefer_beside and beside and os.path.isdir(beside):
        sys.path.insert(0, beside)
        beside = None
    try:
        import nlos
    except ImportError as e:
        if not beside or not os.path.isdir(beside):
            sys.exit(f"{name}: cannot import the nlos Python module ({e}); set PYTHONPATH to its build folder")
        sys.path.insert(0, beside)
        import nlos
    return nlos


# ------------------------------------------------------------------------ render-and-score steps
def write_capture_config(path, scene, grid, spp, bin_ps, output, wall=1.0, jitter_ps=0, seed=1, max_bounces=3):
    """A confocal capture config (grid x grid on a wall x wall relay wall facing +z at the origin,
    bins of bin_ps) written to path; returns it."""
    cfg = {
        "scene": scene,
        "relay_wall": {"center": [0, 0, 0], "normal": [0, 0, 1], "up": [0, 1, 0], "size": [wall, wall], "albedo": 0.8},
        "scan": {"type": "confocal", "sensor_grid": [grid, grid]},
        "time": {"bin_width_ps": bin_ps},
        "render": {"samples_per_point": spp, "max_bounces": max_bounces, "seed": seed},
        "sensor": {"jitter_fwhm_ps": jitter_ps},
        "output": output,
    }
    with open(path, "w") as f:
        json.dump(cfg, f, indent=1)
    return cfg


def metrics_command(nlos_exe, volume, ground_truth, out, *extra):
    """`nlos analyze metrics` of a volume against a capture's ground truth, writing out.json."""
    return [nlos_exe, "analyze", "metrics", "--volume", volume, "--ground-truth", ground_truth, "--out", out, *extra]


def read_json(path):
    with open(path) as f:
        return json.load(f)


def table(header, rows):
    """A markdown table."""
    s = "| " + " | ".join(header) + " |\n|" + "---|" * len(header) + "\n"
    for r in rows:
        s += "| " + " | ".join(str(c) for c in r) + " |\n"
    return s


def save_figure(fig, folder, name, dpi=DPI):
    """Writes a matplotlib figure as folder/name and closes it; returns the fragment's link to it."""
    import matplotlib.pyplot as plt

    fig.savefig(os.path.join(folder, name), dpi=dpi)
    plt.close(fig)
    return f"images/{name}"


def course_peak(P, t, z, i, j, z0):
    """The peak of |P| over time at scan pixel (i, j) and depth z0 (linear between the two planes
    around it): its time, read with a parabola through the top three frames, and its value.
    P is (nt, nx, ny, nz) on time axis t and depth axis z (reproduction/ch23.py's movie reader,
    tested by python/tests/test_transient_timing.py)."""
    import numpy as np

    dt = t[1] - t[0]
    k = min(max(int(np.searchsorted(z, z0)), 1), len(z) - 1)
    w = (z0 - z[k - 1]) / (z[k] - z[k - 1])
    course = (1 - w) * P[:, i, j, k - 1] + w * P[:, i, j, k]
    m = int(np.argmax(course))
    tp = t[m]
    if 0 < m < len(t) - 1:
        y0, y1, y2 = course[m - 1], course[m], course[m + 1]
        den = y0 - 2 * y1 + y2
        if den < 0:
            tp += 0.5 * (y0 - y2) / den * dt
    return tp, float(course[m])
