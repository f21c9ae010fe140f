"""The multibounce comparison's configuration and checks: the renderer's third, fourth and fifth
bounces of a concave corner against an independent quadrature (reproduction/multibounce_quadrature.py).

Scene: a concave 90-degree corner of two one-sided Lambertian panels (albedo 0.9 and 0.6, 0.3 m x
0.3 m, a 3 cm gap at the apex, apex 1 m from the wall) facing the default 2 m x 2 m relay wall
(albedo 0.8); one laser spot off-centre and a 2 x 2 sensor grid. The quadrature's discretisation
error is estimated by halving the elements (FINE against COARSE), the renderer's Monte Carlo error by
the seed-to-seed standard error over K_SEEDS seeds; the tolerances are Z_BIN / Z_TOTAL combined
standard errors. Used by python/tests/test_render_multibounce.py (the test) and
reproduction/multibounce.py (its independent check, through the CLI).
"""
import numpy as np

from reproduction import multibounce_quadrature as mq

K_SEEDS = 16
SAMPLES = 200_000
Z_BIN = 6.0
Z_TOTAL = 5.0
BIN_PS = 64
BINS = 400  # 7.7 m of path from 0: every order-5 path of this scene is shorter (checked below)
LASER = [0.15, 0.05, 0.0]
ALBEDO_A, ALBEDO_B, ALBEDO_W = 0.9, 0.6, 0.8
FINE, COARSE = (24, 24, 16), (12, 12, 8)  # (n per panel side, m per wall side, order-5 sub-bins)


def corner(albedo_b=ALBEDO_B):
    return mq.corner_quads(apex_z=1.0, width=0.3, height=0.3, gap=0.03, albedo_a=ALBEDO_A, albedo_b=albedo_b)


def config():
    return {
        "relay_wall": {"size": [2, 2], "albedo": ALBEDO_W},
        "scan": {"type": "single", "laser_points": [LASER], "sensor_grid": [2, 2], "size": [0.6, 0.6]},
        "time": {"bins": BINS, "bin_width_ps": BIN_PS, "start_ps": 0},
        "render": {"samples_per_point": SAMPLES, "max_bounces": 5, "per_bounce": True,
                   "ground_truth_resolution": 8},
    }


def quadrature(geo, levels=(FINE, COARSE), albedo_b=ALBEDO_B, wall=True):
    """{level: {"moments": [per sensor {order: (E, mean, rms)}], "hist": [per sensor {order: H}]}}."""
    out = {}
    for n, m, sub in levels:
        S = mq.Surfaces(corner(albedo_b), n, wall_size=(2.0, 2.0), wall_albedo=ALBEDO_W, m=m if wall else 0)
        # Order 3 needs no transport matrix: finer panels (16 n) for its histogram, whose bins the
        # elements' own path lengths would otherwise alias.
        S3 = mq.Surfaces(corner(albedo_b), 16 * n, m=0)
        mom, hist = [], []
        for xs in geo["xs"]:
            mom.append(mq.moments(S, geo["xp"], xs))
            h = mq.histograms(S, geo["xp"], xs, geo["t0"], geo["dt"], geo["nt"], orders=(4, 5), sub=sub)
            h[3] = mq.histograms(S3, geo["xp"], xs, geo["t0"], geo["dt"], geo["nt"], orders=(3,))[3]
            hist.append(h)
        out[(n, m, sub)] = {"moments": mom, "hist": hist}
    return out


def render_moments(H, dt, t0):
    """Per seed and sensor: total, mean path and rms spread of the path (bin centres)."""
    t = t0 + (np.arange(H.shape[1]) + 0.5) * dt
    E = H.sum(axis=1)
    mean = (H * t[None, :, None]).sum(axis=1) / E
    var = (H * t[None, :, None] ** 2).sum(axis=1) / E - mean**2
    # Binning adds dt^2 / 12 to a continuous distribution's variance.
    return E, mean, np.sqrt(np.maximum(var - dt**2 / 12, 0))


def seed_se(x):
    return x.mean(axis=0), x.std(axis=0, ddof=1) / np.sqrt(x.shape[0])


def moment_failures(runs, geo, q, orders=(3, 4, 5), data_order=None):
    """Totals, mean path and rms spread of each order and sensor: a list of failure messages."""
    fails = []
    fine, coarse = q[FINE]["moments"], q[COARSE]["moments"]
    for order in orders:
        H = runs[data_order or order]
        stats = render_moments(H, geo["dt"], geo["t0"])
        for j in range(H.shape[2]):
            for what, x, idx, slack in (("total", stats[0], 0, 1e-6), ("mean path", stats[1], 1, 0.0),
                                        ("rms path", stats[2], 2, 0.0)):
                mu, se = seed_se(x[:, j])
                qf, qc = fine[j][order][idx], coarse[j][order][idx]
                # Float32 storage of the bins: 1e-6 relative on a total; the path moments also
                # carry the bin-centre approximation within a bin, O(dt^2 / 12) on the variance
                # (removed above) and nothing first order on the mean.
                tol = Z_TOTAL * np.hypot(se, qf - qc) + slack * abs(qf)
                if not abs(mu - qf) <= tol:
                    fails.append(f"order {order} sensor {j} {what}: render {mu:.6g} +- {se:.2g}, "
                                 f"quadrature {qf:.6g} (n/2: {qc:.6g}), tol {tol:.2g}")
    return fails


def bin_failures(runs, geo, q, orders=(3, 4, 5), data_order=None, shift=0, min_share=0.02):
    """Per-bin comparison where the quadrature or the render holds at least `min_share` of the
    order's peak bin (fainter bins get too few paths per seed for a seed-to-seed SE to mean much;
    their light is in the totals above). Returns (failure messages, bins tested, mean z^2)."""
    fails, tested, z2 = [], 0, []
    fine, coarse = q[FINE]["hist"], q[COARSE]["hist"]
    for order in orders:
        H = np.roll(runs[data_order or order], shift, axis=1)
        for j in range(H.shape[2]):
            mu, se = seed_se(H[:, :, j])
            qf, qc = fine[j][order], coarse[j][order]
            peak = max(qf.max(), mu.max())
            sel = np.nonzero(np.maximum(qf, mu) >= min_share * peak)[0]
            # float32 rounding of a sum of contributions (2^-24 relative), with margin
            z = (mu - qf)[sel] / np.sqrt(se**2 + (qf - qc) ** 2 + (6e-8 * qf) ** 2)[sel]
            tested += len(sel)
            z2 += list(z**2)
            for b, zb in zip(sel, z):
                if abs(zb) > Z_BIN:
                    fails.append(f"order {order} sensor {j} bin {b}: render {mu[b]:.5g} +- {se[b]:.2g}, "
                                 f"quadrature {qf[b]:.5g} (n/2: {qc[b]:.5g}), z = {zb:.1f}")
    return fails, tested, float(np.mean(z2)) if z2 else 0.0
