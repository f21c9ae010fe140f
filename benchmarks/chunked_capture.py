#!/usr/bin/python3
"""A big capture as streaming writers store it: 512 x 512 confocal points x 2048 bins (2 GiB of
float32) of three point targets, written in chunks of 64 x 64 x 64 with shuffle + gzip level 1
(h5py), slab by slab so the writer never holds the whole array. For the reading benchmark of
benchmarks/README.md ("A chunked 512 x 512 x 2048 capture"):

    /usr/bin/python3 benchmarks/chunked_capture.py out/chunked512.h5
    /usr/bin/time -v build/nlos recon out/chunked512.h5 --method rsd -o out/chunked512_rsd.h5

Wall 2 m x 2 m on z = 0, 32 ps bins (0.96 cm of path), the targets at 0.45, 0.6 and 0.75 of the
window's depth (as bench_recon's), each a Gaussian of 2 bins FWHM scaled by 1/r^4.
"""
import sys
import time

import h5py
import numpy as np

path = sys.argv[1] if len(sys.argv) == 2 else sys.exit(__doc__)
N, T, dt, wall = 512, 2048, 0.0096, 2.0
depth = 0.5 * dt * T
s = wall / 2
targets = [(0.1 * s, -0.2 * s, 0.45 * depth), (-0.3 * s, 0.25 * s, 0.6 * depth), (0.0, 0.0, 0.75 * depth)]
x = -s + wall * (np.arange(N) + 0.5) / N
t0 = time.time()
with h5py.File(path, "w") as f:
    H = f.create_dataset("H", shape=(T, N, N), dtype="f4", chunks=(64, 64, 64), shuffle=True, compression="gzip",
                         compression_opts=1)
    sigma = 2.0 / 2.3548  # bins
    k = np.arange(T, dtype=np.float64)
    for i0 in range(0, N, 64):  # one slab of 64 x-rows at a time: 512 MiB of float64 at most
        X, Y = np.meshgrid(x[i0:i0 + 64], x, indexing="ij")
        slab = np.zeros((T, 64, N), np.float32)
        for (px, py, pz) in targets:
            r = np.sqrt((X - px) ** 2 + (Y - py) ** 2 + pz ** 2)
            u = 2 * r / dt - 0.5  # bin centre coordinate of the round trip
            lo = np.floor(u - 5 * sigma).astype(int)
            for j in range(int(np.ceil(10 * sigma)) + 1):
                kk = lo + j
                ok = (kk >= 0) & (kk < T)
                w = np.exp(-0.5 * ((kk - u) / sigma) ** 2) / r ** 4
                ii, jj = np.nonzero(ok)
                np.add.at(slab, (kk[ok], ii, jj), w[ok].astype(np.float32))
        H[:, i0:i0 + 64, :] = slab
    grid = np.stack(np.meshgrid(x, x, indexing="ij") + [np.zeros((N, N))], axis=-1).astype(np.float32)
    normals = np.zeros_like(grid)
    normals[..., 2] = 1
    for p in ("sensor", "laser"):
        f[p + "_grid_xyz"] = grid
        f[p + "_grid_normals"] = normals
        f[p + "_grid_format"] = np.int32(2)
        f[p + "_xyz"] = np.zeros(3, np.float32)
    f["H_format"] = np.int32(1)
    f["delta_t"] = dt
    f["t_start"] = 0.0
print(f"wrote {path} in {time.time() - t0:.0f} s")
