"""The transient camera's movie lights a surface at its round trip (the thesis's Fig. 2.5).

For confocal data rsd-transient's time axis is the round-trip path of a planar virtual pulse
(`info.t_axis`), so |P| at the voxels of a surface at depth z peaks at t = 2z. Tolerance: one bin.
The rendered bin holds the paths arriving anywhere in it, so the arrival is known to half a bin,
and the frame's peak, read on the bins' centres with a parabola through the top three frames, to
about half a bin more; a time axis off by a bin or more (a wrong reference time, the bin's start
for its centre plus an offset, a frame index mapped to the wrong bin) fails.
"""
import numpy as np
import pytest

import nlos
from reproduction.common import course_peak  # the movie's peak reader, tested here

# Two patches facing the wall at two depths, 16 x 16 scan of the 1 m wall, 32 ps bins.
DEPTHS = (0.6, 0.9)


def peak_errors(vol, depth_map, n):
    """(t_peak - 2 z) / delta_t for every scan pixel wholly inside the ground truth's hit mask."""
    P = np.asarray(vol.data)
    t = np.asarray(vol.t, dtype=np.float64)
    z = np.asarray(vol.z, dtype=np.float64)
    dt = t[1] - t[0]
    f = depth_map.shape[0] // n
    blocks = depth_map.reshape(n, f, n, f).transpose(0, 2, 1, 3).reshape(n, n, f * f)
    errs = []
    for i in range(n):
        for j in range(n):
            b = blocks[i, j]
            if np.any(b < 0):
                continue
            z0 = float(b.mean())
            tp, _ = course_peak(P, t, z, i, j, z0)
            errs.append((tp - 2 * z0) / dt)
    return np.array(errs)


@pytest.fixture(scope="module")
def movies():
    n = 16
    out = []
    for z in DEPTHS:
        scene = nlos.scene("patch", width=0.3, height=0.3, center=(0, 0, z))
        cfg = {
            "relay_wall": {"size": [1, 1]},
            "scan": {"type": "confocal", "sensor_grid": [n, n]},
            "time": {"bin_width_ps": 32},
            "render": {"samples_per_point": 256, "max_bounces": 3, "seed": 1, "ground_truth_resolution": 64},
        }
        cap = nlos.render(cfg, scene=scene)
        vol = nlos.recon(cap, "rsd-transient", frames=0)
        out.append((z, cap, vol, n))
    return out


def test_one_frame_per_bin_on_bin_centres(movies):
    for _, cap, vol, _ in movies:
        t = np.asarray(vol.t, dtype=np.float64)
        assert vol.data.shape[0] == cap.nt
        assert np.allclose(t, np.asarray(cap.t, dtype=np.float64) + 0.5 * cap.delta_t, atol=1e-6)


def test_surface_lights_up_at_its_round_trip(movies):
    for z, cap, vol, n in movies:
        errs = peak_errors(vol, np.asarray(cap.ground_truth["depth"]), n)
        assert len(errs) >= 9, f"patch at {z} m: too few covered pixels"
        assert abs(np.median(errs)) <= 1.0, f"patch at {z} m: median peak {np.median(errs):+.2f} bins from 2z"
        assert np.mean(np.abs(errs) <= 1.0) >= 0.75, f"patch at {z} m: peaks off 2z by more than a bin: {errs}"


def test_nearer_patch_lights_first(movies):
    peaks = []
    for z, cap, vol, n in movies:
        P = np.asarray(vol.data)
        course = P[:, n // 2, n // 2, :].max(axis=1)  # the central column, any depth
        peaks.append(float(np.asarray(vol.t)[int(np.argmax(course))]))
    assert peaks[0] < peaks[1]
    # ... by their round-trip difference, to a bin.
    dt = movies[0][1].delta_t
    assert abs((peaks[1] - peaks[0]) - 2 * (DEPTHS[1] - DEPTHS[0])) <= 1.5 * dt
