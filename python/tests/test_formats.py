"""nlos.read_capture reads every capture format the CLI reads, as the CLI reads it.

Each file is written here (MATLAB v5 by hand, Zaragoza HDF5 with h5py), read from Python and
written back, and compared with `nlos convert` of the same file with the same options: every
dataset bit for bit, scene_info equal but for the "converted_from" entry convert adds. The values
are also checked against the formats' own layout (the authors' axis order and time offsets).
"""
import struct

import h5py
import numpy as np
import pytest
import yaml

import nlos
from conftest import run_cli
from test_cli_parity import assert_same_file
from zaragoza_file import wall_grid, write_zaragoza  # tests/, on the path through conftest

C = 299792458.0  # m/s, metres of path per second


def _element(kind, data):
    """A MAT v5 data element: tag (type, byte count), data, padding to 8 bytes."""
    return struct.pack("<II", kind, len(data)) + data + b"\0" * (-len(data) % 8)


def write_mat5(path, arrays):
    """A MATLAB v5 file of double arrays (uncompressed, little-endian): name -> array."""
    out = b"MATLAB 5.0 MAT-file, written by the nlos Python tests".ljust(116) + b"\0" * 8
    out += struct.pack("<H", 0x0100) + b"IM"
    for name, a in arrays.items():
        a = np.asarray(a, dtype="<f8")
        if a.ndim < 2:
            a = a.reshape(1, -1)
        body = _element(6, struct.pack("<II", 6, 0))          # miUINT32 array flags: mxDOUBLE_CLASS
        body += _element(5, struct.pack(f"<{a.ndim}i", *a.shape))  # miINT32 dimensions
        body += _element(1, name.encode())                      # miINT8 name
        body += _element(9, a.tobytes(order="F"))               # miDOUBLE real part, column-major
        out += struct.pack("<II", 14, len(body)) + body        # miMATRIX
    with open(path, "wb") as f:
        f.write(out)
    return str(path)


def _yaml(b):
    return yaml.load(b, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


def assert_same_as_convert(cap, src, tmp_path, flags=()):
    """cap (read from src by Python) written back equals `nlos convert src` with the same flags."""
    ours, cli = tmp_path / "py.h5", tmp_path / "cli.h5"
    cap.write(str(ours))
    run_cli("convert", src, "-o", cli, *flags)
    with h5py.File(ours, "r") as a, h5py.File(cli, "r") as b:
        assert sorted(a.keys()) == sorted(b.keys())
        for k in a.keys():
            if k == "scene_info":
                theirs = _yaml(b[k][()])
                assert theirs.pop("converted_from") == str(src)
                assert _yaml(a[k][()]) == theirs
            else:
                assert a[k].dtype == b[k].dtype and a[k].shape == b[k].shape, k
                assert np.asarray(a[k][()]).tobytes() == np.asarray(b[k][()]).tobytes(), k


def test_lct_mat(tmp_path):
    rng = np.random.default_rng(3)
    rect = rng.random((4, 5, 64))
    src = write_mat5(tmp_path / "lct.mat", {"rect_data": rect, "width": 0.5})
    cap = nlos.read_capture(src)
    assert cap.h_format == "T_Sx_Sy" and cap.is_confocal and cap.H.shape == (64, 4, 5)
    # MATLAB index (i, j) is wall point (i, N1-1-j); 4 ps bins by default
    assert np.array_equal(cap.H, rect[:, ::-1, :].transpose(2, 0, 1).astype(np.float32))
    assert cap.delta_t == pytest.approx(4e-12 * C, rel=1e-9)
    x = cap.sensor_grid_xyz[..., 0]
    assert x.min() == pytest.approx(-0.5) and x.max() == pytest.approx(0.5)  # -width .. +width
    assert_same_as_convert(cap, src, tmp_path)


def test_fk_mat_with_options(tmp_path):
    rng = np.random.default_rng(4)
    meas = rng.random((4, 4, 80))
    tof = rng.integers(0, 4, size=(4, 4)) * 16.0  # ps: whole bins of the 16 ps asked for below
    src = write_mat5(tmp_path / "fk.mat", {"meas": meas, "tofgrid": tof})
    cap = nlos.read_capture(src, bin_width_ps=16, downsample_t=2, max_bins=30, half_width=0.4)
    assert cap.H.shape == (30, 4, 4)
    assert cap.delta_t == pytest.approx(2 * 16e-12 * C, rel=1e-9)
    # each pixel moved earlier by its tofgrid bins, then pairs of bins summed
    i, j = 1, 2
    shift = int(tof[i, j] // 16)
    series = meas[i, j, shift:shift + 60].reshape(30, 2).sum(axis=1)
    assert np.allclose(cap.H[:, i, 4 - 1 - j], series, rtol=1e-6)
    assert cap.sensor_grid_xyz[..., 1].max() == pytest.approx(0.4)
    flags = ["--bin-width-ps", "16", "--downsample-t", "2", "--max-bins", "30", "--half-width", "0.4"]
    assert_same_as_convert(cap, src, tmp_path, flags)
    # recon reading the .mat itself takes the same options as keywords, as `nlos recon` takes the flags
    cli_vol = tmp_path / "cli_v.h5"
    run_cli("recon", src, "--method", "lct", "-o", cli_vol, "--quiet", *flags)
    vol = nlos.recon(src, "lct", bin_width_ps=16, downsample_t=2, max_bins=30, half_width=0.4)
    vol.write(str(tmp_path / "py_v.h5"))
    assert_same_file(str(tmp_path / "py_v.h5"), str(cli_vol))
    with pytest.raises(ValueError, match="--bin-width-ps"):  # a Capture was read already
        nlos.recon(cap, "lct", bin_width_ps=16)


def test_zaragoza_hdf5(tmp_path):
    nx, nt, nb = 4, 32, 3
    Z = np.zeros((1, nt, nb, nx, nx), dtype=np.float32)
    Z[0, 5, 1, 2, 3] = 2.0  # (colour, t, bounce, sx, sy)
    Z[0, 5, 2, 2, 3] = 1.0
    Z[0, 9, 1, 0, 1] = 0.5
    grid = wall_grid(nx)
    src = str(tmp_path / "zaragoza.hdf5")
    write_zaragoza(src, Z, grid)
    cap = nlos.read_capture(src)
    # tal's conversion: axes (colour, t, bounce, sx, sy) -> (colour, bounce, t, sy, sx), summed over colour and bounce
    ref = np.sum(np.moveaxis(Z, list(range(5)), (0, 2, 1, 4, 3)), axis=(0, 1))
    assert cap.H.shape == ref.shape and np.array_equal(cap.H, ref)
    assert cap.t_start == 0.5 and cap.delta_t == 0.001 and cap.t_accounts_first_and_last_bounces
    assert np.allclose(cap.sensor_grid_xyz, grid)
    assert_same_as_convert(cap, src, tmp_path)
