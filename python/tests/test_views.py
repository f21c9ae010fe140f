"""Volume.views() are the images `nlos recon --png` writes, as arrays."""
import h5py
import matplotlib.image
import numpy as np
import pytest

import nlos


def _volume_file(path, data, x, y, z):
    with h5py.File(path, "w") as f:
        f["volume"] = data.astype(np.float32)
        f["x"], f["y"], f["z"] = x, y, z
    return str(path)


def test_views_orientation(tmp_path):
    nx, ny, nz = 5, 4, 6
    data = np.zeros((nx, ny, nz), np.float32)
    data[1, 3, 2] = 2.0   # one bright voxel: x index 1, y index 3 (the largest y), z index 2
    data[4, 0, 5] = -1.0  # views show magnitudes
    x, y, z = np.linspace(-1, 1, nx), np.linspace(-1, 1, ny), np.linspace(0.5, 1.5, nz)
    v = nlos.read_volume(_volume_file(tmp_path / "v.h5", data, x, y, z))
    views = v.views()
    assert views["front"].shape == (ny, nx) and views["top"].shape == (nz, nx) and views["side"].shape == (ny, nz)
    # Seen from the wall: row 0 is the largest y, column 0 the largest x (x index nx - 1).
    assert views["front"][0, nx - 1 - 1] == 2.0
    assert views["front"][ny - 1, nx - 1 - 4] == 1.0
    # Seen from above with the wall along the bottom: row 0 the farthest depth, columns as the front's.
    assert views["top"][nz - 1 - 2, nx - 1 - 1] == 2.0 and views["top"][nz - 1 - 5, nx - 1 - 4] == 1.0
    assert views["side"][0, 2] == 2.0 and views["side"][ny - 1, 5] == 1.0
    assert views["depth"][0, nx - 1 - 1] == z[2] and views["depth"][ny - 1, nx - 1 - 4] == z[5]
    assert np.isnan(views["depth"][1, 1])  # below the threshold: no depth


@pytest.mark.parametrize("method", ["rsd", "rsd-transient", "rsd-perspective"])
def test_views_match_the_png_files(small_capture, tmp_path, method):
    kw = {"rsd-transient": dict(frames=8), "rsd-perspective": dict(perspective_alpha=0.5)}.get(method, {})
    vol = nlos.recon(small_capture, method, **kw)
    prefix = str(tmp_path / "v")
    written = vol.write_views(prefix)
    assert prefix + "_front.png" in written
    views = vol.views()
    for name in ("front", "top", "side"):
        png = matplotlib.image.imread(f"{prefix}_{name}.png")
        png = png if png.ndim == 2 else png[..., 0]
        ref = views[name] / views[name].max()
        # The PNG (8-bit grey, read as floats in [0, 1]) holds view / max rounded to 1/255:
        # equal within half a level (plus float32 rounding).
        assert png.shape == ref.shape
        assert np.abs(png - ref).max() <= 0.5 / 255 + 1e-6, name
    png = matplotlib.image.imread(f"{prefix}_depth.png")
    png = png if png.ndim == 2 else png[..., 0]
    z = vol.z
    d = views["depth"]
    ref = np.where(np.isnan(d), 0.0, 0.1 + 0.9 * (z[-1] - d) / (z[-1] - z[0]))
    assert np.abs(png - ref).max() <= 0.5 / 255 + 1e-6


def test_perspective_views_are_on_the_wall_frame(small_capture):
    """A perspective volume's planes have their own lateral axes (info['perspective']['scale']): its
    views show wall_frame(), every plane at its true positions on the x, y spacing."""
    vol = nlos.recon(small_capture, "rsd-perspective", perspective_alpha=0.5)
    scale = np.asarray(vol.info["perspective"]["scale"])
    w = vol.wall_frame()
    assert "perspective" not in w.info and w.info["wall_frame"]["scale"] == list(scale)
    nx, ny, nz = vol.shape
    x, wx = np.asarray(vol.x), np.asarray(w.x)
    dx = x[1] - x[0]
    assert w.shape[2] == nz and w.shape[0] > nx
    assert np.allclose(np.diff(wx), dx)                                        # the x spacing
    assert np.isclose(wx[0], x[nx // 2] - np.floor((nx // 2) * scale.max() + 1e-9) * dx)  # the widest plane
    # The nearest plane (scale 1) is copied where the axes coincide.
    i0 = int(np.argmin(np.abs(wx - x[0])))
    j0 = int(np.argmin(np.abs(np.asarray(w.y) - vol.y[0])))
    assert np.array_equal(w.data[i0:i0 + nx, j0:j0 + ny, 0], vol.data[:, :, 0])
    views = vol.views()
    assert views["front"].shape == (w.shape[1], w.shape[0])
    for name, a in w.views().items():
        assert np.array_equal(a, views[name], equal_nan=True), name
