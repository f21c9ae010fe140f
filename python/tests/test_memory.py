"""Capture.H and Volume.data are views of the C++ objects' buffers: no copy, and writes go through."""
import gc

import numpy as np

import nlos


def _address(a):
    return a.__array_interface__["data"][0]


def test_capture_H_is_the_cpp_buffer(small_capture_file, tmp_path):
    cap = nlos.read_capture(small_capture_file)
    H = cap.H
    assert H.dtype == np.float32 and H.flags.c_contiguous
    assert H.shape == cap.shape and H.shape[0] == cap.nt
    assert _address(H) == cap._h_address()
    assert np.shares_memory(H, cap.H)  # every access is a view of the same buffer
    # A write through numpy is what C++ sees: it is what Capture.write stores.
    H[5, 3, 4] = 123.5
    out = tmp_path / "edited.h5"
    cap.write(str(out))
    assert nlos.read_capture(str(out)).H[5, 3, 4] == np.float32(123.5)


def test_H_keeps_the_capture_alive(small_capture_file):
    H = nlos.read_capture(small_capture_file).H
    gc.collect()
    ref = nlos.read_capture(small_capture_file).H
    assert np.array_equal(H, ref)  # the view's owner is the capture, not freed under it


def test_recon_sees_writes_to_H(small_capture):
    cap = small_capture.copy()
    assert _address(cap.H) != _address(small_capture.H)  # copy() is a deep copy
    cap.H[...] = 0
    vol = nlos.recon(cap, "bp")
    assert not vol.data.any()
    assert small_capture.H.any()


def test_volume_data_is_the_cpp_buffer(small_capture, tmp_path):
    vol = nlos.recon(small_capture, "rsd")
    d = vol.data
    assert d.dtype == np.float32 and d.flags.c_contiguous
    assert d.shape == (len(vol.x), len(vol.y), len(vol.z))
    assert _address(d) == vol._data_address()
    assert np.shares_memory(d, vol.data)
    d[0, 0, 0] = -7.0
    out = tmp_path / "v.h5"
    vol.write(str(out))
    assert nlos.read_volume(str(out)).data[0, 0, 0] == np.float32(-7.0)


def test_transient_volume_has_time_axis(small_capture):
    vol = nlos.recon(small_capture, "rsd-transient", frames=5)
    assert vol.t is not None and len(vol.t) == 5
    assert vol.data.shape == (5, len(vol.x), len(vol.y), len(vol.z))
    assert _address(vol.data) == vol._data_address()


def test_grids_are_read_only_views(small_capture):
    g = small_capture.sensor_grid_xyz
    assert g.shape == (16, 16, 3) and not g.flags.writeable
    assert np.shares_memory(g, small_capture.sensor_grid_xyz)
    # the grid's points span the 1 m wall at cell centres
    assert np.isclose(g[..., 0].min(), -0.5 + 1 / 32) and np.isclose(g[..., 0].max(), 0.5 - 1 / 32)
    assert np.allclose(small_capture.sensor_grid_normals, [0, 0, 1])
    t = small_capture.t
    assert np.allclose(np.diff(t), small_capture.delta_t) and t[0] == small_capture.t_start
