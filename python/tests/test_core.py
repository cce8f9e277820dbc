"""relsafe.core from Python: the filter (scalar, vectorized, multi-neighbour), half-planes, the EKF."""
import numpy as np
import pytest

import relsafe

FAMILIES = ["cor1", "prop1", "prop2", "thm5", "thm6"]


def random_instances(rng, n):
    v_ref = rng.uniform(-0.8, 0.8, size=(n, 2))
    angle = rng.uniform(0, 2 * np.pi, n)
    dist = rng.uniform(0.9, 3.0, n)
    p_hat = np.stack([dist * np.cos(angle), dist * np.sin(angle)], axis=1)
    a = rng.normal(scale=0.1, size=(n, 2, 2))
    cov = a @ np.transpose(a, (0, 2, 1))
    return v_ref, p_hat, cov


def thesis_filter_and_instances(family, params_path, robot, seed, n):
    ps = relsafe.load_parameter_set(params_path)
    return ps, relsafe.SafetyFilter.from_parameter_set(family, ps, robot), random_instances(np.random.default_rng(seed), n)


def test_version_matches_the_command_line(cli):
    assert relsafe.__version__ in cli("--version").stdout


def test_cor1_halfplane_is_the_formula():
    c = relsafe.ConditionParams(R=0.4, alpha=0.7, w=0.3)
    p = np.array([1.2, -0.5])
    a, b = relsafe.halfplane("cor1", c, p)
    np.testing.assert_array_equal(a, p)
    assert b == pytest.approx(0.3 * 0.7 * (p @ p - 4 * 0.4**2), rel=1e-15)


@pytest.mark.parametrize("family", FAMILIES)
def test_filter_output_is_admissible_and_satisfies_the_halfplane(family, thesis_params):
    ps, flt, (v_ref, p_hat, cov) = thesis_filter_and_instances(family, thesis_params, 0, 16, 200)
    box = ps.v_box
    for k in range(len(v_ref)):
        out = flt.filter(v_ref[k], p_hat[k], cov[k])
        v = out["v"]
        assert box[0, 0] <= v[0] <= box[0, 1] and box[1, 0] <= v[1] <= box[1, 1]
        if out["active"] and out["feasible"]:
            assert out["a"] @ v - out["b"] <= 1e-12
            assert out["constraint_value"] == pytest.approx(out["a"] @ v - out["b"], abs=1e-15)
        np.testing.assert_array_equal(flt.velocity(v_ref[k], p_hat[k], cov[k]), v)


def test_filter_leaves_an_admitted_reference_alone():
    flt = relsafe.SafetyFilter("cor1", relsafe.ConditionParams(), activation_range=10.0)
    v = flt.velocity([-0.1, 0.0], [1.5, 0.0])  # moving away
    np.testing.assert_array_equal(v, [-0.1, 0.0])


@pytest.mark.parametrize("family", FAMILIES)
def test_vectorized_filter_equals_the_scalar_one(family, thesis_params):
    _, flt, (v_ref, p_hat, cov) = thesis_filter_and_instances(family, thesis_params, 1, 7, 500)
    ranges = np.random.default_rng(8).uniform(0.5, 3.0, 500)
    many = flt.filter_many(v_ref, p_hat, cov, ranges)
    assert many["v"].shape == (500, 2)
    for k in range(500):
        one = flt.filter(v_ref[k], p_hat[k], cov[k], ranges[k])
        np.testing.assert_array_equal(many["v"][k], one["v"])
        assert many["constraint_value"][k] == one["constraint_value"]
        assert many["active"][k] == one["active"] and many["feasible"][k] == one["feasible"]
    default_range = flt.filter_many(v_ref, p_hat, cov)  # the activation rule at |p_hat|
    for k in range(0, 500, 50):
        np.testing.assert_array_equal(default_range["v"][k], flt.velocity(v_ref[k], p_hat[k], cov[k]))


def test_one_neighbour_is_the_two_robot_filter(thesis_params):
    ps, flt, (v_ref, p_hat, cov) = thesis_filter_and_instances("prop2", thesis_params, 0, 3, 100)
    for k in range(100):
        nb = flt.filter_neighbours(v_ref[k], p_hat[k][None, :], cov[k][None], share=ps.w[0])
        np.testing.assert_array_equal(nb["v"], flt.velocity(v_ref[k], p_hat[k], cov[k]))


def test_bad_arguments_raise_value_errors():
    c = relsafe.ConditionParams()
    with pytest.raises(ValueError, match="family: expected one of none, centralized, cor1"):
        relsafe.SafetyFilter("cor2", c)
    flt = relsafe.SafetyFilter("cor1", c)
    with pytest.raises(ValueError, match=r"p_hat: expected an array of shape \(n, 2\)"):
        flt.filter_many(np.zeros((3, 2)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match=r"covariance: expected an array of shape \(3, 2, 2\)"):
        flt.filter_many(np.zeros((3, 2)), np.ones((3, 2)), np.zeros((2, 2, 2)))
    with pytest.raises(relsafe.InputError):
        relsafe.SafetyFilter("cor1", c, v_box=[[1.0, -1.0], [0.0, 1.0]])


def numeric_jacobian(x, layout, step=1e-6):
    cols = []
    for i in range(3):
        dx = np.zeros(3)
        dx[i] = step
        cols.append((relsafe.ranges(x + dx, layout) - relsafe.ranges(x - dx, layout)) / (2 * step))
    return np.stack(cols, axis=1)


def test_ekf_update_is_the_kalman_update(thesis_params):
    ps = relsafe.load_parameter_set(thesis_params)
    layout = ps.layout_for(0)
    x0 = np.array([0.3, 2.5, 3.0])
    P0 = np.diag([0.1, 0.2, 0.05])
    ekf = relsafe.RelativeEkf(layout, x0, P0, range_variance=0.01)
    truth = np.array([0.0, 2.8, np.pi])
    d = relsafe.ranges(truth, layout)
    info = ekf.update(d)
    assert info["used"] == layout.num_ranges == 4
    # the textbook update with a finite-difference H
    H = numeric_jacobian(x0, layout)
    S = H @ P0 @ H.T + 0.01 * np.eye(4)
    K = P0 @ H.T @ np.linalg.inv(S)
    nu = d - relsafe.ranges(x0, layout)
    np.testing.assert_allclose(ekf.state, x0 + K @ nu, atol=1e-6)
    np.testing.assert_allclose(ekf.covariance, (np.eye(3) - K @ H) @ P0, atol=1e-6)
    assert info["nis"] == pytest.approx(nu @ np.linalg.solve(S, nu), rel=1e-5)
    np.testing.assert_array_equal(ekf.position_covariance, ekf.covariance[:2, :2])


def test_ekf_predict_with_zero_twists_keeps_the_state_and_adds_noise(thesis_params):
    ps = relsafe.load_parameter_set(thesis_params)
    x0 = np.array([1.0, 2.0, 0.5])
    ekf = relsafe.RelativeEkf(ps.layout_for(0), x0, 0.1 * np.eye(3))
    ekf.predict([0, 0, 0], [0, 0, 0], 0.25)
    np.testing.assert_array_equal(ekf.state, x0)
    assert np.all(np.linalg.eigvalsh(ekf.covariance) > 0.1)
    with pytest.raises(ValueError, match="ranges: expected 4 entries"):
        ekf.update(np.ones(3))
    with pytest.raises(ValueError, match="prediction: expected euler_thesis or exact_se2"):
        relsafe.RelativeEkf(ps.layout_for(0), x0, np.eye(3), prediction="rk4")


def test_any_array_like_gives_the_same_answer():
    flt = relsafe.SafetyFilter("thm6", relsafe.ConditionParams(), activation_range=10.0)
    cov = np.array([[0.02, 0.005], [0.005, 0.01]])
    want = flt.velocity(np.array([0.4, -0.1]), np.array([1.2, 0.3]), cov)
    np.testing.assert_array_equal(flt.velocity([0.4, -0.1], (1.2, 0.3), cov.tolist()), want)
    np.testing.assert_array_equal(flt.velocity(np.array([0.4, -0.1]), np.array([1.2, 0.3]), np.asfortranarray(cov)),
                                  want)
    np.testing.assert_array_equal(flt.velocity([0.4, -0.1], np.array([[1.2], [0.3]])[:, 0], cov), want)
    with pytest.raises(ValueError, match="v_ref: expected 2 numbers"):
        flt.velocity([1.0, 2.0, 3.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="covariance: expected a 2 x 2 array"):
        flt.velocity([1.0, 2.0], [1.0, 0.0], np.eye(3))


def test_vectorized_filter_gives_the_same_bits_on_any_thread_count(thesis_params):
    _, flt, (v_ref, p_hat, cov) = thesis_filter_and_instances("thm6", thesis_params, 0, 21, 200_000)
    one = flt.filter_many(v_ref, p_hat, cov, threads=1)
    for threads in (2, 3):
        many = flt.filter_many(v_ref, p_hat, cov, threads=threads)
        for key in ("v", "constraint_value", "active", "feasible"):
            np.testing.assert_array_equal(many[key], one[key])
    with pytest.raises(ValueError, match="threads: expected a number of threads >= 0"):
        flt.filter_many(v_ref, p_hat, cov, threads=-1)
