"""No ghosts (issue 20, item 3): a part hidden in a key view, or left out of it, disappears
without showing through what covers it, a part drawn opaque is never see-through between
views, and a translucent part keeps its drawn alpha.

The rule (`toon25d.core.solve.blend_colors`, SolveOptions visibility "cut"): a part shows where
the key views that draw it hold at least half the weight, in the weight-normalized blend of
those views' colors only. Checked analytically on two-view models built here (the solver and
the baked tables, played by the reference Player), and as properties at seeded random
rotations of a four-view model with seeded random hidden parts.
"""
import numpy as np
import pytest

from factory import copy_doc, part_doc, two_view_doc
from toon25d.core import SolveOptions, euler_to_matrix, model_precompute, parse_model, view_weights
from toon25d.core.solve import SHOWN_SHARE, blend_colors
from toon25d.exporter import BakeOptions, ExportOptions, bake, export_bytes
from toon25d.exporter.between_cells import visibility_steps
from toon25d.exporter.grid_refine import RefineOptions
from toon25d.runtime import Player, load_bytes

# 16-bit normalized color table (docs/file-format.md section 4): a stored alpha is within half a step.
TABLE_ALPHA = 0.5 / 65535
# The Player sums float32 table rows in float32: a blend of equal alphas is that alpha within a few ulps.
PLAYER_ALPHA = 1e-6
SWEEP_STEP = 0.05  # degrees between the views of a yaw sweep of the Player


def hidden_ear_doc(ear_color="#222222ff"):
    """`two_view_doc` (head and ear, front and right) with the ear hidden in the right view."""
    doc = two_view_doc()
    doc["parts"][1]["color"] = ear_color
    doc["views"][1]["parts"]["ear"] = {"transform": {"translate": [0.3, 0.1], "rotate": 20}, "hidden": True}
    return doc


def yaw_sweep(solver, yaws):
    return solver.evaluate(euler_to_matrix(yaws, np.zeros_like(yaws), np.zeros_like(yaws)))


def player_alpha(data, yaws, part, mode="smooth"):
    """(len(yaws),) the Player's blended alpha of one part at pitch 0."""
    player = Player(load_bytes(data))
    return np.array([player.update(y, 0.0, 0.0, mode=mode).color_srgb[part, 3] for y in yaws])


def fade_runs(alpha, drawn, hidden_alpha):
    """Widths (degrees, at SWEEP_STEP) of the runs of a sweep where a part is shown below its drawn alpha."""
    mid = (alpha > hidden_alpha) & (alpha < drawn - PLAYER_ALPHA)
    idx = np.flatnonzero(mid)
    if not len(idx):
        return []
    return [len(r) * SWEEP_STEP for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1)]


def test_a_hidden_part_is_there_then_gone_never_between():
    """Between the front (draws the ear) and the right view (hides it) the ear's alpha is 1 and then
    0, switching once, where the front view's weight falls under one half (yaw 45 by symmetry)."""
    model = parse_model(hidden_ear_doc())
    solver = model_precompute(model)
    yaws = np.arange(0.0, 90.0 + 1e-9, 0.25)
    sol = yaw_sweep(solver, yaws)
    alpha = sol.colors[:, 1, 3]
    assert set(np.unique(alpha)) == {0.0, 1.0}
    assert np.count_nonzero(np.diff(alpha)) == 1 and alpha[0] == 1.0 and alpha[-1] == 0.0
    front = sol.weights[:, 0]
    np.testing.assert_array_equal(alpha == 1.0, front >= SHOWN_SHARE - 1e-12)
    last_shown = yaws[alpha == 1.0].max()
    assert last_shown == 45.0  # the tie at exactly half shows the part
    # Eq. (7) as written fades it over most of the turn: the ghost this replaces.
    faded = yaw_sweep(model_precompute(model, SolveOptions(visibility="fade")), yaws).colors[:, 1, 3]
    assert np.count_nonzero((faded > 0.01) & (faded < 0.99)) * 0.25 > 30.0


def test_the_color_is_the_blend_of_the_views_that_draw_the_part():
    """Three views, the ear hidden in the back view: where it shows, its color is the weight-normalized
    blend of the front and right colors only (the back view's color does not pull it)."""
    doc = hidden_ear_doc()
    doc["views"][0]["parts"]["ear"] = {"color": "#ff0000ff"}
    doc["views"][1]["parts"]["ear"] = {"transform": {"translate": [0.3, 0.1], "rotate": 20}, "color": "#0000ffff"}
    doc["views"].append({"name": "back", "rotation": {"preset": "back"},
                         "parts": {"head": {}, "ear": {"hidden": True, "color": "#00ff00ff"}}})
    model = parse_model(doc)
    sol = yaw_sweep(model_precompute(model), np.arange(-180.0, 180.0, 1.0))
    w = sol.weights
    shown = w[:, 0] + w[:, 1] >= 0.5
    assert shown.any() and (~shown).any()
    w = w[shown]
    expect = (w[:, :1] * [1.0, 0.0, 0.0] + w[:, 1:2] * [0.0, 0.0, 1.0]) / (w[:, 0] + w[:, 1])[:, None]
    np.testing.assert_allclose(sol.colors[shown, 1, :3], expect, atol=1e-12)  # float64 rounding
    assert np.all(sol.colors[shown, 1, 1] == 0.0)  # no green from the back view
    assert np.all(sol.colors[shown, 1, 3] == 1.0) and np.all(sol.colors[~shown, 1, 3] == 0.0)


def test_a_translucent_part_keeps_its_drawn_alpha():
    """Drawn at alpha 0.5 and hidden in the right view: 0.5, then 0. Drawn at 0.4 in front and 0.8 in
    the right view: eq. (7)'s blend, in between (no view hides it)."""
    model = parse_model(hidden_ear_doc("#22222280"))
    drawn = int("80", 16) / 255
    yaws = np.arange(0.0, 90.0 + 1e-9, 0.5)
    alpha = yaw_sweep(model_precompute(model), yaws).colors[:, 1, 3]
    assert set(np.unique(alpha)) == {0.0, drawn}
    doc = two_view_doc()
    doc["views"][0]["parts"]["ear"] = {"color": "#22222266"}
    doc["views"][1]["parts"]["ear"]["color"] = "#444444cc"
    sol = yaw_sweep(model_precompute(parse_model(doc)), yaws)
    np.testing.assert_allclose(sol.colors[:, 1, 3], sol.weights @ [0x66 / 255, 0xcc / 255], atol=1e-12)


def random_rotations(n, seed):
    """(n, 3, 3) rotations uniform over SO(3): normalized Gaussian quaternions."""
    q = np.random.default_rng(seed).normal(size=(n, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1),
    ], -2)


def four_view_doc(seed):
    """Six parts in front, right, back and top views; each view hides a seeded random subset, and
    parts 4 and 5 are translucent (alphas drawn at random per view)."""
    rng = np.random.default_rng(seed)
    names = [f"p{i}" for i in range(6)]
    parts = [part_doc(n, (0.7 * i, 0.3 * i), radius=0.5, color="#336699ff") for i, n in enumerate(names)]
    views = []
    for name in ("front", "right", "back", "top"):
        entry = {}
        for i, n in enumerate(names):
            rgb = "".join(f"{v:02x}" for v in rng.integers(0, 256, 3))
            a = 255 if i < 4 else int(rng.integers(40, 230))
            entry[n] = {"color": f"#{rgb}{a:02x}"}
            if i > 0 and rng.random() < 0.4:
                entry[n]["hidden"] = True
        views.append({"name": name, "rotation": {"preset": name}, "parts": entry})
    return {"format": "toon25d/model", "version": 1, "name": "four", "parts": parts, "views": views}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_properties_at_random_rotations(seed):
    """At 400 seeded random rotations: shown exactly where the drawing views' weight share is at least
    one half; an opaque part's alpha is exactly 0 or 1; every alpha is 0 or within the drawing views'
    alphas; RGB within the drawing views' range; at key views the drawing comes back exactly; and
    blend_colors on the solver's weights is what the solver returns."""
    model = parse_model(four_view_doc(seed))
    solver = model_precompute(model)
    views = model.poses[0].views
    keys = np.stack([v.colors for v in views])  # (K, P, 4)
    drawn = keys[..., 3] > 0
    R = random_rotations(400, seed)
    sol = solver.evaluate(R)
    w = view_weights(R, np.stack([v.rotation for v in views]), model.alpha)
    np.testing.assert_allclose(sol.weights, w, atol=1e-12)
    share = w @ drawn
    alpha = sol.colors[..., 3]
    decided = np.abs(share - SHOWN_SHARE) > 1e-9  # ties are either side within rounding
    np.testing.assert_array_equal((alpha > 0)[decided], (share >= SHOWN_SHARE)[decided])
    assert set(np.unique(alpha[:, :4])) <= {0.0, 1.0}
    for i in range(len(model.parts)):
        a = keys[drawn[:, i], i, 3]
        shown = alpha[:, i] > 0
        assert np.all((alpha[shown, i] >= a.min()) & (alpha[shown, i] <= a.max()))
        rgb = keys[drawn[:, i], i, :3]
        near = share[:, i] > 0
        lo, hi = rgb.min(axis=0) - 1e-12, rgb.max(axis=0) + 1e-12  # float64 rounding of a convex blend
        assert np.all((sol.colors[near, i, :3] >= lo) & (sol.colors[near, i, :3] <= hi))
    np.testing.assert_array_equal(blend_colors(sol.weights, keys), sol.colors)
    at_keys = solver.evaluate(np.stack([v.rotation for v in views]))
    np.testing.assert_array_equal(at_keys.colors, keys)
    np.testing.assert_allclose(blend_colors(w, keys, "fade"), np.einsum("nk,kpc->npc", w, keys), atol=1e-12)


def test_between_two_poses_the_drawing_share_of_both_decides():
    """A part drawn in pose a and hidden in every view of pose b: shown until half way in time."""
    doc = two_view_doc()
    views = doc.pop("views")
    hidden = copy_doc(views)
    for v in hidden:
        v["parts"]["ear"] = dict(v["parts"]["ear"], hidden=True)
    doc["poses"] = [{"name": "a", "time": 0.0, "views": views}, {"name": "b", "time": 1.0, "views": hidden}]
    solver = model_precompute(parse_model(doc))
    R = euler_to_matrix(30.0, 10.0, 0.0)
    alpha = np.array([solver.evaluate(R, time=t).colors[0, 1, 3] for t in (0.0, 0.25, 0.49, 0.51, 0.75, 1.0)])
    np.testing.assert_array_equal(alpha, [1, 1, 1, 0, 0, 0])


@pytest.mark.parametrize("refine, expect", [(RefineOptions(), 10.0), (RefineOptions(fade=5.0), 5.0),
                                            (RefineOptions(fade=2.5), 2.5), (RefineOptions(enabled=False), 10.0)],
                         ids=["default", "fade5", "fade2.5", "off"])
def test_the_tables_step_and_the_player_fades_within_one_refined_interval(refine, expect):
    """Baked: every cell holds the ear at alpha 0 or 1 and limited mode shows it so; smooth mode blends
    the two cells around a view, so the ear fades only across the interval it steps over: one
    10-degree cell by default, narrowed to RefineOptions.fade by the grid refinement. The bake
    reports the width (betweenCells.fadeWidth) as the Player's sweep measures it."""
    model = parse_model(hidden_ear_doc())
    ear = 1
    yaws = np.arange(20.0, 70.0, SWEEP_STEP)
    options = BakeOptions(refine=refine)
    b = bake(model, options)
    for pose in b.poses:
        assert set(np.unique(pose.colors[:, ear, 3])) == {0.0, 1.0}
        np.testing.assert_array_equal(pose.visible[:, ear], pose.colors[:, ear, 3] > 0)
    assert not b.parts[ear].translucent
    report = b.fidelity["betweenCells"]
    assert report["fadeWidth"] == pytest.approx(expect) and report["fadePart"] == "ear"
    data, _ = export_bytes(model, ExportOptions(bake=options))
    hidden_alpha = load_bytes(data).hidden_alpha
    limited = player_alpha(data, yaws, ear, "limited")
    assert np.all((np.abs(limited) <= TABLE_ALPHA) | (np.abs(limited - 1.0) <= TABLE_ALPHA))
    runs = fade_runs(player_alpha(data, yaws, ear), 1.0, hidden_alpha)
    # One fade, as wide as the stepped interval (within the sweep's resolution).
    assert len(runs) == 1 and runs[0] == pytest.approx(expect, abs=2 * SWEEP_STEP), runs


def test_the_tables_keep_a_translucent_part_at_its_drawn_alpha():
    """Baked, a part drawn at alpha 0.5 holds 0.5 (to the 16-bit table) in every cell that shows it."""
    model = parse_model(hidden_ear_doc("#22222280"))
    data, b = export_bytes(model, ExportOptions(bake=BakeOptions(refine=RefineOptions(enabled=False))))
    alpha = b.poses[0].colors[:, 1, 3]
    assert set(np.unique(alpha)) == {np.float32(0.0), np.float32(0x80 / 255)}
    assert b.parts[1].translucent
    ch = load_bytes(data)
    stored = ch.poses[0].colors[:, 1, 3]
    shown = stored > ch.hidden_alpha
    assert shown.any() and (~shown).any()
    assert np.all(np.abs(stored[shown] - 0x80 / 255) <= TABLE_ALPHA)


def test_visibility_steps_on_a_small_grid():
    """A part shown on yaw nodes 0..1 of four (wrapping) and pitch nodes 1..2 of four: the steps are
    the intervals leaving that block, and rows past the pole band are not counted."""
    yaw = np.array([-180.0, -90.0, 0.0, 90.0])
    pitch = np.array([-90.0, -30.0, 30.0, 90.0])
    shown = np.zeros((4, 4, 1), dtype=bool)
    shown[0:2, 1:3, 0] = True
    shown[2, 0, 0] = True  # at the pole row: yaw steps there are out of the band
    ys, yw, ps, pw = visibility_steps(shown, yaw, pitch, pole=10.0)
    np.testing.assert_array_equal(yw, [90.0, 90.0, 90.0, 90.0])
    np.testing.assert_array_equal(pw, [60.0, 60.0, 60.0])
    expect_yaw = np.zeros((4, 4), dtype=bool)
    expect_yaw[1, 1:3] = True  # node 1 -> 2 leaves the block
    expect_yaw[3, 1:3] = True  # node 3 -> 0 (the wrap) enters it
    np.testing.assert_array_equal(ys[..., 0], expect_yaw)
    expect_pitch = np.zeros((4, 3), dtype=bool)
    expect_pitch[0:2, 0] = expect_pitch[0:2, 2] = True
    expect_pitch[2, 0] = True  # the pole node's step to pitch -30: the interval overlaps the band
    np.testing.assert_array_equal(ps[..., 0], expect_pitch)


def test_options_are_checked():
    with pytest.raises(ValueError, match="visibility"):
        SolveOptions(visibility="ghost")
    with pytest.raises(ValueError, match="visibility"):
        blend_colors(np.ones((1, 1)), np.ones((1, 1, 4)), "ghost")
    for bad in (0, -1.0, True, "2"):
        with pytest.raises(ValueError, match="fade"):
            RefineOptions(fade=bad)
