"""A synthetic point target's rsd reconstruction: it peaks at the point, and its lateral width is
the aperture's diffraction limit (the thesis's Eq. 4.16, Fig. 4.3).

Capture: an ideal point scatterer written from the measurement equation (reproduction/point_capture.py),
confocal (H = delta(t - 2r) / r^4) and with one laser at the wall's centre. Prediction for the lateral
FWHM of |P|^2 through the peak, derived without the reconstruction code:
  - d0 = lambda / (2 sin theta) (one laser) or lambda / (4 sin theta) (confocal: Eq. 2.20's doubled
    distances double the wave number), sin theta = W / sqrt(W^2 + z^2), W the aperture half-width;
  - a uniform aperture, paraxially, gives a sinc: FWHM(|U|^2) = 0.886 d0 (the lower bound);
  - the capture's 1/r^4 (or 1/r^2 on the sensor leg) falloff tapers the aperture's edge and widens
    the PSF: Eq. 4.16 with those amplitudes, summed directly over the wall at the central
    wavelength, gives the upper bound;
  - the gated camera sums a band of relative sigma s = 6 / (2 pi cycles) = 0.24 (recon/rsd/phasor.cpp:
    sigma = cycles lambda / 6 of path) around lambda: the PSF width, ~1/Omega, changes at second
    order, by up to s^2 ~ 6 %, each way;
  - the profile is interpolated band-limited from the lattice (|P|^2's band lies below its Nyquist
    frequency at lambda = 8 spacings), exact to well under 1 %.
Tolerance: 0.886 d0 (1 - s^2) <= FWHM <= taper FWHM (1 + s^2). Reconstructed at twice the wavelength
the FWHM doubles, far outside it: the test checks that too.
"""
import numpy as np
import pytest

import nlos
from reproduction import point_capture as pc

N, DX = 81, 0.01
W = N * DX / 2  # the lattice's cells reach half a spacing past its end points
LAM, CYCLES = 0.08, 4.0
Z = 0.6
S2 = (6 / (2 * np.pi * CYCLES)) ** 2
LASER = (0.0, 0.0, 0.0)


def upsample(xs, p, up=16):
    n = len(p)
    F = np.fft.fft(p)
    G = np.zeros(n * up, complex)
    h = n // 2
    G[:h] = F[:h]
    G[n * up - (n - h):] = F[h:]
    if n % 2 == 0:
        G[h] = F[h] / 2
        G[n * up - h] = F[h] / 2
    return xs[0] + (xs[1] - xs[0]) * np.arange(n * up) / up, np.real(np.fft.ifft(G)) * up


def fwhm(xs, p):
    i = int(np.argmax(p))
    h = 0.5 * p[i]
    lo, hi = i, i
    while lo > 0 and p[lo] >= h:
        lo -= 1
    while hi < len(p) - 1 and p[hi] >= h:
        hi += 1
    assert p[lo] < h and p[hi] < h, "the profile does not fall to half its maximum inside the window"
    xl = xs[lo] + (h - p[lo]) / (p[lo + 1] - p[lo]) * (xs[lo + 1] - xs[lo])
    xr = xs[hi - 1] + (h - p[hi - 1]) / (p[hi] - p[hi - 1]) * (xs[hi] - xs[hi - 1])
    return xr - xl


def tapered_fwhm(confocal, xs):
    """FWHM of |U|^2, U(x) = sum over the wall of a(w) exp(i k (r_p - r_x)) / r_x at the central
    wavelength, a the capture's amplitudes: Eq. 4.16 with the falloff taper instead of T = 1."""
    _, grid = pc.wall_lattice(N, DX)
    g = grid.reshape(-1, 3)
    p = np.array([0.0, 0.0, Z])
    rp = np.linalg.norm(g - p, axis=1)
    k = 2 * np.pi / LAM * (2 if confocal else 1)
    a = 1 / rp**4 if confocal else 1 / rp**2
    prof = [abs(np.sum(a * np.exp(1j * k * (rp - np.linalg.norm(g - [x, 0, Z], axis=1))) /
                       np.linalg.norm(g - [x, 0, Z], axis=1))) ** 2 for x in xs]
    return fwhm(np.asarray(xs), np.asarray(prof))


def measure(path, wavelength, half):
    v = nlos.recon(path, "rsd", wavelength=wavelength, cycles=CYCLES, background="none", x_min=-half, x_max=half,
                   y_min=-half, y_max=half, z_min=Z - 0.1, z_max=Z + 0.1, voxel_z=0.005)
    d = v.data.astype(np.float64)
    ix, iy, iz = np.unravel_index(np.argmax(d), d.shape)
    xf, q = upsample(np.asarray(v.x), d[:, iy, iz] ** 2)
    return (v.x[ix], v.y[iy], v.z[iz]), fwhm(xf, q), (v.x[1] - v.x[0], v.z[1] - v.z[0])


@pytest.mark.parametrize("scan", ["confocal", "laser"])
def test_point_psf_width(tmp_path, scan):
    confocal = scan == "confocal"
    path = str(tmp_path / f"point_{scan}.h5")
    pc.point_capture(path, (0.0, 0.0, Z), N, DX, 0.005, 0.01, laser=None if confocal else LASER)
    sin_t = W / np.hypot(W, Z)
    d0 = LAM / (2 * sin_t) / (2 if confocal else 1)
    half = round(4 * d0 / DX) * DX
    lo = 0.8859 * d0 * (1 - S2)
    hi = tapered_fwhm(confocal, np.linspace(-half, half, 161)) * (1 + S2)

    peak, width, (vx, vz) = measure(path, LAM, half)
    assert abs(peak[0]) <= vx * 1.001 and abs(peak[1]) <= vx * 1.001, f"lateral peak {peak} off the point"
    assert abs(peak[2] - Z) <= vz * 1.001, f"depth of the peak {peak[2]} not within a voxel of {Z}"
    assert lo <= width <= hi, f"{scan}: FWHM {width:.4f} m outside [{lo:.4f}, {hi:.4f}] (d0 = {d0:.4f} m)"

    # Reconstructed at twice the wavelength, the PSF doubles: outside the tolerance for LAM.
    _, wide, _ = measure(path, 2 * LAM, 2 * half)
    assert not (lo <= wide <= hi), f"{scan}: FWHM at 2 lambda ({wide:.4f} m) inside [{lo:.4f}, {hi:.4f}]"
    assert wide > 1.6 * width
