#!/usr/bin/python3
"""Captures of a point-like target seen through relay walls that are not planes, for checking
reconstructions of non-planar captures: a 4 cm Lambertian patch facing the wall at two known
positions, behind a flat wall (the control), a wall with a 15 cm step and a convex cylinder section
(radius 1 m), each scanned confocally on a 64 x 64 grid over the 1 m x 1 m wall (4096 paths a
point, 32 ps bins, the default time window: the path lengths the target can produce).

Writes into OUT_DIR, per capture <wall>_<target>: the scene (.gltf), its capture config (.json) and
the capture (.h5); and truth.json with every target's true centre in world coordinates, in the
relay wall's frame (scene_info.relay_wall: centre at the origin, normal +z, u = +x, v = +y; the
frame the scene was built in) and in the capture's own frame (core/wall_frame.h wall_frame_of:
centre = mean scan point, normal = mean scan normal, u along the grid's first axis: the frame
`nlos recon` puts its volumes in today). Prints one line per capture.

--recon also reconstructs each capture with `nlos recon --method fbp` and `--method rsd` with their
default flags (off a planar grid fbp integrates directly and rsd backprojects the phasor field, by
themselves) and reports where each volume's brightest voxel lies (refined by a parabola through its neighbours along each axis) against the truth.

Usage: /usr/bin/python3 benchmarks/nonplanar_walls.py OUT_DIR [--build=build] [--samples=4096] [--recon]
"""
import json
import os
import subprocess
import sys

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
args = [a for a in sys.argv[1:] if not a.startswith("--")]
opts = dict((a[2:].split("=", 1) + [""])[:2] for a in sys.argv[1:] if a.startswith("--"))
if len(args) != 1 or not set(opts) <= {"build", "samples", "recon"}:
    sys.exit(__doc__)
OUT = os.path.abspath(args[0])
NLOS = os.path.join(os.path.abspath(opts.get("build") or os.path.join(ROOT, "build")), "nlos")
SAMPLES = int(opts.get("samples") or 4096)
RECON = "recon" in opts

WALLS = {
    "plane": ["--wall", "plane"],
    "step": ["--wall", "step", "--wall_step", "0.15", "--wall_step_x", "0"],
    "cylinder": ["--wall", "cylinder", "--wall_radius", "1", "--wall_segments", "128"],
}
# Target centres (world = the relay wall's frame): A in front of the step's raised half, B of its
# lower half.
TARGETS = {"A": (0.12, 0.08, 0.9), "B": (-0.2, -0.15, 1.0)}
SIDE = 0.04


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr}")
    return r.stdout


def capture_frame(f):
    """wall_frame_of(sensor_grid) of core/wall_frame.cpp, for an X_Y_3 grid."""
    xyz = f["sensor_grid_xyz"][()].reshape(-1, 3)
    nrm = f["sensor_grid_normals"][()].reshape(-1, 3)
    nx, ny = f["sensor_grid_xyz"].shape[:2]
    c = xyz.mean(axis=0)
    n = nrm.sum(axis=0)
    n /= np.linalg.norm(n)
    u = xyz[(nx - 1) * ny] - xyz[0]
    u -= n * np.dot(u, n)
    u /= np.linalg.norm(u)
    return c, u, np.cross(n, u), n


def peak(vol_path):
    """The brightest voxel of the volume, refined by a parabola along each axis (volume frame)."""
    with h5py.File(vol_path, "r") as f:
        v = f["volume"][()]
        axes = [f["x"][()], f["y"][()], f["z"][()]]
    i = np.unravel_index(np.argmax(v), v.shape)
    out = []
    for k in range(3):
        a = axes[k]
        x = a[i[k]]
        if 0 < i[k] < len(a) - 1:
            lo, hi = list(i), list(i)
            lo[k] -= 1
            hi[k] += 1
            y0, y1, y2 = v[tuple(lo)], v[i], v[tuple(hi)]
            den = y0 - 2 * y1 + y2
            if den < 0:
                x += 0.5 * (y0 - y2) / den * (a[1] - a[0])
        out.append(float(x))
    return np.array(out)


os.makedirs(OUT, exist_ok=True)
truth = {"target": {"kind": "patch", "side_m": SIDE, "facing": "the wall (normal -z)", "albedo": 0.8}, "captures": {}}
print(f"{'capture':12s} {'target (wall frame)':>26s} {'target (capture frame)':>26s}" +
      ("  peaks of fbp and rsd (capture frame) and their errors" if RECON else ""))
for wall, wall_args in WALLS.items():
    for name, centre in TARGETS.items():
        stem = f"{wall}_{name}"
        gltf, cfg, cap = (os.path.join(OUT, stem + ext) for ext in (".gltf", ".json", ".h5"))
        run([NLOS, "scene", "patch", "--width", str(SIDE), "--height", str(SIDE), "--center",
             ",".join(map(str, centre)), "--wall_size", "1,1", *wall_args, "-o", gltf])
        config = {"scene": os.path.basename(gltf),
                  "scan": {"type": "confocal", "sensor_grid": [64, 64]},
                  "time": {"bin_width_ps": 32},
                  "render": {"samples_per_point": SAMPLES, "seed": 1},
                  "output": os.path.basename(cap)}
        with open(cfg, "w") as f:
            json.dump(config, f, indent=1)
        run([NLOS, "render", cfg, "--quiet"])
        with h5py.File(cap, "r") as f:
            c, u, v, n = capture_frame(f)
            info = json.loads(f["scene_info"][()])
            t0, nt, dt = float(f["t_start"][()]), f["H"].shape[0], float(f["delta_t"][()])
        w = info["relay_wall"]
        wc, wn = np.array(w["center"]), np.array(w["normal"])
        wv = np.array(w["up"]) - wn * np.dot(w["up"], wn)
        wv /= np.linalg.norm(wv)
        wu = np.cross(wv, wn)
        p = np.array(centre, dtype=float)
        in_wall = [float(np.dot(p - wc, a)) for a in (wu, wv, wn)]
        in_cap = [float(np.dot(p - c, a)) for a in (u, v, n)]
        entry = {"capture": os.path.basename(cap), "scene": os.path.basename(gltf), "wall": wall,
                 "wall_args": " ".join(wall_args), "target_world": list(centre),
                 "target_in_wall_frame": in_wall,
                 "wall_frame": {"center": list(wc), "u": list(wu), "v": list(wv), "n": list(wn)},
                 "target_in_capture_frame": in_cap,
                 "capture_frame": {"center": c.tolist(), "u": u.tolist(), "v": v.tolist(), "n": n.tolist()},
                 "time_window_m": [t0, t0 + nt * dt], "scan_depth_range_m": w.get("scan_depth_range", [0, 0])}
        line = f"{stem:12s} {'(%.3f, %.3f, %.3f)' % tuple(in_wall):>26s} {'(%.3f, %.3f, %.3f)' % tuple(in_cap):>26s}"
        if RECON:
            # Default flags: off a planar grid fbp integrates directly and rsd backprojects the
            # phasor field by themselves.
            for method in ("fbp", "rsd"):
                vol = os.path.join(OUT, f"{stem}_{method}.h5")
                run([NLOS, "recon", cap, "--method", method, "-o", vol, "--quiet"])
                q = peak(vol)
                err = float(np.linalg.norm(q - np.array(in_cap)))
                entry[f"{method}_peak_in_capture_frame"] = q.tolist()
                entry[f"{method}_error_m"] = err
                line += f" {method} {'(%.3f, %.3f, %.3f)' % tuple(q):>24s} {err * 100:5.2f} cm"
        truth["captures"][stem] = entry
        print(line, flush=True)
with open(os.path.join(OUT, "truth.json"), "w") as f:
    json.dump(truth, f, indent=1)
print(f"wrote {len(truth['captures'])} captures and truth.json to {OUT}")
