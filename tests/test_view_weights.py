"""Eq. (3) view weights and the schemes the paper compares it with."""
import numpy as np

from toon25d.core import euler_to_matrix, koyama_weights, rademacher_weights, rivers_weights, view_weights


def ghost_keys():
    return euler_to_matrix([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 90.0, 180.0])


def test_paper_roll_experiment_weights():
    # Section 5.2: key views at roll 0, 90, 180 and the view at roll 135.
    w = view_weights(euler_to_matrix(0.0, 0.0, 135.0), ghost_keys(), alpha=-4)
    # Exact values are (0.014505, 0.492747, 0.492747). The paper prints 0.4928,
    # which is (1 - 0.0145) / 2 from its rounded first weight: so the bar is one
    # unit of the 4th decimal, not half of one.
    np.testing.assert_allclose(w, [0.0145, 0.4928, 0.4928], atol=1e-4)
    np.testing.assert_allclose(w[0], 0.0145, atol=5e-5)


def test_weights_match_the_formula_directly():
    rng = np.random.default_rng(3)
    keys = euler_to_matrix(*rng.uniform(-90, 90, (3, 5)))
    R = euler_to_matrix(*rng.uniform(-180, 180, (3, 40)))
    w = view_weights(R, keys, alpha=-3.0)
    for n in range(len(R)):
        phi = np.array([np.linalg.norm(R[n] - k, "fro") ** -3.0 for k in keys])
        np.testing.assert_allclose(w[n], phi / phi.sum(), rtol=1e-12)


def test_weights_sum_to_one_and_are_one_hot_at_keys():
    rng = np.random.default_rng(4)
    keys = euler_to_matrix(*rng.uniform(-180, 180, (3, 6)))
    R = euler_to_matrix(*rng.uniform(-180, 180, (3, 500)))
    w = view_weights(R, keys)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    assert np.all(w >= 0)
    np.testing.assert_array_equal(view_weights(keys, keys), np.eye(6))
    # Within the 1e-6 threshold the weights are one-hot too.
    near = keys[2] + 1e-8
    np.testing.assert_array_equal(view_weights(near, keys), np.eye(6)[2])


def test_rivers_and_rademacher_cannot_tell_roll_key_views_apart():
    keys = ghost_keys()
    views = euler_to_matrix(0.0, 0.0, np.linspace(-180, 180, 13))
    for scheme in (rivers_weights, rademacher_weights):
        w = scheme(views, keys)
        # The same weights whatever the roll: the roll is invisible to them.
        np.testing.assert_array_equal(w, np.broadcast_to(w[0], w.shape))
        np.testing.assert_allclose(w.sum(axis=1), 1.0)


def test_koyama_blends_roll_key_views_equally():
    w = koyama_weights(euler_to_matrix(0.0, 0.0, 135.0)[None], ghost_keys())
    np.testing.assert_allclose(w, [[1 / 3, 1 / 3, 1 / 3]])


def test_rivers_barycentric_inside_triangle():
    keys = euler_to_matrix([0.0, 90.0, 0.0], [0.0, 0.0, 90.0], 0.0)
    w = rivers_weights(euler_to_matrix(30.0, 30.0, 0.0)[None], keys)
    # (30, 30) in the triangle (0,0), (90,0), (0,90): barycentric (1/3, 1/3, 1/3).
    np.testing.assert_allclose(w, [[1 / 3, 1 / 3, 1 / 3]], atol=1e-9)


def test_rademacher_reproduces_keys_and_sums_to_one():
    keys = euler_to_matrix([0.0, 90.0, 180.0, -90.0, 0.0], [0.0, 0.0, 0.0, 0.0, 90.0], 0.0)
    w = rademacher_weights(keys, keys)
    np.testing.assert_allclose(w, np.eye(5), atol=1e-9)
    rng = np.random.default_rng(5)
    R = euler_to_matrix(*rng.uniform(-180, 180, (3, 100)))
    w = rademacher_weights(R, keys)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-9)
    assert np.all(w >= -1e-9)
