"""relsafe.robotarium: the Robotarium-compatible single-integrator certificate on random 2- and N-robot inputs."""
import math

import numpy as np
import pytest

import relsafe
from relsafe.robotarium import create_si_barrier_certificate, robotarium_alpha


def random_swarm(rng, n, spread):
    while True:
        x = rng.uniform(-spread, spread, size=(2, n))
        d = np.linalg.norm(x[:, :, None] - x[:, None, :], axis=0) + np.eye(n) * 10
        if d.min() > 0.2:
            return x, rng.uniform(-0.3, 0.3, size=(2, n))


def own_filter(cert):
    """Robot i's filter as relsafe.SafetyFilter.filter_neighbours sees it, for the comparison."""
    return cert.filter, cert.share


def check_against_the_per_robot_filter(f, dxi, x, estimates=None):
    flt, share = own_filter(f)
    out = f(dxi, x) if estimates is None else f(dxi, x, estimates)
    n = x.shape[1]
    assert out.shape == (2, n)
    half = 0.2 / math.sqrt(2)
    assert np.all(np.abs(out) <= half + 1e-15)  # inside U_ad, hence |v| <= magnitude_limit
    for i in range(n):
        others = [j for j in range(n) if j != i]
        p_hat = np.array([x[:, j] - x[:, i] if estimates is None else estimates[i, j] for j in others])
        want = flt.filter_neighbours(dxi[:, i], p_hat, share=share)
        np.testing.assert_array_equal(out[:, i], want["v"])
        if want["feasible"]:
            for p in p_hat:  # Corollary 1 (4.5) at each of its estimates
                a, b = relsafe.halfplane("cor1", flt.params, p)
                assert a @ out[:, i] <= b + 1e-12
    return out


def test_defaults_and_mapping():
    f = create_si_barrier_certificate()
    assert f.filter.family == "cor1" and f.share == 0.5
    assert f.filter.params.R == pytest.approx(0.085)
    assert f.filter.params.alpha == pytest.approx(robotarium_alpha(100, 0.17))
    np.testing.assert_allclose(f.filter.v_box, [[-0.2 / math.sqrt(2), 0.2 / math.sqrt(2)]] * 2)
    with pytest.raises(ValueError):
        create_si_barrier_certificate(safety_radius=-1)
    with pytest.raises(ValueError, match="family"):
        create_si_barrier_certificate(family="cbf")


def test_two_robots_random_inputs():
    rng = np.random.default_rng(2)
    f = create_si_barrier_certificate()
    for _ in range(300):
        x, dxi = random_swarm(rng, 2, 0.4)
        check_against_the_per_robot_filter(f, dxi, x)


def test_n_robots_random_inputs():
    rng = np.random.default_rng(5)
    f = create_si_barrier_certificate()
    for n in (3, 6, 12):
        for _ in range(40):
            x, dxi = random_swarm(rng, n, 0.8)
            check_against_the_per_robot_filter(f, dxi, x)


def test_estimates_replace_the_true_positions():
    rng = np.random.default_rng(9)
    f = create_si_barrier_certificate()
    x, dxi = random_swarm(rng, 4, 0.6)
    est = (x[:, None, :] - x[:, :, None]).transpose(1, 2, 0) + rng.normal(scale=0.05, size=(4, 4, 2))
    check_against_the_per_robot_filter(f, dxi, x, est)
    est_nan = np.full((4, 4, 2), np.nan)  # NaN: the true positions
    np.testing.assert_array_equal(f(dxi, x, est_nan), f(dxi, x))
    with pytest.raises(ValueError, match=r"estimates: expected an array of shape \(4, 4, 2\)"):
        f(dxi, x, np.zeros((3, 3, 2)))


def test_estimation_aware_family_with_covariances():
    g = create_si_barrier_certificate(family="thm6", eta=0.5)
    x = np.array([[0.0, 0.5], [0.0, 0.0]])
    dxi = np.array([[0.1, -0.1], [0.0, 0.0]])  # head-on
    cov = np.zeros((2, 2, 2, 2))
    cov[:, :] = 0.01 * np.eye(2)
    tight = g(dxi, x)
    loose = g(dxi, x, None, cov)
    assert loose[0, 0] < tight[0, 0]  # the covariance makes robot 1 more careful


def test_closed_loop_head_on_stays_apart():
    """Two robots swapping places at Robotarium's time step never get closer than safety_radius."""
    f = create_si_barrier_certificate()
    x = np.array([[-0.6, 0.6], [0.01, -0.01]])
    goal = x[:, ::-1].copy()
    closest = np.inf
    for _ in range(1500):
        dxi = np.clip(goal - x, -0.2, 0.2)
        x = x + 0.033 * f(dxi, x)
        closest = min(closest, np.linalg.norm(x[:, 0] - x[:, 1]))
    assert closest >= 0.17


def offset_points(x, l):
    return x[:2] + l * np.stack([np.cos(x[2]), np.sin(x[2])])


def uni_to_si(dxu, x, l):
    c, s = np.cos(x[2]), np.sin(x[2])
    return np.stack([c * dxu[0] - l * s * dxu[1], s * dxu[0] + l * c * dxu[1]])


def test_unicycle_certificate_is_the_single_integrator_one_at_the_offset_points():
    from relsafe.robotarium import create_uni_barrier_certificate
    rng = np.random.default_rng(11)
    g = create_uni_barrier_certificate()
    l = g.projection_distance
    assert l == 0.05 and g.single_integrator.filter.params.R == pytest.approx((0.12 + 0.05) / 2)
    for n in (2, 5):
        for _ in range(30):
            p, _ = random_swarm(rng, n, 0.6)
            x = np.vstack([p, rng.uniform(-np.pi, np.pi, n)])
            dxu = np.vstack([rng.uniform(-0.2, 0.2, n), rng.uniform(-2, 2, n)])
            out = g(dxu, x)
            want = g.single_integrator(uni_to_si(dxu, x, l), offset_points(x, l))
            np.testing.assert_allclose(uni_to_si(out, x, l), want, atol=1e-12)
    with pytest.raises(ValueError, match=r"x: expected an array of shape \(3, n\)"):
        g(np.zeros((2, 2)), np.zeros((2, 2)))


def test_unicycles_head_on_stay_apart():
    from relsafe.robotarium import create_uni_barrier_certificate
    g = create_uni_barrier_certificate()
    x = np.array([[-0.6, 0.6], [0.01, -0.01], [0.0, np.pi]])
    closest = np.inf
    for _ in range(1500):
        dxu = np.array([[0.15, 0.15], [0.0, 0.0]])  # both drive straight at each other
        u = g(dxu, x)
        x = x + 0.033 * np.vstack([u[0] * np.cos(x[2]), u[0] * np.sin(x[2]), u[1]])
        closest = min(closest, np.linalg.norm(x[:2, 0] - x[:2, 1]))
    assert closest >= 0.12
