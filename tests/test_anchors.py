"""Eq. (1), (2) and (4): 3D anchors, distortions and their blending."""
import numpy as np

from toon25d.core import anchor_depths, anchor_distortions, blend_anchors, estimate_anchors_3d, euler_to_matrix


def project(R, points):
    return np.einsum("kab,pb->kpa", R[:, :2, :], points)


def test_anchors_recovered_exactly_from_consistent_views():
    rng = np.random.default_rng(6)
    points = rng.normal(size=(7, 3))
    R = euler_to_matrix([0.0, 90.0, 35.0], [0.0, 0.0, 40.0], [0.0, 0.0, 10.0])
    v = estimate_anchors_3d(R, project(R, points))
    # 1e-12: a well-conditioned 6x3 least-squares solve.
    np.testing.assert_allclose(v, points, atol=1e-12)
    np.testing.assert_allclose(anchor_distortions(R, project(R, points), v), 0.0, atol=1e-12)


def test_one_key_view_gives_depth_zero():
    R = euler_to_matrix([30.0], [20.0], [0.0])
    anchors_2d = np.array([[[1.0, 2.0], [-3.0, 0.5]]])
    v = estimate_anchors_3d(R, anchors_2d)
    np.testing.assert_allclose(anchor_depths(R, v), 0.0, atol=1e-12)
    np.testing.assert_allclose(project(R, v), anchors_2d, atol=1e-12)


def test_roll_only_key_views_leave_depth_zero():
    R = euler_to_matrix(0.0, 0.0, [0.0, 90.0, 180.0])
    anchors_2d = np.array([[[1.0, 2.0]], [[-2.0, 1.0]], [[-1.2, -2.0]]])
    v = estimate_anchors_3d(R, anchors_2d)
    assert abs(v[0, 2]) < 1e-12


def test_adding_an_agreeing_key_view_leaves_anchors_unchanged():
    rng = np.random.default_rng(7)
    R = euler_to_matrix([0.0, 90.0], [0.0, 0.0], [0.0, 0.0])
    anchors_2d = rng.normal(size=(2, 5, 2))
    v = estimate_anchors_3d(R, anchors_2d)
    extra = euler_to_matrix(45.0, 30.0, 0.0)
    R3 = np.concatenate([R, extra[None]])
    v3 = estimate_anchors_3d(R3, np.concatenate([anchors_2d, project(extra[None], v)]))
    np.testing.assert_allclose(v3, v, atol=1e-12)


def test_eq4_reproduces_the_key_anchors_and_baselines_differ():
    rng = np.random.default_rng(8)
    R = euler_to_matrix([0.0, 90.0, 180.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])
    anchors_2d = rng.normal(size=(3, 4, 2))
    v = estimate_anchors_3d(R, anchors_2d)
    d = anchor_distortions(R, anchors_2d, v)
    w = np.eye(3)
    for method in ("distorted", "2d"):
        np.testing.assert_allclose(blend_anchors(R, w, v, d, R, anchors_2d, method), anchors_2d, atol=1e-12)
    # Without distortion the key views are not reproduced (the anchors disagree).
    assert np.abs(blend_anchors(R, w, v, d, R, anchors_2d, "3d") - anchors_2d).max() > 1e-3


def test_eq4_matches_the_paper_formula_for_one_view():
    rng = np.random.default_rng(9)
    R = euler_to_matrix([0.0, 60.0], [0.0, 20.0], [0.0, 5.0])
    anchors_2d = rng.normal(size=(2, 3, 2))
    v = estimate_anchors_3d(R, anchors_2d)
    d = anchor_distortions(R, anchors_2d, v)
    Rc = euler_to_matrix(25.0, 10.0, -7.0)
    w = np.array([0.3, 0.7])
    got = blend_anchors(Rc[None], w[None], v, d, R, anchors_2d)[0]
    for i in range(3):
        x = Rc @ v[i] + sum(w[j] * Rc @ R[j].T @ np.r_[d[j, i], 0.0] for j in range(2))
        np.testing.assert_allclose(got[i], x[:2], atol=1e-12)
