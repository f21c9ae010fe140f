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
    assert views["front"][0, 1] == 2.0     # row 0 is the largest y
    assert views["front"][ny - 1, 4] == 1.0
    assert views["top"][2, 1] == 2.0 and views["top"][5, 4] == 1.0
    assert views["side"][0, 2] == 2.0 and views["side"][ny - 1, 5] == 1.0
    assert views["depth"][0, 1] == z[2] and views["depth"][ny - 1, 4] == z[5]
    assert np.isnan(views["depth"][1, 1])  # below the threshold: no depth


@pytest.mark.parametrize("method", ["rsd", "rsd-transient"])
def test_views_match_the_png_files(small_capture, tmp_path, method):
    vol = nlos.recon(small_capture, method, frames=8) if method == "rsd-transient" else nlos.recon(small_capture, method)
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
