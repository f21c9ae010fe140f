"""The renderer's third, fourth and fifth bounces against an independent computation.

Scene: a concave 90-degree corner of two one-sided Lambertian panels (albedo 0.9 and 0.6, 0.3 m x
0.3 m, a 3 cm gap at the apex, apex 1 m from the wall) facing the default 2 m x 2 m relay wall
(albedo 0.8); one laser spot off-centre and a 2 x 2 sensor grid (a single-laser scan, so laser and
sensor spots differ). Order 4 is wall, A, B, wall (or B, A); order 5 is wall, A, B, A, wall and
every path through the relay wall in the middle (wall, A, wall, B, wall, ...): the relay wall is
part of the light transport.

The reference is python/tests/multibounce_quadrature.py: midpoint quadrature of the measurement
equation (docs/design.md) over n x n elements per panel and m x m on the wall, numpy only. Its
discretisation error is estimated by halving the elements (n = 24 -> 12, m = 24 -> 12; order 5's
time histogram also halves its sub-bin count 16 -> 8), the renderer's Monte Carlo error by the
seed-to-seed standard error over K = 16 seeds. The tolerance is Z combined standard errors
(Z = 6 for the ~520 per-bin comparisons: P(|t_15| > 6) = 2.4e-5 each, so a false alarm somewhere has
probability ~1 %; Z = 5 for the 36 totals and moments, P(|t_15| > 5) = 1.6e-4 each, 0.6 % in all;
less in fact, the quadrature's error estimate being conservative) plus float32 rounding of the
stored bins. The seeds are fixed, so the test is deterministic.

The last test checks that the comparison has the power to fail: a 5 % albedo error on one panel,
order 4's data taken for order 5's, order 5 without the paths through the wall, and order 4 one bin
late are each rejected. Run time about 20 s on the 2-core VM.
"""
import numpy as np
import pytest

import multibounce_quadrature as mq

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


def render_runs():
    """{order: array (K, nt, sensors)} over K seeds, and the capture geometry."""
    import nlos  # here, so that scripts/repro_multibounce.py can use this file's helpers with the CLI alone
    scene = mq.quads_gltf(corner())
    runs = {3: [], 4: [], 5: []}
    for k in range(K_SEEDS):
        cap = nlos.render(config(), scene=scene, seed=100 + k)
        assert sorted(cap.bounces) == [3, 4, 5]
        for order, b in cap.bounces.items():
            runs[order].append(np.array(b.H, dtype=float).reshape(b.nt, -1))
        # The main capture is the sum of the orders (float32 rounding only).
        total = sum(np.asarray(b.H, dtype=float) for b in cap.bounces.values())
        np.testing.assert_allclose(np.asarray(cap.H, dtype=float), total, rtol=1e-5, atol=1e-12)
    geo = {
        "xp": np.asarray(cap.laser_grid_xyz, float).reshape(-1, 3)[0],
        "xs": np.asarray(cap.sensor_grid_xyz, float).reshape(-1, 3),
        "t0": cap.t_start, "dt": cap.delta_t, "nt": cap.nt,
    }
    assert geo["t0"] == 0.0 and geo["nt"] == BINS
    np.testing.assert_allclose(geo["xp"], LASER)
    return {k: np.stack(v) for k, v in runs.items()}, geo


@pytest.fixture(scope="module")
def rendered():
    return render_runs()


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


@pytest.fixture(scope="module")
def quad(rendered):
    return quadrature(rendered[1])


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


def test_quadrature_covers_the_window_and_converges(rendered, quad):
    # Every path the quadrature counts lies in the capture's window (the histograms hold the exact
    # totals), and halving the elements changes orders 4 and 5 by less than 2 %: the reference is
    # resolved. (Orders 4 and 5 are 10 % and 2 % of order 3 here: they matter at this albedo.)
    for level in (FINE, COARSE):
        for mom, hist in zip(quad[level]["moments"], quad[level]["hist"]):
            for order in (4, 5):
                assert hist[order].sum() == pytest.approx(mom[order][0], rel=1e-9)
    for f, c in zip(quad[FINE]["moments"], quad[COARSE]["moments"]):
        for order in (4, 5):
            assert abs(f[order][0] - c[order][0]) < 0.02 * f[order][0]
        assert 0.05 < f[4][0] / f[3][0] < 0.2 and 0.01 < f[5][0] / f[3][0] < 0.05


def test_orders_3_4_5_totals_and_path_moments_match_quadrature(rendered, quad):
    runs, geo = rendered
    fails = moment_failures(runs, geo, quad)
    assert not fails, "\n".join(fails)


def test_orders_3_4_5_per_bin_match_quadrature(rendered, quad):
    runs, geo = rendered
    fails, tested, z2 = bin_failures(runs, geo, quad)
    print(f"per-bin: {tested} bins tested, mean z^2 {z2:.3f}")
    assert not fails, "\n".join(fails)
    assert tested > 4 * 60  # bins compared over the 4 sensors and 3 orders
    # The z's are not inflated beyond what the error model says (E[z^2] <= 15/13 for t_15, less
    # where the quadrature's error estimate dominates).
    assert z2 < 2.0


def test_the_comparison_rejects_a_broken_higher_order(rendered, quad):
    """What a broken fourth or fifth bounce would look like, each rejected by the checks above."""
    runs, geo = rendered
    # A 5 % error in one panel's albedo: order 4 (A -> B) is off by 5 %.
    q_alb = quadrature(geo, albedo_b=ALBEDO_B * 1.05)
    assert moment_failures(runs, geo, q_alb, orders=(4,))
    # Order 4's data offered as order 5.
    assert moment_failures(runs, geo, quad, orders=(5,), data_order=4)
    # Order 5 without the paths through the relay wall (hidden, wall, hidden).
    q_nowall = quadrature(geo, wall=False)
    assert moment_failures(runs, geo, q_nowall, orders=(5,))
    assert bin_failures(runs, geo, q_nowall, orders=(5,))[0]
    # Order 4 arriving one bin (1.9 cm of path) late.
    assert bin_failures(runs, geo, quad, orders=(4,), shift=1)[0]
