"""Smooth mode's one blend (exporter/blend_cells.py) and the solutions it blends (core's ViewSolution).

Analytic cases: a view on a node gets the node, the multilinear weights sum to one and blend the
node angles back to the view's, a turn blends on the circle. Seeded random cases against the
arithmetic the grid refinement and the between-cell check had each of their own before they
shared `blend_cells`: the refinement's bit for bit (its stopping test picks the grid, so the
file's bytes), the check's within float rounding (its angle was summed in another order).
"""
import numpy as np
import pytest

from sample_files import sample_model
from toon25d.core import euler_to_matrix, model_precompute
from toon25d.core.polar_2x2 import rotation_2x2
from toon25d.core.solve import ViewSolution
from toon25d.exporter.blend_cells import blend_cells, place, smooth_corners, vertex_errors
from toon25d.file_format.grid_axis import ArrayAxis


def _axes(extra_yaw=(), extra_pitch=()):
    return (ArrayAxis("yaw", -180.0, 10.0, 36, True).refined(extra_yaw),
            ArrayAxis("pitch", -90.0, 10.0, 19, False).refined(extra_pitch))


def _random_views(rng, n, pole=10.0):
    return np.column_stack([rng.uniform(-180, 180, n), rng.uniform(-90 + pole, 90 - pole, n)])


def test_a_view_on_a_node_gets_that_node_exactly():
    axes = _axes(extra_yaw=(35.0, 42.5), extra_pitch=(5.0,))
    yaw, pitch = axes[0].values, axes[1].values
    views = np.array([[yaw[a], pitch[b]] for a, b in ((0, 0), (5, 9), (37, 10), (21, 19))])
    (iy, ip), w = smooth_corners(axes, views)
    at = np.argmax(w, axis=1)
    assert np.all(w.max(axis=1) == 1.0)
    assert [(iy[n, at[n]], ip[n, at[n]]) for n in range(len(views))] == [(0, 0), (5, 9), (37, 10), (21, 19)]
    rng = np.random.default_rng(3)
    anchors, turns = rng.normal(size=(4, 4, 2)), rng.uniform(-np.pi, np.pi, (4, 4))
    shapes = rng.normal(size=(4, 4, 7, 2))
    anchor, turn, (local,) = blend_cells(w, anchors, turns, [shapes])
    rows = np.arange(4)
    np.testing.assert_array_equal(anchor, anchors[rows, at])
    np.testing.assert_array_equal(local, shapes[rows, at])
    np.testing.assert_allclose(turn, turns[rows, at], atol=1e-15)


def test_a_key_view_node_gives_the_key_view():
    """The exact solver at the grid's nodes, blended at a key view's own angles, is that key view."""
    model = sample_model("chick")
    solver = model_precompute(model)
    axes = _axes()
    yaw, pitch = np.meshgrid(axes[0].values, axes[1].values, indexing="ij")
    nodes = solver.evaluate(euler_to_matrix(yaw.ravel(), pitch.ravel(), np.zeros(yaw.size)))
    on_grid = [v for v in model.poses[0].views if abs(v.roll) < 1e-9 and v.yaw % 10 == 0 and v.pitch % 10 == 0]
    assert on_grid
    views = np.array([[(v.yaw + 180.0) % 360.0 - 180.0, v.pitch] for v in on_grid])
    (iy, ip), w = smooth_corners(axes, views)
    rows = iy * len(axes[1].values) + ip
    exact = solver.evaluate(euler_to_matrix(views[:, 0], views[:, 1], np.zeros(len(views))))
    for i in range(len(model.parts)):
        anchor, turn, (local,) = blend_cells(w, nodes.anchors[rows, i], np.zeros(rows.shape), [nodes.local_shapes[i][rows]])
        assert np.all(turn == 0.0)
        np.testing.assert_allclose(place(anchor, turn, local), exact.shapes[i], atol=1e-12)
        assert np.all(vertex_errors(place(anchor, turn, local), exact.shapes[i], model.height) < 1e-12)
    # A key view is exact in the solver: each part there is its drawn shape.
    for n, v in enumerate(on_grid):
        k = list(solver.key_names).index(v.name)
        assert nodes.weights[rows[n, np.argmax(w[n])], k] == pytest.approx(1.0)


@pytest.mark.parametrize("roll", [False, True])
def test_multilinear_weights_sum_to_one_and_give_back_the_angles(roll):
    axes = _axes(extra_yaw=(-177.5, 12.5), extra_pitch=(-85.0, 62.5))
    rng = np.random.default_rng(7)
    views = _random_views(rng, 500, pole=0.0)
    if roll:
        axes = axes + (ArrayAxis("roll", -180.0, 30.0, 12, True),)
        views = np.column_stack([views, rng.uniform(-180, 180, 500)])
    indices, w = smooth_corners(axes, views)
    assert w.shape == (500, 2 ** len(axes)) and np.all(w >= 0)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    # Each axis's node angles, unwrapped around the view, blend back to the view's angle.
    for k, axis in enumerate(axes):
        nodes = axis.values[indices[k]]
        if axis.wrap:
            nodes = views[:, k, None] + (nodes - views[:, k, None] + 180.0) % 360.0 - 180.0
        np.testing.assert_allclose((w * nodes).sum(axis=1), views[:, k], atol=1e-9)


def test_turns_blend_on_the_circle():
    """Two corners either side of +-180 degrees blend to 180, not to 0; halfway is the mean angle."""
    w = np.array([[0.5, 0.5], [0.25, 0.75]])
    turns = np.radians([[170.0, -170.0], [0.0, 80.0]])
    _, turn, _ = blend_cells(w, np.zeros((2, 2, 2)), turns)
    assert abs(abs(np.degrees(turn[0])) - 180.0) < 1e-9
    assert np.degrees(turn[1]) == pytest.approx(np.degrees(np.arctan2(0.75 * np.sin(turns[1, 1]),
                                                                      0.25 + 0.75 * np.cos(turns[1, 1]))))


def _refinement_blend_before(yaw, pitch, v, anchors, turns, shapes):
    """The grid refinement's blend before `blend_cells` (its own cell lookup, one part)."""
    Y = np.array(list(yaw) + [yaw[0] + 360.0])
    Pt = np.array(pitch)
    a = np.clip(np.searchsorted(Y, v[:, 0], side="right") - 1, 0, len(yaw) - 1)
    b = np.clip(np.searchsorted(Pt, v[:, 1], side="right") - 1, 0, len(pitch) - 2)
    ty = (v[:, 0] - Y[a]) / (Y[a + 1] - Y[a])
    tp = np.clip((v[:, 1] - Pt[b]) / (Pt[b + 1] - Pt[b]), 0.0, 1.0)
    a1 = (a + 1) % len(yaw)
    idx = np.arange(len(yaw) * len(pitch)).reshape(len(yaw), len(pitch))
    corners = [(idx[a, b], (1 - ty) * (1 - tp)), (idx[a, b + 1], (1 - ty) * tp),
               (idx[a1, b], ty * (1 - tp)), (idx[a1, b + 1], ty * tp)]
    anchor = sum(w[:, None] * anchors[r] for r, w in corners)
    c = sum(w * np.cos(turns[r]) for r, w in corners)
    s = sum(w * np.sin(turns[r]) for r, w in corners)
    local = sum(w[:, None, None] * shapes[r] for r, w in corners)
    return anchor[:, None] + local @ np.swapaxes(rotation_2x2(np.arctan2(s, c)), -1, -2)


def _check_blend_before(w, translation, quaternions, weights, rest, targets):
    """The between-cell check's blend before `blend_cells` (einsum sums, one part)."""
    t = np.einsum("vc,vcd->vd", w, translation)
    angle = 2.0 * np.arctan2(quaternions[..., 2], quaternions[..., 3])
    a = np.arctan2(np.einsum("vc,vc->v", w, np.sin(angle)), np.einsum("vc,vc->v", w, np.cos(angle)))
    blended = np.einsum("vc,vct->vt", w, weights)
    local = rest[None] + np.einsum("vt,tnd->vnd", blended, targets)
    return t[:, None] + local @ np.swapaxes(rotation_2x2(a), -1, -2)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_refinements_blend_is_as_before_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    axes = _axes(extra_yaw=tuple(rng.choice(np.arange(-175.0, 180.0, 10.0), 5, replace=False)),
                 extra_pitch=(-2.5, 5.0, 45.0))
    yaw, pitch = list(axes[0].values), list(axes[1].values)
    nodes = len(yaw) * len(pitch)
    anchors, turns = rng.normal(size=(nodes, 2)), rng.uniform(-np.pi, np.pi, nodes)
    shapes = rng.normal(size=(nodes, 9, 2))
    v = _random_views(rng, 300)
    (iy, ip), w = smooth_corners(axes, v)
    rows = iy * len(pitch) + ip
    anchor, turn, (local,) = blend_cells(w, anchors[rows], turns[rows], [shapes[rows]])
    np.testing.assert_array_equal(place(anchor, turn, local),
                                  _refinement_blend_before(yaw, pitch, v, anchors, turns, shapes))


@pytest.mark.parametrize("seed", [0, 1])
def test_the_checks_blend_is_as_before(seed):
    rng = np.random.default_rng(seed)
    V, C, T, n = 200, 8, 6, 11
    w = rng.dirichlet(np.ones(C), V)
    translation = rng.normal(size=(V, C, 2))
    half = rng.uniform(-np.pi / 2, np.pi / 2, (V, C))
    quaternions = np.stack([np.zeros_like(half), np.zeros_like(half), np.sin(half), np.cos(half)], axis=-1)
    weights, rest, targets = rng.uniform(0, 1, (V, C, T)), rng.normal(size=(n, 2)), rng.normal(size=(T, n, 2))
    angle = 2.0 * np.arctan2(quaternions[..., 2], quaternions[..., 3])
    t, a, (blended,) = blend_cells(w, translation, angle, [weights])
    placed = place(t, a, rest[None] + np.einsum("vt,tnd->vnd", blended, targets))
    np.testing.assert_allclose(placed, _check_blend_before(w, translation, quaternions, weights, rest, targets),
                               rtol=0, atol=1e-13)


def _solution(rng, n, parts=(3, 5)):
    return ViewSolution(rotations=rng.normal(size=(n, 3, 3)), weights=rng.uniform(size=(n, 4)),
                        anchors=rng.normal(size=(n, len(parts), 2)), depths=rng.normal(size=(n, len(parts))),
                        colors=rng.uniform(size=(n, len(parts), 4)), rolls=rng.uniform(-180, 180, n),
                        local_shapes=[rng.normal(size=(n, m, 2)) for m in parts],
                        turns=rng.uniform(-np.pi, np.pi, (n, len(parts))))


def _same(a, b):
    for name in ("rotations", "weights", "anchors", "depths", "colors", "rolls", "turns"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert len(a.local_shapes) == len(b.local_shapes)
    for x, y in zip(a.local_shapes, b.local_shapes):
        np.testing.assert_array_equal(x, y)


def test_view_solution_concat_and_take_round_trip():
    rng = np.random.default_rng(11)
    parts = [_solution(rng, n) for n in (4, 1, 6)]
    whole = ViewSolution.concat(parts)
    assert len(whole.rolls) == 11
    _same(whole.take(slice(0, 4)), parts[0])
    _same(whole.take(slice(4, 5)), parts[1])
    _same(whole.take(np.arange(5, 11)), parts[2])
    _same(ViewSolution.concat([whole.take(slice(0, 7)), whole.take(slice(7, None))]), whole)
    # A permutation and back.
    order = rng.permutation(11)
    _same(whole.take(order).take(np.argsort(order)), whole)
    # The shapes placed, of a subset, are the subset of the shapes placed.
    np.testing.assert_array_equal(whole.take(order).shapes[1], whole.shapes[1][order])


def test_view_solution_concat_and_take_leave_their_inputs_alone():
    rng = np.random.default_rng(12)
    a, b = _solution(rng, 3), _solution(rng, 2)
    before = [x.copy() for x in (a.anchors, a.turns, *a.local_shapes)]
    joined = ViewSolution.concat([a, b])
    joined.anchors[:] = 0.0
    joined.local_shapes[0][:] = 0.0
    picked = a.take(np.array([2, 0]))
    picked.turns[:] = 0.0
    for x, y in zip(before, (a.anchors, a.turns, *a.local_shapes)):
        np.testing.assert_array_equal(x, y)
    # Without turns in every input, the join has none.
    a.turns = None
    assert ViewSolution.concat([a, b]).turns is None and a.take(slice(0, 2)).turns is None
    with pytest.raises(ValueError, match="no solutions"):
        ViewSolution.concat([])
