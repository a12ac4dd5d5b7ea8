"""Eq. (5): the 2x2 closed forms, angle unwrapping and the ARAP blend."""
import numpy as np
import pytest
import scipy.linalg

from factory import disc_mesh
from toon25d.core import (arap_blend_precompute, arap_system_precompute, polar_2x2, rotation_2x2,
                          sym_exp_2x2, sym_log_2x2, triangle_signed_areas, unwrap_triangle_angles)


def full(s):
    return np.array([[s[0], s[1]], [s[1], s[2]]])


def test_polar_matches_scipy():
    rng = np.random.default_rng(10)
    for _ in range(100):
        M = rng.normal(size=(2, 2))
        if np.linalg.det(M) <= 0.05:
            continue
        theta, S = polar_2x2(M)
        U, P = scipy.linalg.polar(M)
        np.testing.assert_allclose(rotation_2x2(theta), U, atol=1e-10)
        np.testing.assert_allclose(full(S), P, atol=1e-10)


def test_sym_log_and_exp_match_scipy_and_invert():
    rng = np.random.default_rng(11)
    A = rng.normal(size=(200, 2, 2))
    S = A @ np.swapaxes(A, 1, 2) + 0.1 * np.eye(2)
    packed = np.stack([S[:, 0, 0], S[:, 0, 1], S[:, 1, 1]], -1)
    L = sym_log_2x2(packed)
    for k in range(0, 200, 20):
        np.testing.assert_allclose(full(L[k]), scipy.linalg.logm(S[k]).real, atol=1e-9)
        np.testing.assert_allclose(full(sym_exp_2x2(L[k])), S[k], rtol=1e-9)
    np.testing.assert_allclose(sym_exp_2x2(L), packed, rtol=1e-9, atol=1e-12)
    # Near-isotropic stretch takes the series branch; identity maps to zero.
    np.testing.assert_allclose(sym_log_2x2(np.array([2.0, 1e-12, 2.0])), [np.log(2), 1e-12 / 2, np.log(2)], atol=1e-15)
    np.testing.assert_allclose(sym_log_2x2(np.array([1.0, 0.0, 1.0])), 0.0, atol=1e-15)


def test_unwrap_recovers_a_smooth_field_up_to_one_turn():
    v, t = disc_mesh(4, 16)
    centers = v[t].mean(axis=1)
    true = 3.0 * centers[:, 0][None] + np.array([[0.0], [5.0]])  # spans 6 rad: more than a turn
    wrapped = np.angle(np.exp(1j * true))
    out = unwrap_triangle_angles(wrapped, t)
    # The whole field comes back, moved by one multiple of 2 pi per row.
    shift = (out - true) / (2 * np.pi)
    np.testing.assert_allclose(shift, np.round(shift[:, :1]) * np.ones_like(shift), atol=1e-12)
    # The first triangle keeps its angle in [-pi, pi].
    np.testing.assert_allclose(out[:, 0], wrapped[:, 0])


def rotated(points, degrees):
    return points @ rotation_2x2(np.radians(degrees)).T


@pytest.mark.parametrize("method", ["dense", "sparse"])
def test_key_shapes_come_back_exactly(method):
    v, t = disc_mesh(3, 10)
    rng = np.random.default_rng(13)
    keys = np.stack([v, rotated(v * [1.4, 0.7], 30.0), v + 0.03 * rng.normal(size=v.shape)])
    system = arap_system_precompute(v, t, method=method)
    assert system.method == method
    blend = arap_blend_precompute(system, keys)
    # 1e-10: a Cholesky/LU solve of a well-conditioned Laplacian on unit-size shapes.
    np.testing.assert_allclose(blend.solve(np.eye(3)), keys, atol=1e-10)


def test_dense_and_sparse_paths_agree():
    v, t = disc_mesh(3, 10)
    keys = np.stack([v, rotated(v * [1.4, 0.7], 50.0)])
    w = np.random.default_rng(14).dirichlet([1, 1], size=20)
    a = arap_blend_precompute(arap_system_precompute(v, t, "dense"), keys).solve(w)
    b = arap_blend_precompute(arap_system_precompute(v, t, "sparse"), keys).solve(w)
    np.testing.assert_allclose(a, b, atol=1e-10)


def test_halfway_between_rigid_rotations_is_the_half_rotation():
    # Analytic: blending the rest shape with its 160-degree rotation at w = 1/2
    # must give the 80-degree rotation (ARAP), not a shrunken average.
    v, t = disc_mesh(2, 12)
    v = v - v.mean(0)
    keys = np.stack([v, rotated(v, 160.0)])
    blend = arap_blend_precompute(arap_system_precompute(v, t), keys)
    np.testing.assert_allclose(blend.solve([[0.5, 0.5]])[0], rotated(v, 80.0), atol=1e-10)
    linear = blend.solve_linear([[0.5, 0.5]])[0]

    def area(p):
        return triangle_signed_areas(p, t).sum()

    assert area(linear) < 0.1 * area(v)  # linear blending collapses it: cos(80 deg)^2 ~ 0.03


def test_arap_keeps_area_where_linear_blending_collapses():
    # A key view that turns the part by 200 degrees: linear blending passes
    # through a nearly collapsed shape (|1 - w + w e^{i 200deg}|^2 ~ 0.03 of
    # the area at w = 1/2); ARAP rotates rigidly.
    v, t = disc_mesh(2, 12)
    keys = np.stack([v, rotated(v, 200.0)])
    blend = arap_blend_precompute(arap_system_precompute(v, t), keys)
    w = np.column_stack([1 - np.linspace(0, 1, 21), np.linspace(0, 1, 21)])
    arap_areas = triangle_signed_areas(blend.solve(w), t)
    linear_areas = triangle_signed_areas(blend.solve_linear(w), t)
    rest_areas = triangle_signed_areas(v, t)
    # 1e-9: rigid rotations keep areas up to solver rounding.
    np.testing.assert_allclose(arap_areas, np.broadcast_to(rest_areas, arap_areas.shape), rtol=1e-9)
    assert (linear_areas / rest_areas).min() < 0.05


def test_disconnected_pieces_keep_their_relative_place():
    a, ta = disc_mesh(2, 8, 1.0, (-2.0, 0.0))
    b, tb = disc_mesh(2, 8, 0.5, (2.0, 1.0))
    v = np.vstack([a, b])
    t = np.vstack([ta, tb + len(a)])
    keys = np.stack([v, v * [1.0, 1.3] + [0.5, 0.0]])
    system = arap_system_precompute(v, t)
    assert system.n_pieces == 2
    blend = arap_blend_precompute(system, keys)
    np.testing.assert_allclose(blend.solve(np.eye(2)), keys, atol=1e-10)
    mid = blend.solve([[0.5, 0.5]])[0]
    # Each piece's mean is the average of its key means.
    np.testing.assert_allclose(mid[len(a):].mean(0), 0.5 * (keys[0, len(a):].mean(0) + keys[1, len(a):].mean(0)), atol=1e-12)


def test_flipped_key_triangle_is_rejected():
    v, t = disc_mesh(1, 6)
    bad = v * [-1.0, 1.0]  # mirrored: every triangle clockwise
    with pytest.raises(ValueError, match="flipped"):
        arap_blend_precompute(arap_system_precompute(v, t), np.stack([v, bad]))


def test_arap_keeps_orientation_where_linear_blending_flips():
    # Key shape: turned by 170 degrees and stretched (2, 0.5). Linear blending's
    # per-triangle map (1-w) I + w R S has det < 0 for w around 1/2 (at 180
    # degrees exactly diag(1 - 3w, 1 - 1.5w)); ARAP blends angle and stretch
    # separately, so det stays > 0.
    v, t = disc_mesh(2, 12)
    keys = np.stack([v, rotated(v * [2.0, 0.5], 170.0)])
    blend = arap_blend_precompute(arap_system_precompute(v, t), keys)
    w = np.column_stack([1 - np.linspace(0, 1, 41), np.linspace(0, 1, 41)])
    assert triangle_signed_areas(blend.solve(w), t).min() > 0
    assert triangle_signed_areas(blend.solve_linear(w), t).min() < 0
