"""Zaragoza-format captures (the HDF5 layout of the Zaragoza NLOS dataset) written with h5py, for
the tests that read them: tests/tal_compat.py and python/tests/test_formats.py."""
import h5py
import numpy as np


def wall_grid(nx):
    """An nx x nx grid over [-1, 1]^2 on the plane z = 0: (x index, y index, xyz)."""
    return np.stack(np.meshgrid(np.linspace(-1, 1, nx), np.linspace(-1, 1, nx), indexing="ij") +
                    [np.zeros((nx, nx))], axis=-1)


def write_zaragoza(path, Z, grid):
    """A confocal file: data Z (colour, t, bounce, sx, sy); camera and laser grids `grid` (Y, X, 3)
    stored (3, Y, X) as MATLAB-written files hold them, normals +z; camera and laser at (0, 0, 1);
    deltaT 1 mm and t0 0.5 m of path; a hidden volume of side 0.5 m at z = 0.5."""
    nx = grid.shape[0]
    with h5py.File(path, "w") as f:
        f["data"] = Z
        f["cameraGridPositions"] = grid.T.astype(np.float32)
        f["cameraGridNormals"] = np.tile(np.array([0, 0, 1.0]), (nx, nx, 1)).T
        f["laserGridPositions"] = grid.T.astype(np.float32)
        f["laserGridNormals"] = np.tile(np.array([0, 0, 1.0]), (nx, nx, 1)).T
        f["cameraPosition"] = np.array([[0.0], [0.0], [1.0]])
        f["laserPosition"] = np.array([[0.0], [0.0], [1.0]])
        f["deltaT"] = 0.001
        f["t0"] = 0.5
        f["isConfocal"] = 1
        f["hiddenVolumePosition"] = np.array([0, 0, 0.5])
        f["hiddenVolumeRotation"] = np.array([0, 0, 0.0])
        f["hiddenVolumeSize"] = 0.5
