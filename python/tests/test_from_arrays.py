"""nlos.Capture.from_arrays and nlos.load_arrays: captures the project did not write.

Each format from the shapes of the arrays; ValueError naming the argument; the file write() gives
is byte for byte the file `nlos convert` writes from the same arrays saved as .npz (the same library
code behind both); a reconstruction of the capture in memory equals one of the file it was written
to; load_arrays reads .npz and MATLAB files as numpy and scipy would. The shared real captures
(../shared/data) are used only when present.
"""
import os

import numpy as np
import pytest

import nlos
from conftest import SOURCE_DIR, run_cli
from test_formats import write_mat5

C = 299792458.0  # m/s, core/units.h
SHARED = os.path.join(SOURCE_DIR, "..", "shared", "data")


def line(n, y=0.0):
    """n points on z = 0, not on one line (so that they fit a plane with the others)."""
    i = np.arange(n, dtype=np.float64)
    return np.stack([0.1 * i, y + 0.01 * i * i, np.zeros(n)], axis=1)


def grid(nx, ny, z=0.0):
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    return np.stack([0.1 * i, 0.1 * j, np.full(i.shape, z)], axis=-1).astype(np.float64)


def ramp(*shape):
    return (np.arange(np.prod(shape), dtype=np.float64) + 0.5).reshape(shape)


@pytest.mark.parametrize("case", ["confocal list", "confocal grid", "single laser", "paired", "paired one sensor",
                                  "exhaustive list", "exhaustive grid"])
def test_format_from_shapes(case):
    S, L, H = {
        "confocal list": (line(5), None, ramp(4, 5)),
        "confocal grid": (grid(2, 3), grid(2, 3), ramp(4, 2, 3)),
        "single laser": (grid(2, 3), np.array([0.2, 0.1, 0.0]), ramp(4, 2, 3)),
        "paired": (line(5), line(5, 0.3), ramp(4, 5)),
        "paired one sensor": (np.array([[0.6, 0.5, 0.0]]), line(5), ramp(4, 5)),
        "exhaustive list": (line(5), line(3, 0.5), ramp(4, 3, 5)),
        "exhaustive grid": (grid(3, 3), grid(2, 2, 0.0), ramp(4, 2, 2, 3, 3)),
    }[case]
    cap = nlos.Capture.from_arrays(H, delta_t=0.01, sensor_points=S, laser_points=L)
    want = {"confocal list": "T_Si", "confocal grid": "T_Sx_Sy", "single laser": "T_Sx_Sy", "paired": "T_Si",
            "paired one sensor": "T_Si", "exhaustive list": "T_Li_Si", "exhaustive grid": "T_Lx_Ly_Sx_Sy"}[case]
    assert cap.h_format == want
    assert cap.is_confocal == case.startswith("confocal")
    assert cap.is_exhaustive == case.startswith("exhaustive")
    assert cap.H.dtype == np.float32 and np.array_equal(cap.H, H.astype(np.float32))
    if case == "single laser":
        assert cap.laser_grid_xyz.shape == (1, 3)
    elif case == "paired one sensor":
        # the point repeated, at the float32 precision the file stores
        assert cap.sensor_grid_xyz.shape == (5, 3) and np.all(cap.sensor_grid_xyz == np.float32([0.6, 0.5, 0.0]))
    elif not case.startswith("exhaustive"):
        assert cap.laser_grid_xyz.shape == cap.sensor_grid_xyz.shape
    # no normals given: the plane of the points is z = 0, so every normal is +z exactly
    assert np.all(cap.sensor_grid_normals == [0.0, 0.0, 1.0])
    assert cap.delta_t == 0.01 and cap.t_start == 0.0 and cap.path is None


@pytest.mark.parametrize("dtype", [np.int32, np.uint16, np.int64, np.uint8, np.float16, np.float64, bool])
def test_any_real_dtype_copied_to_float32(dtype):
    H = (np.arange(40) % 7).astype(dtype).reshape(8, 5)
    cap = nlos.Capture.from_arrays(H, delta_t=0.01, sensor_points=line(5))
    assert cap.H.dtype == np.float32
    assert np.array_equal(cap.H, H.astype(np.float32))
    # a copy: the capture does not see later changes to the input
    H[0, 0] = 1
    assert cap.H[0, 0] == 0


def test_time_axis_and_views():
    H = ramp(5, 8)  # (points, time)
    a = nlos.Capture.from_arrays(H, time_axis=1, delta_t=0.01, sensor_points=line(5))
    b = nlos.Capture.from_arrays(H.T, delta_t=0.01, sensor_points=line(5))  # a non-contiguous view
    assert np.array_equal(a.H, H.T.astype(np.float32)) and np.array_equal(a.H, b.H)


def test_nlos_capture_says_where_captures_come_from():
    with pytest.raises(TypeError, match="Capture.from_arrays"):
        nlos.Capture()


def _good():
    return dict(H=ramp(4, 5), delta_t=0.01, sensor_points=line(5))


@pytest.mark.parametrize("change, name", [
    (dict(H=np.zeros(5)), "H"),
    (dict(H=np.zeros((4, 5), dtype=np.complex64)), "H"),
    (dict(H=np.where(ramp(4, 5) > 3, np.nan, 1.0)), "H"),
    (dict(H=np.zeros((0, 5))), "H"),
    (dict(delta_t=0.0), "delta_t"),
    (dict(delta_t=-1.0), "delta_t"),
    (dict(delta_t=float("nan")), "delta_t"),
    (dict(t_start=float("inf")), "t_start"),
    (dict(sensor_points=line(5)[:, :2]), "sensor_points"),
    (dict(sensor_points=line(4)), "sensor_points"),
    (dict(sensor_points="abc"), "sensor_points"),
    (dict(sensor_points=np.zeros((0, 3))), "sensor_points"),
    (dict(laser_points=line(4)), "H"),
    (dict(sensor_normals=np.ones((4, 3))), "sensor_normals"),
    (dict(sensor_normals=np.zeros(3)), "sensor_normals"),
    (dict(sensor_position=[1, 2]), "sensor_position"),
    (dict(scene_info=[1, 2]), "scene_info"),
    (dict(time_axis=2), "time_axis"),
    (dict(first_rows=-1), "first_rows"),
    (dict(first_rows=9), "first_rows"),
    (dict(grid=(2, 2)), "grid"),
    (dict(grid=(2, "x")), "grid"),
    (dict(serpentine=True), "serpentine"),
    (dict(shift_bins=np.ones(3)), "shift_bins"),
    (dict(shift_bins=[np.ones(5), np.ones(3)]), "shift_bins[1]"),
    (dict(downsample_t=0), "downsample_t"),
    (dict(downsample_t=5), "downsample_t"),
    (dict(skip_bins=4), "skip_bins"),
    (dict(point_scale=[1, 2]), "point_scale"),
    (dict(point_columns="x,x,y"), "point_columns"),
    (dict(point_columns=[1, 2, 3]), "point_columns"),
    (dict(orient_grid=True), "orient_grid"),
])
def test_value_error_names_the_argument(change, name):
    kw = _good()
    kw.update(change)
    with pytest.raises(ValueError) as e:
        nlos.Capture.from_arrays(**kw)
    assert str(e.value).startswith(name + ": "), str(e.value)


def _tal_bytes(path):
    with open(path, "rb") as f:
        return f.read()


@pytest.mark.parametrize("compressed", [False, True])
def test_write_equals_convert_of_npz(tmp_path, compressed):
    """Arrays under from_arrays' own names: `nlos convert cap.npz` needs no flags."""
    rng = np.random.default_rng(5)
    arrays = dict(H=rng.integers(0, 50, (64, 6, 7)).astype(np.int32), sensor_points=grid(6, 7),
                  laser_points=grid(6, 7) + [0.05, 0.0, 0.0], sensor_position=np.array([0.0, -1.0, 0.5]),
                  delta_t=np.float64(32e-12 * C), t_start=np.float64(0.25))
    npz = tmp_path / "cap.npz"
    (np.savez_compressed if compressed else np.savez)(npz, **arrays)
    run_cli("convert", npz, "-o", tmp_path / "cli.h5")
    cap = nlos.Capture.from_arrays(**arrays, scene_info={"converted_from": str(npz)})
    assert cap.h_format == "T_Sx_Sy" and not cap.is_confocal
    cap.write(tmp_path / "py.h5")
    assert _tal_bytes(tmp_path / "py.h5") == _tal_bytes(tmp_path / "cli.h5")
    # and reading the file back gives the arrays
    back = nlos.read_capture(tmp_path / "py.h5")
    assert np.array_equal(back.H, arrays["H"].astype(np.float32))
    assert np.array_equal(back.laser_grid_xyz, arrays["laser_points"].astype(np.float32))


def test_write_equals_convert_with_preprocessing(tmp_path):
    """Every preprocessing option as a keyword and as the CLI's flag, arrays in three files."""
    rng = np.random.default_rng(6)
    nx, ny, nt = 4, 5, 80
    counts = rng.integers(0, 9, (nx * ny + 3, nt)).astype(np.uint16)  # (rows, time), 3 extra rows
    # the laser points as indices (depth, horizontal, vertical), listed in the scan's serpentine order
    rows = np.repeat(np.arange(nx), ny)
    cols = np.array([j if i % 2 == 0 else ny - 1 - j for i in range(nx) for j in range(ny)])
    idx = np.stack([np.zeros(nx * ny), rows, cols], 1).astype(np.uint8)
    peaks_a = rng.integers(0, 6, (nx, ny))
    peaks_b = rng.integers(0, 6, (nx, ny))
    np.savez(tmp_path / "data.npz", counts=counts, idx=idx)
    np.savez(tmp_path / "a.npz", peaks=peaks_a)
    np.savez_compressed(tmp_path / "b.npz", peaks=peaks_b)
    sensor = np.array([0.3, 0.2, 0.0])
    np.savez(tmp_path / "s.npz", sensor=sensor)
    data = str(tmp_path / "data.npz")
    run_cli("convert", data, "--H", "counts", "--time-axis", "1", "--first-rows", nx * ny, "--grid", f"{nx}x{ny}",
            "--serpentine", "--laser-points", "idx", "--sensor-points", f"{tmp_path / 's.npz'}:sensor",
            "--point-columns", "z,x,y", "--point-scale", "16ps,0.01,0.02", "--shift-bins", f"{tmp_path / 'a.npz'}:peaks",
            "--shift-bins", str(tmp_path / "b.npz"), "--downsample-t", "2", "--max-bins", "30", "--skip-bins", "3",
            "--bin-width-ps", "16", "--t-start", "0.1", "--bin-centred", "--orient-grid", "-o", tmp_path / "cli.h5")
    cap = nlos.Capture.from_arrays(counts, time_axis=1, first_rows=nx * ny, grid=(nx, ny), serpentine=True,
                                   laser_points=idx, sensor_points=sensor, point_columns="z,x,y",
                                   point_scale=[16e-12 * C, 0.01, 0.02], shift_bins=[peaks_a, peaks_b],
                                   downsample_t=2, max_bins=30, skip_bins=3, delta_t=16e-12 * C, t_start=0.1,
                                   bin_centred=True, orient_grid=True, scene_info={"converted_from": data})
    cap.write(tmp_path / "py.h5")
    assert _tal_bytes(tmp_path / "py.h5") == _tal_bytes(tmp_path / "cli.h5")
    assert cap.H.shape == (30, nx, ny) and cap.h_format == "T_Sx_Sy"
    assert cap.t_start == 0.1 - 8e-12 * C and cap.delta_t == pytest.approx(32e-12 * C, rel=1e-15)
    # The same computed here: unfold the serpentine, roll, sum pairs, cut, zero.
    g = counts[:nx * ny].astype(np.float64).reshape(nx, ny, nt)
    g[1::2] = g[1::2, ::-1]
    shift = np.floor((peaks_a + peaks_b) / 2 + 0.5).astype(int)  # half away from zero (all >= 0)
    want = np.zeros((nx, ny, 30))
    for i in range(nx):
        for j in range(ny):
            h = np.zeros(nt)
            h[:nt - shift[i, j]] = g[i, j, shift[i, j]:]
            want[i, j] = h.reshape(-1, 2).sum(1)[:30]
    want[:, :, :3] = 0
    # points: x = column 1 * 0.01 (along the first grid axis), y = column 2 * 0.02 (the second), in grid
    # order once the serpentine is unfolded: already along +x, +y, so orient_grid left them
    assert np.array_equal(cap.H, want.transpose(2, 0, 1).astype(np.float32))
    assert np.allclose(cap.laser_grid_xyz[..., 0], 0.01 * np.arange(nx)[:, None])
    assert np.allclose(cap.laser_grid_xyz[..., 1], 0.02 * np.arange(ny)[None, :])


def test_recon_of_arrays_equals_recon_of_the_file(small_capture_file, tmp_path):
    src = nlos.read_capture(small_capture_file)
    # Paired (non-confocal) versions too: the laser points one wall sample along x, and on the tilted
    # plane z = 0.2 x (then the fitted normals are tilted, not +z: the file holds their float32 rounding).
    tilt = np.zeros_like(src.laser_grid_xyz)
    tilt[..., 2] = 0.2 * src.laser_grid_xyz[..., 0]
    for laser in (src.laser_grid_xyz, src.laser_grid_xyz + [1.0 / 16, 0, 0], src.laser_grid_xyz + tilt):
        cap = nlos.Capture.from_arrays(src.H, delta_t=src.delta_t, t_start=src.t_start,
                                       sensor_points=src.sensor_grid_xyz, laser_points=laser)
        path = tmp_path / "arrays.h5"
        cap.write(path)
        for method in ("bp", "fbp") if cap.is_confocal else ("fbp",):
            a = nlos.recon(cap, method, nz=32)
            b = nlos.recon(str(path), method, nz=32)
            assert np.array_equal(a.data, b.data), method
            assert a.data.max() > 0
        if laser[0, 0, 2] != 0:  # the tilted laser plane
            assert abs(cap.sensor_grid_normals[0, 0, 0]) > 1e-2


def test_load_arrays_npz(tmp_path):
    arrays = {"f4": np.arange(6, dtype=np.float32).reshape(2, 3) / 4, "i8": np.array([-1, 2 ** 40, 3]),
              "b": np.array([True, False]), "u2": np.uint16(65535), "big": np.array([1.5, -2.0], dtype=">f8"),
              "fortran": np.asfortranarray(np.arange(12, dtype=np.int16).reshape(3, 4)), "empty": np.zeros((0, 3))}
    for save in (np.savez, np.savez_compressed):
        p = tmp_path / "a.npz"
        save(p, **arrays)
        got = nlos.load_arrays(p)
        assert sorted(got) == sorted(arrays)
        for k, v in arrays.items():
            v = np.asarray(v)
            assert got[k].shape == v.shape, k
            assert got[k].dtype.kind == v.dtype.kind and got[k].dtype.itemsize == v.dtype.itemsize, k
            assert got[k].dtype.isnative
            assert np.array_equal(got[k], v), k


def test_load_arrays_mat(tmp_path):
    arrays = {"rect": np.arange(12.0).reshape(3, 4), "cube": np.arange(24.0).reshape(2, 3, 4), "s": 0.5}
    p = write_mat5(tmp_path / "a.mat", arrays)
    got = nlos.load_arrays(p)
    assert np.array_equal(got["rect"], arrays["rect"]) and got["rect"].dtype == np.float64
    assert np.array_equal(got["cube"], arrays["cube"])  # C order, MATLAB's dimensions
    assert got["s"].shape == (1, 1) and got["s"][0, 0] == 0.5  # MATLAB has no 0-d arrays


def test_load_arrays_errors(tmp_path):
    with pytest.raises(FileNotFoundError):
        nlos.load_arrays(tmp_path / "missing.npz")
    p = tmp_path / "a.npz"
    np.savez(p, x=np.arange(100.0))
    b = p.read_bytes()
    (tmp_path / "cut.npz").write_bytes(b[:len(b) // 2])
    with pytest.raises(ValueError, match="cut.npz"):
        nlos.load_arrays(tmp_path / "cut.npz")
    h5 = tmp_path / "c.h5"
    nlos.Capture.from_arrays(ramp(4, 5), delta_t=0.01, sensor_points=line(5)).write(h5)
    with pytest.raises(ValueError, match="an HDF5 file, not a file of named arrays"):
        nlos.load_arrays(h5)


TUAN = os.path.join(SHARED, "irregular", "tuan")


@pytest.mark.skipif(not os.path.isdir(TUAN), reason="the shared real captures (../shared/data) are not here")
def test_shared_galvo_capture_cli_equals_python(tmp_path):
    """docs/captures.md's command for the galvo capture, and the same through Python."""
    t = lambda f: os.path.join(TUAN, f)
    out = tmp_path / "tuan.h5"
    run_cli("convert", t("data_tuan.mat"), "--H", "counts", "--time-axis", "1", "--first-rows", "4096", "--grid",
            "64x64", "--serpentine", "--sensor-points", t("detectpoints.mat") + ":detectpoints", "--laser-points",
            t("laserpoints.mat") + ":laserpoints", "--shift-bins", t("peak1.mat") + ":peak1", "--shift-bins",
            t("peak2.mat") + ":peak2", "--max-bins", "512", "--skip-bins", "40", "--bin-width-ps", "32",
            "--bin-centred", "--orient-grid", "-o", out)
    a = {}
    for f in ("data_tuan.mat", "peak1.mat", "peak2.mat", "laserpoints.mat", "detectpoints.mat"):
        a.update(nlos.load_arrays(t(f)))
    cap = nlos.Capture.from_arrays(a["counts"], time_axis=1, first_rows=4096, grid=(64, 64), serpentine=True,
                                   sensor_points=a["detectpoints"], laser_points=a["laserpoints"],
                                   shift_bins=[a["peak1"], a["peak2"]], max_bins=512, skip_bins=40,
                                   delta_t=32e-12 * C, bin_centred=True, orient_grid=True,
                                   scene_info={"converted_from": t("data_tuan.mat")})
    cap.write(tmp_path / "py.h5")
    assert _tal_bytes(tmp_path / "py.h5") == _tal_bytes(out)
    assert cap.H.shape == (512, 64, 64) and not cap.is_confocal
    # the grid now runs along +x, then +y
    xyz = cap.sensor_grid_xyz
    assert xyz[-1, 0, 0] > xyz[0, 0, 0] and xyz[0, -1, 1] > xyz[0, 0, 1]
