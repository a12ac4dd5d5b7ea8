"""The player's values against the exact solver (no GL): limited mode at cells, smooth mode between them.

The quality bars: at every grid cell the baked result is within 0.1% of the model height of the exact
solver (the file records its own `fidelity.maxError`); in smooth mode at random views between
cells, within 1%. Here the player's placed vertices (what its vertex shader computes, done on the
CPU by `Frame.placed_in_view`) are compared with `toon25d.core` for the same view.
"""
import math

import numpy as np
import pytest

from sample_files import doc_glb, sample_glb, sample_model
from toon25d.core import euler_to_matrix, model_precompute, read_model
from toon25d.runtime import Player, load_character

F32 = 2e-6  # float32 tables and blending, as a fraction of the height


def solve(model, views, time=0.0):
    sol = model_precompute(model).evaluate(np.stack([euler_to_matrix(*v) for v in views]), time=time)
    return sol


def vertex_error(ch, frame, sol, n):
    """Largest distance between the player's and the solver's vertices of the visible parts, / height."""
    worst = 0.0
    for i in range(ch.part_count):
        if sol.colors[n, i, 3] <= ch.hidden_alpha:
            continue
        mine = frame.placed_in_view(i) / ch.model_scale  # scene units -> model units
        worst = max(worst, float(np.abs(mine - sol.shapes[i][n]).max()))
    return worst / (ch.height / ch.model_scale)


def cell_view(ch, frame):
    """The rotation the player shows in limited mode: the cell, with the snapped in-plane roll."""
    y, p, r = ch.grid.cell_angles(frame.cells[0][0])
    return (y, p, frame.root_roll) if ch.grid.roll_mode == "inPlane" else (y, p, r)


@pytest.mark.parametrize("name", ["chick", "mouse", "ghost", "robot"])
def test_limited_mode_matches_the_solver_at_cells(name):
    ch = load_character(sample_glb(name))
    model = sample_model(name)
    player = Player(ch)
    rng = np.random.default_rng(1)
    views = rng.uniform([-180, -90, -180], [180, 90, 180], (40, 3))
    if ch.grid.roll_mode == "inPlane":
        views[:, 2] = 0.0  # in-plane roll is an approximation of eq. 3, tested below
    tol = ch.fidelity["maxError"] * 1.001 + F32
    for t in ([0.0, 0.35] if len(ch.poses) > 1 else [0.0]):
        frames = [player.update(*v, t, mode="limited").copy() for v in views]
        sol = solve(model, [cell_view(ch, f) for f in frames], time=t)
        for n, f in enumerate(frames):
            assert vertex_error(ch, f, sol, n) <= tol, (name, views[n], t)
            # Colors are the table's (16-bit) values of that cell; at or under hiddenAlpha a part is hidden.
            expect = sol.colors[n].copy()
            expect[expect[:, 3] <= ch.hidden_alpha, 3] = 0.0
            np.testing.assert_allclose(f.color_srgb, expect, atol=1.0 / 65535 + 1e-6)


def turn_gap(ch, frame, i):
    """max |sum_k w_k (Rz(roll) - Rz(roll_k)) shape_k| over part i's vertices (scene units): how far
    turning the blended shape by the blended roll is from blending the shapes turned by each cell's."""
    mesh = ch.parts[i]
    T = len(mesh.targets)
    a = math.radians(frame.part_roll[i])
    total = np.zeros_like(mesh.rest)
    for p, u in frame.poses:
        pose = ch.poses[p]
        for k, c in frame.cells:
            if u * c == 0:
                continue
            shape = mesh.rest + (np.tensordot(pose.weights[k, i, :T], mesh.targets, axes=1) if T else 0)
            b = pose.roll[k, i]
            d = np.array([[math.cos(a) - math.cos(b), -(math.sin(a) - math.sin(b))],
                          [math.sin(a) - math.sin(b), math.cos(a) - math.cos(b)]])
            total += u * c * shape @ d.T
    return float(np.linalg.norm(total, axis=1).max())


def between_cells(ch, n, seed, pole=90):
    """n random views well inside grid cells (2 to 8 degrees from the cell lines; roll 0 in inPlane
    files), with |pitch| under `pole`."""
    rng = np.random.default_rng(seed)
    views = rng.uniform([-180, -pole + 5, -180], [180, pole - 5, 180], (n, 3))
    views[:, :2] = np.floor(views[:, :2] / 10) * 10 + rng.uniform(2, 8, (n, 2))
    if ch.grid.roll_mode == "inPlane":
        views[:, 2] = 0.0
    return views


@pytest.mark.parametrize("name", ["chick", "mouse", "ghost", "robot", "turtle"])
def test_smooth_mode_is_the_multilinear_blend_of_exact_cells(name):
    """The runtime contract (file-format.md 2.3): between cells the player shows the multilinear blend
    of the cells around the view. Against the blend of the exact solver's cells, then, the player is as
    close as the file is at cells: within the file's fidelity.maxError (plus float32)."""
    ch = load_character(sample_glb(name))
    model = sample_model(name)
    player = Player(ch)
    views = between_cells(ch, 40, 3)
    t = 0.6 if len(ch.poses) > 1 else 0.0
    frames = [player.update(*v, t).copy() for v in views]
    corners = solve(model, [ch.grid.cell_angles(k) for f in frames for k, _ in f.cells], time=t)
    m = len(frames[0].cells)
    H = ch.height / ch.model_scale
    tol = ch.fidelity["maxError"] * 1.001 + F32
    for n, f in enumerate(frames):
        w = np.array([c for _, c in f.cells])
        rows = slice(m * n, m * n + m)
        for i in range(ch.part_count):
            if f.color_srgb[i, 3] <= ch.hidden_alpha:
                continue
            ideal = np.tensordot(w, corners.shapes[i][rows], axes=1)
            mine = f.placed_in_view(i) / ch.model_scale
            # The contract blends a part's roll on the circle and turns the blended shape, where the
            # blend of exact cells averages shapes each turned by its own cell's roll. Where the cells'
            # rolls differ the two part by exactly sum_k w_k (Rz(roll) - Rz(roll_k)) shape_k, computed
            # here from the file's cells; the rest of the gap is the file's error at cells.
            err = np.abs(mine - ideal).max() / H
            gap = turn_gap(ch, f, i) / ch.height
            assert err <= tol + gap, (name, views[n], ch.parts[i].name, err, gap)
        # Colors blend the same way (in the table's sRGB; a cell at or under hiddenAlpha has alpha 0).
        corner_colors = corners.colors[rows].copy()
        corner_colors[corner_colors[..., 3] <= ch.hidden_alpha, 3] = 0.0
        ideal_color = np.tensordot(w, corner_colors, axes=1)
        shown = f.color_srgb[:, 3] > 0
        np.testing.assert_allclose(f.color_srgb[shown], ideal_color[shown], atol=2.0 / 65535)


# The quality bar between cells: at random views more than 10 degrees from the poles, within 1% of
# the height of the exact solver at the worst view and 0.3% at the 95th percentile (views of seed 2;
# the bake's own refinement test uses other ones, seed 1). Each part's rigid turn is in its node
# rotation (blended on the circle); what a 10-degree grid still cannot follow (the cat's and the
# mouse's tails curl by up to 341 degrees within some 30 degrees of yaw, the turtle's rim bends near
# the top view) gets extra grid nodes from the exporter (`grid_refine`). Without them: cat 10.6%,
# mouse 4.2%, turtle 4.3%, chick 1.3% (test_grid_refine.py checks that the coarse grid misses).
@pytest.mark.parametrize("name", ["robot", "ghost", "chick", "mouse", "turtle", "cat",
                                  pytest.param("parade", marks=pytest.mark.slow)])
def test_smooth_mode_between_cells_within_one_percent(name):
    ch = load_character(sample_glb(name))
    model = sample_model(name)
    player = Player(ch)
    # Within 10 degrees of the poles a baked-roll file blends with the pitch +-90 cells, where the
    # solver reads the roll as 0 (gimbal lock) and its roll compensation jumps; the exact answer is
    # discontinuous there and no interpolation follows it. The bar leaves the poles out for every file.
    rng = np.random.default_rng(2)
    views = np.column_stack([rng.uniform(-180, 180, 300), rng.uniform(-80, 80, 300), np.zeros(300)])
    if ch.grid.roll_mode == "baked":
        views[:, 2] = rng.uniform(-180, 180, 300)
    t = 0.6 if len(ch.poses) > 1 else 0.0
    frames = [player.update(*v, t).copy() for v in views]
    sol = solve(model, views, time=t)
    errors = [vertex_error(ch, f, sol, n) for n, f in enumerate(frames)]
    assert max(errors) <= 0.01, (name, max(errors), views[int(np.argmax(errors))])
    assert np.percentile(errors, 95) <= 0.003, (name, np.percentile(errors, 95))


def test_in_plane_roll_is_the_roll_zero_view_turned():
    """rollMode inPlane: the cells of roll 0, and the whole character rotated by the roll."""
    ch = load_character(sample_glb("mouse"))
    assert ch.grid.roll_mode == "inPlane"
    player = Player(ch)
    model = sample_model("mouse")
    views = [(30.0, 10.0, 40.0), (-120.0, -20.0, -75.0), (90.0, 0.0, 170.0)]
    frames = [player.update(*v, mode="limited").copy() for v in views]
    flat = solve(model, [(*ch.grid.cell_angles(f.cells[0][0])[:2], 0.0) for f in frames])
    for n, f in enumerate(frames):
        a = math.radians(f.root_roll)
        rot = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
        for i in range(ch.part_count):
            mine = f.placed_in_view(i) / ch.model_scale
            np.testing.assert_allclose(mine, flat.shapes[i][n] @ rot.T, atol=(ch.fidelity["maxError"] + F32) * 1.01
                                       * ch.height / ch.model_scale)


def test_draw_order_is_the_solvers_depth_order():
    ch = load_character(sample_glb("mouse"))
    model = sample_model("mouse")
    player = Player(ch)
    views = [(kv.yaw, kv.pitch, kv.roll) for kv in ch.key_views] + [(35, 20, 0), (-150, -30, 0), (0, 90, 0)]
    frames = [player.update(*v, mode="limited").copy() for v in views]
    sol = solve(model, [cell_view(ch, f) for f in frames])
    for n, f in enumerate(frames):
        order = f.draw_order()
        depth = sol.depths[n][order]
        # Farthest first: depths never decrease along the draw order (ties: source order).
        assert np.all(np.diff(depth) >= -1e-9 * ch.height), (views[n], depth)


def test_hidden_and_translucent_parts():
    path, src = doc_glb("fading")
    ch = load_character(path)
    model = read_model(src)
    player = Player(ch)
    frames = [player.update(*v, mode="limited").copy() for v in [(0, 0, 0), (90, 0, 0)]]
    sol = solve(model, [(0, 0, 0), (90, 0, 0)])
    ear = [p.name for p in ch.parts].index("ear")
    assert frames[0].visible[ear] and not frames[1].visible[ear]
    assert sol.colors[1, ear, 3] == 0
    np.testing.assert_allclose(frames[0].color_srgb[ear], sol.colors[0, ear], atol=1e-4)
    assert ch.parts[ear].translucent
