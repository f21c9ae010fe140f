"""Point-target captures straight from the measurement equation, written in tal's HDF5 schema.

An ideal point scatterer at p, the relay wall the plane z = 0 sampled on an n x n lattice of
spacing `spacing` centred at the origin:
  confocal:      H(x, t)   = delta(t - 2|x - p|) / |x - p|^4
  single laser:  H(x_c, t) = delta(t - |x_l - p| - |p - x_c|) / (|x_l - p|^2 |p - x_c|^2)
(t in metres of path, the wall legs left out as in `nlos render` with include_wall_legs false),
each delta band-limited into the bins as a Gaussian of FWHM `gamma` metres (its integral over
each bin). With `cosines` the Lambertian cosines of the rendered measurement equation
(docs/design.md) are included: cos at the laser and sensor wall points and at the target (a
patch facing the wall), i.e. (z/r_l)(z/r_c) twice. Shared by python/tests/test_psf_point.py and
reproduction/psf.py and visibility.py.
"""
import h5py
import numpy as np


def erf(x):
    """The error function, Abramowitz & Stegun 7.1.26 (absolute error <= 1.5e-7, below float32's
    resolution of the bin integrals): numpy has none, and scipy is not among the project's
    dependencies."""
    x = np.asarray(x, dtype=np.float64)
    s = np.sign(x)
    a = np.abs(x)
    t = 1.0 / (1.0 + 0.3275911 * a)
    poly = t * (0.254829592 + t * (-0.284496736 + t * (1.421413741 + t * (-1.453152027 + t * 1.061405429))))
    return s * (1.0 - poly * np.exp(-a * a))

_HFMT = {"UNKNOWN": 0, "T_Sx_Sy": 1, "T_Lx_Ly_Sx_Sy": 2, "T_Si": 3, "T_Li_Si": 4}
_GFMT = {"UNKNOWN": 0, "N_3": 1, "X_Y_3": 2}
_VFMT = {"UNKNOWN": 0, "N_3": 1, "X_Y_Z_3": 2, "X_Y_3": 3}


def wall_lattice(n, spacing):
    """(xs, grid): n samples per axis at `spacing`, centred on 0; grid (n, n, 3), z = 0."""
    xs = (np.arange(n) - (n - 1) / 2) * spacing
    gx, gy = np.meshgrid(xs, xs, indexing="ij")
    return xs, np.stack([gx, gy, np.zeros_like(gx)], axis=-1)


def point_response(p, n, spacing, delta_t, gamma, laser=None, cosines=False, margin=0.3):
    """(H (nt, n, n) float32, t_start, grid): the capture of a unit point scatterer at p.
    The time window covers every return with `margin` metres of path on each side."""
    p = np.asarray(p, dtype=float)
    _, grid = wall_lattice(n, spacing)
    rc = np.linalg.norm(grid - p, axis=-1)
    if laser is None:
        t = 2 * rc
        a = 1.0 / rc**4
        if cosines:
            a = a * (p[2] / rc) ** 4
    else:
        rl = float(np.linalg.norm(p - np.asarray(laser, dtype=float)))
        t = rl + rc
        a = 1.0 / (rl**2 * rc**2)
        if cosines:
            a = a * (p[2] / rl) ** 2 * (p[2] / rc) ** 2
    sig = gamma / (2 * np.sqrt(2 * np.log(2)))
    t_start = max(0.0, np.floor((t.min() - margin) / delta_t) * delta_t)
    nt = int(np.ceil((t.max() + margin - t_start) / delta_t))
    edges = t_start + delta_t * np.arange(nt + 1)
    H = np.empty((nt, n, n), dtype=np.float32)
    for i in range(n):  # row by row: (nt + 1) x n x n doubles at once would be large
        cdf = 0.5 * (1 + erf((edges[:, None] - t[i][None, :]) / (sig * np.sqrt(2))))
        H[:, i, :] = (np.diff(cdf, axis=0) * a[i][None, :]).astype(np.float32)
    return H, t_start, grid


def write_capture(path, H, grid, delta_t, t_start, laser=None):
    """Writes H (nt, n, n) on the X_Y_3 wall grid as a tal HDF5 capture: confocal (laser grid =
    sensor grid) or, with `laser` (x, y, z), one laser point (T_Sx_Sy, laser grid N_3 of one point)."""
    normals = np.zeros_like(grid, dtype=np.float32)
    normals[..., 2] = 1
    with h5py.File(path, "w") as f:
        def enum(name, value, members):
            ds = f.create_dataset(name, (1,), dtype=h5py.enum_dtype(members, basetype="i"))
            ds[0] = value

        f["H"] = np.ascontiguousarray(H, dtype=np.float32)
        enum("H_format", 1, _HFMT)
        f["sensor_xyz"] = np.zeros(3, dtype=np.float32)
        f["sensor_grid_xyz"] = grid.astype(np.float32)
        f["sensor_grid_normals"] = normals
        enum("sensor_grid_format", 2, _GFMT)
        if laser is None:
            f["laser_xyz"] = np.zeros(3, dtype=np.float32)
            f["laser_grid_xyz"] = grid.astype(np.float32)
            f["laser_grid_normals"] = normals
            enum("laser_grid_format", 2, _GFMT)
        else:
            f["laser_xyz"] = np.asarray(laser, dtype=np.float32)
            f["laser_grid_xyz"] = np.asarray([laser], dtype=np.float32)
            f["laser_grid_normals"] = np.asarray([[0, 0, 1]], dtype=np.float32)
            enum("laser_grid_format", 1, _GFMT)
        enum("volume_format", 0, _VFMT)
        f["delta_t"] = np.float64(delta_t)
        f["t_start"] = np.float64(t_start)
        f["t_accounts_first_and_last_bounces"] = False
        f["scene_info"] = "{original_format: SYNTHETIC_POINT}"


def point_capture(path, p, n, spacing, delta_t, gamma, laser=None, cosines=False, margin=0.3):
    """point_response() written to `path`; returns H's shape."""
    H, t0, grid = point_response(p, n, spacing, delta_t, gamma, laser, cosines, margin)
    write_capture(path, H, grid, delta_t, t0, laser)
    return H.shape
