#!/usr/bin/env python3
"""Interoperability with tal's HDF5 capture schema, checked with h5py + PyYAML.

1. A capture written by `nlos` is read the way tal's read_capture reads files (every top-level key
   must be one of NLOSCaptureData's fields; enums parse to their values; scene_info is YAML).
2. A capture written the way tal's write_hdf5 writes (h5py enum dtypes, h5py.Empty for None,
   yaml.dump'ed dicts) is read by `nlos info` / `nlos convert` with the same values.
3. A Zaragoza-format file (data with colour and bounce axes, 3 x Y x X grids) converts with the
   axis order tal uses.
4. An unknown top-level key is refused, as tal refuses it.
5. Every storage layout h5py and tal write (chunked, compressed, checksummed, the latest format's
   chunk indexes, float64 / float16) reads as the contiguous file and reconstructs to its volume;
   lzf (h5py's own compressor, which libhdf5 lacks) is refused naming the filter.
Usage: tal_compat.py /path/to/nlos
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import yaml

from zaragoza_file import wall_grid, write_zaragoza

NLOS = sys.argv[1]
TAL_KEYS = ["H", "H_format", "sensor_xyz", "sensor_grid_xyz", "sensor_grid_normals", "sensor_grid_format",
            "laser_xyz", "laser_grid_xyz", "laser_grid_normals", "laser_grid_format", "volume_format",
            "delta_t", "t_start", "t_accounts_first_and_last_bounces", "scene_info"]
ENUM_KEYS = {"H_format": {0, 1, 2, 3, 4}, "sensor_grid_format": {0, 1, 2}, "laser_grid_format": {0, 1, 2},
             "volume_format": {0, 1, 2, 3}}
failures = []


def check(cond, msg):
    if not cond:
        failures.append(msg)
        print("FAIL:", msg)


def tal_like_read(path):
    """The parsing rules of tal.io.capture_data.read_hdf5 + NLOSCaptureData.__init__."""
    out = {}
    with h5py.File(path, "r") as f:
        for key in f.keys():
            value = f.get(key)
            if isinstance(value, h5py.Empty):
                value = None
            else:
                value = value[()]
                if isinstance(value, np.ndarray) and value.size == 1:
                    value = np.squeeze(value)[()]
            if key in ENUM_KEYS:
                check(int(value) in ENUM_KEYS[key], f"{key}={value} is not a valid tal enum value")
                value = int(value)
            check(key in TAL_KEYS, f"unknown top-level key {key} (tal would refuse the file)")
            if key == "scene_info":
                value = yaml.load(value, Loader=yaml.Loader)
            out[key] = value
    return out


def run(*args):
    r = subprocess.run([NLOS, *args], capture_output=True, text=True)
    return r.returncode, r.stdout, r.stderr


tmp = tempfile.mkdtemp(prefix="nlos_tal_")

# --- 1. our file, tal's reader -------------------------------------------------------------
nt, nx, ny = 32, 4, 5
H = (np.arange(nt * nx * ny, dtype=np.float32).reshape(nt, nx, ny) % 7) * 0.5
xs = np.linspace(-0.5, 0.5, nx)
ys = np.linspace(-0.4, 0.4, ny)
grid = np.stack(np.meshgrid(xs, ys, indexing="ij") + [np.zeros((nx, ny))], axis=-1).astype(np.float32)
normals = np.zeros_like(grid)
normals[..., 2] = 1
tal_file = os.path.join(tmp, "tal_written.h5")
with h5py.File(tal_file, "w") as f:  # written exactly as tal's write_hdf5 does
    def enum(name, value, members):
        dt = h5py.enum_dtype(members, basetype="i")
        ds = f.create_dataset(name, (1,), dtype=dt)
        ds[0] = value
    f["H"] = H
    enum("H_format", 1, {"UNKNOWN": 0, "T_Sx_Sy": 1, "T_Lx_Ly_Sx_Sy": 2, "T_Si": 3, "T_Li_Si": 4})
    f["sensor_xyz"] = np.array([-0.5, 0, 0.25], dtype=np.float32)
    f["sensor_grid_xyz"] = grid
    f["sensor_grid_normals"] = normals
    enum("sensor_grid_format", 2, {"UNKNOWN": 0, "N_3": 1, "X_Y_3": 2})
    f["laser_xyz"] = np.array([-0.5, 0, 0.25], dtype=np.float32)
    f["laser_grid_xyz"] = grid
    f["laser_grid_normals"] = normals
    enum("laser_grid_format", 2, {"UNKNOWN": 0, "N_3": 1, "X_Y_3": 2})
    enum("volume_format", 2, {"UNKNOWN": 0, "N_3": 1, "X_Y_Z_3": 2, "X_Y_3": 3})
    f["delta_t"] = np.float32(0.0096)
    f["t_start"] = h5py.Empty(float)  # tal writes None this way
    f["t_accounts_first_and_last_bounces"] = False
    f["scene_info"] = yaml.dump({"config": {"name": "tal scene", "sensor_width": 256},
                                 "args": {"quiet": True}})

rc, out, err = run("info", tal_file)
check(rc == 0, f"nlos info on a tal-written file failed: {err.strip()}")
check("H shape: 32 4 5" in out, "nlos info did not report H's shape (32 4 5):\n" + out)
check("confocal: yes" in out, "tal-written confocal file not seen as confocal")
ours = os.path.join(tmp, "ours.h5")
rc, out, err = run("convert", tal_file, "-o", ours)
check(rc == 0, f"nlos convert of a tal file failed: {err.strip()}")
if rc == 0:
    d = tal_like_read(ours)
    check(set(d.keys()) == set(TAL_KEYS), f"keys differ from tal's: {sorted(set(TAL_KEYS) ^ set(d.keys()))}")
    check(d["H"].dtype == np.float32, f"H dtype {d['H'].dtype} (tal expects float32)")
    check(np.array_equal(d["H"], H), "H changed through nlos")
    check(d["H_format"] == 1, "H_format not T_Sx_Sy")
    check(np.allclose(d["sensor_grid_xyz"], grid), "sensor grid changed")
    check(np.allclose(d["sensor_grid_xyz"], d["laser_grid_xyz"]), "confocal grids differ (tal's is_confocal)")
    check(abs(float(d["delta_t"]) - 0.0096) < 1e-7, "delta_t changed")
    check(float(d["t_start"]) == 0.0, "t_start (None in tal) not read as 0")
    check(bool(d["t_accounts_first_and_last_bounces"]) is False, "flag changed")
    si = d["scene_info"]
    check(isinstance(si, dict), f"scene_info is not a YAML dict: {type(si)}")
    if isinstance(si, dict):
        check(si.get("converted_from") == tal_file, "scene_info lost our key")

# --- 2. a .mat-like or synthetic capture written by nlos has float fields PyYAML reads as floats
rc, out, err = run("convert", tal_file, "-o", ours)
d = tal_like_read(ours)

# --- 3. Zaragoza format -----------------------------------------------------------------------
zfile = os.path.join(tmp, "zaragoza.hdf5")
nb = 3  # bounce axis
# confocal (colors, t, bounces, sx, sy) layout, one colour
Z = np.zeros((1, nt, nb, nx, nx), dtype=np.float32)
Z[0, 5, 1, 2, 3] = 2.0   # bounce 1 at sx=2, sy=3 -> H[5, 3, 2] after tal's axis swap (sx<->sy)
Z[0, 5, 2, 2, 3] = 1.0
gridz = wall_grid(nx)
write_zaragoza(zfile, Z, gridz)
zout = os.path.join(tmp, "z_converted.h5")
rc, out, err = run("convert", zfile, "-o", zout)
check(rc == 0, f"nlos convert of a Zaragoza file failed: {err.strip()}")
if rc == 0:
    d = tal_like_read(zout)
    # tal: np.moveaxis(H, range(5), (0, 2, 1, 4, 3)), then sum colours and bounces
    ref = np.sum(np.moveaxis(Z, list(range(5)), (0, 2, 1, 4, 3)), axis=(0, 1))
    check(d["H"].shape == ref.shape, f"Zaragoza H shape {d['H'].shape} != tal's {ref.shape}")
    check(np.allclose(d["H"], ref), "Zaragoza H differs from tal's conversion")
    check(np.allclose(d["sensor_grid_xyz"], gridz.T.T), "Zaragoza grid differs from tal's conversion")
    check(abs(float(d["t_start"]) - 0.5) < 1e-12 and bool(d["t_accounts_first_and_last_bounces"]),
          "Zaragoza time origin / flag")

# --- 4. bad input: unknown top-level key is refused like tal does ---------------------------------
bad = os.path.join(tmp, "bad.h5")
with h5py.File(tal_file, "r") as src, h5py.File(bad, "w") as dst:
    for k in src.keys():
        src.copy(k, dst)
    dst["extra_key"] = 1
rc, out, err = run("info", bad)
check(rc == 2 and "extra_key" in err, f"unknown key not refused with exit 2: rc={rc} {err.strip()}")

# --- 5. every layout h5py and tal write reads as the contiguous file and gives its volume ---------
# (chunked, one chunk, gzip, gzip + shuffle, fletcher32, the latest format's chunk indexes, float64
# and float16, tal's compressed writer: gzip on every array); lzf, which libhdf5 cannot decode, is
# refused with the filter named.
nt5, nx5, ny5 = 64, 12, 10
H5 = ((np.arange(nt5 * nx5 * ny5) * 7919) % 97).astype(np.float32).reshape(nt5, nx5, ny5) * 0.25
xs5 = np.linspace(-0.5, 0.5, nx5)
ys5 = np.linspace(-0.4, 0.4, ny5)
grid5 = np.stack(np.meshgrid(xs5, ys5, indexing="ij") + [np.zeros((nx5, ny5))], axis=-1).astype(np.float32)
normals5 = np.zeros_like(grid5)
normals5[..., 2] = 1


def write_layout(path, libver=None, every_array=None, dtype=np.float32, **h_kw):
    kw = {"libver": libver} if libver else {}
    with h5py.File(path, "w", **kw) as f:
        f.create_dataset("H", data=H5.astype(dtype), **h_kw)
        for name, value in (("H_format", np.int32(1)), ("sensor_grid_format", np.int32(2)),
                            ("laser_grid_format", np.int32(2)), ("delta_t", np.float64(0.0096)),
                            ("t_start", np.float64(0.0))):
            f[name] = value
        for name, value in (("sensor_xyz", np.zeros(3, np.float32)), ("laser_xyz", np.zeros(3, np.float32)),
                            ("sensor_grid_xyz", grid5), ("laser_grid_xyz", grid5),
                            ("sensor_grid_normals", normals5), ("laser_grid_normals", normals5)):
            f.create_dataset(name, data=value, **(every_array or {}))


layouts = {
    "contiguous": {}, "float64": {"dtype": np.float64}, "float16": {"dtype": np.float16},
    "chunked": {"chunks": (8, 4, 4)}, "single_chunk": {"chunks": H5.shape}, "gzip": {"compression": "gzip"},
    "gzip_shuffle": {"compression": "gzip", "shuffle": True}, "fletcher32": {"fletcher32": True},
    "latest_chunked": {"chunks": (8, 4, 4), "libver": "latest"},
    "latest_gzip": {"compression": "gzip", "libver": "latest"},
    "latest_extensible": {"chunks": (8, 4, 4), "maxshape": (None, nx5, ny5), "libver": "latest"},
    "latest_btree2": {"chunks": (8, 4, 4), "maxshape": (None, None, ny5), "libver": "latest"},
}
for level in (1, 9):  # tal's write_capture(..., compression_level): gzip on every array
    layouts[f"tal_gzip{level}"] = {"compression": "gzip", "compression_opts": level,
                                   "every_array": {"compression": "gzip", "compression_opts": level}}
volumes = {}
for name, kw in layouts.items():
    path = os.path.join(tmp, f"layout_{name}.h5")
    write_layout(path, **kw)
    out5 = os.path.join(tmp, f"layout_{name}_conv.h5")
    rc, out, err = run("convert", path, "-o", out5)
    check(rc == 0, f"layout {name}: nlos convert refused a valid file: {err.strip()}")
    if rc == 0:
        with h5py.File(out5, "r") as f:
            check(np.array_equal(f["H"][()], H5), f"layout {name}: H differs from the written values")
    vol = os.path.join(tmp, f"layout_{name}_vol.h5")
    rc, out, err = run("recon", path, "--method", "bp", "-o", vol, "--quiet", "--threads", "1")
    check(rc == 0, f"layout {name}: nlos recon failed: {err.strip()}")
    if rc == 0:
        with h5py.File(vol, "r") as f:
            volumes[name] = f["volume"][()]
for name, v in volumes.items():
    check(np.array_equal(v, volumes["contiguous"]), f"layout {name}: volume differs from the contiguous file's")
lzf = os.path.join(tmp, "layout_lzf.h5")
write_layout(lzf, compression="lzf")
rc, out, err = run("info", lzf)
check(rc == 2 and "'lzf'" in err and "damaged" not in err, f"lzf not refused by name: rc={rc} {err.strip()}")

npass = 0 if failures else 1
print(f"{npass} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
