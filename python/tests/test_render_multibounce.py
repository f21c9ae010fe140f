"""The renderer's third, fourth and fifth bounces against an independent computation.

Scene: a concave 90-degree corner of two one-sided Lambertian panels (albedo 0.9 and 0.6, 0.3 m x
0.3 m, a 3 cm gap at the apex, apex 1 m from the wall) facing the default 2 m x 2 m relay wall
(albedo 0.8); one laser spot off-centre and a 2 x 2 sensor grid (a single-laser scan, so laser and
sensor spots differ). Order 4 is wall, A, B, wall (or B, A); order 5 is wall, A, B, A, wall and
every path through the relay wall in the middle (wall, A, wall, B, wall, ...): the relay wall is
part of the light transport.

The reference is reproduction/multibounce_quadrature.py: midpoint quadrature of the measurement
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

from reproduction import multibounce_quadrature as mq
from reproduction.multibounce_check import (ALBEDO_B, BINS, COARSE, FINE, K_SEEDS, LASER, bin_failures, config,
                                            corner, moment_failures, quadrature)


def render_runs():
    """{order: array (K, nt, sensors)} over K seeds, and the capture geometry."""
    import nlos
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


@pytest.fixture(scope="module")
def quad(rendered):
    return quadrature(rendered[1])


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
