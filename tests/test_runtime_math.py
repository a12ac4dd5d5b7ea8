"""The player's math without a GL context: angles, cell look-up, blending, pose shares, packing, controls."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sample_files import doc_glb, sample_glb
from toon25d.core import euler_to_matrix as core_euler
from toon25d.core import matrix_to_euler as core_angles
from toon25d.runtime import Player, load_character
from toon25d.file_format.angles import canonical_angles, euler_to_matrix, matrix_angles, wrap180
from toon25d.runtime.gpu_layout import DELTA_WIDTH, pack_meshes
from toon25d.file_format.grid_axis import ScalarAxis as Axis
from toon25d.file_format.pose_timeline import pose_shares
from toon25d.runtime.view_cells import GridAxes
from toon25d.runtime.view_controls import DRAG_DEGREES_PER_PIXEL, ViewControls

angle = st.floats(-720, 720, allow_nan=False)


def same_angle(a, b, tol=1e-7):
    return abs(wrap180(a - b)) < tol


# ---- angles: the runtime's own copy of the conventions agrees with core's ------------------

@settings(max_examples=300, deadline=None)
@given(angle, st.floats(-90, 90), angle)
def test_euler_matrix_matches_core(y, p, r):
    np.testing.assert_allclose(euler_to_matrix(y, p, r), core_euler(y, p, r), atol=1e-12)


@settings(max_examples=300, deadline=None)
@given(angle, angle, angle)
def test_canonical_angles_match_matrix_readback(y, p, r):
    R = core_euler(y, p, r)
    cy, cp, cr = canonical_angles(y, p, r)
    ky, kp, kr = core_angles(R)
    assert -90 <= cp <= 90
    # Same rotation, whichever branch was taken.
    np.testing.assert_allclose(euler_to_matrix(cy, cp, cr), R, atol=1e-9)
    if abs(abs(kp) - 90) > 1e-6:
        assert same_angle(cy, ky, 1e-6) and abs(cp - kp) < 1e-6 and same_angle(cr, kr, 1e-6)
    my = matrix_angles(R)
    np.testing.assert_allclose(euler_to_matrix(*my), R, atol=1e-9)


def test_gimbal_lock_folds_roll_into_yaw():
    y, p, r = canonical_angles(30, 90, 20)
    assert r == 0 and abs(p - 90) < 1e-9
    np.testing.assert_allclose(euler_to_matrix(y, p, r), core_euler(30, 90, 20), atol=1e-9)


# ---- cells ------------------------------------------------------------------------------------

GRID = GridAxes(Axis(-180, 10, 36, True), Axis(-90, 10, 19, False), Axis(0, 10, 1, False), "inPlane")
BAKED = GridAxes(Axis(-180, 10, 36, True), Axis(-90, 10, 19, False), Axis(-180, 10, 36, True), "baked")


def test_limited_picks_the_nearest_cell_and_wraps():
    k = GRID.limited(33.0, 12.0, 0.0)[0][0]
    assert GRID.cell_angles(k)[:2] == (30.0, 10.0)
    assert GRID.cell_angles(GRID.limited(179.0, 0.0, 0.0)[0][0])[0] == 180.0 - 360.0  # wraps to -180
    assert GRID.cell_angles(GRID.limited(-176.0, -89.0, 0.0)[0][0])[:2] == (-180.0, -90.0)
    assert BAKED.cell_angles(BAKED.limited(0.0, 0.0, 176.0)[0][0])[2] == -180.0


@settings(max_examples=200, deadline=None)
@given(st.floats(-180, 180), st.floats(-90, 90), st.floats(-180, 180))
def test_smooth_weights_interpolate_the_angles(y, p, r):
    """Multilinear weights: they sum to 1, and blend the cell angles back to the view (on the circle)."""
    for grid in (GRID, BAKED):
        cells = grid.smooth(y, p, r)
        assert len(cells) == (8 if grid is BAKED else 4)
        w = np.array([c for _, c in cells])
        assert np.all(w >= -1e-12) and abs(w.sum() - 1) < 1e-12
        ang = np.array([grid.cell_angles(k) for k, _ in cells])
        pitch = float(w @ ang[:, 1])
        assert abs(pitch - p) < 1e-9
        yaw = math.degrees(math.atan2(w @ np.sin(np.radians(ang[:, 0])), w @ np.cos(np.radians(ang[:, 0]))))
        # Linear in the angle, so on the circle it is exact only at the cell edges and centres; within 0.2 deg.
        assert same_angle(yaw, y, 0.2)


def test_smooth_equals_limited_at_cell_centres():
    for k in (0, 17, 400, 683):
        y, p, r = GRID.cell_angles(k)
        smooth = {kk: w for kk, w in GRID.smooth(y, p, r) if w > 1e-12}
        assert smooth == {k: 1.0} or (len(smooth) == 1 and abs(smooth[k] - 1) < 1e-12)


def test_pitch_clamps_at_the_poles():
    cells = GRID.smooth(10.0, 90.0, 0.0)
    assert {GRID.cell_angles(k)[1] for k, w in cells if w > 0} == {90.0}


# ---- poses --------------------------------------------------------------------------------------

def test_pose_shares():
    times = [0.0, 1.0, 2.0]
    assert pose_shares(0.5, [0.0], False, 0) == [(0, 1.0)]
    assert pose_shares(-1, times, False, 0) == [(0, 1.0)]
    assert pose_shares(5, times, False, 0) == [(2, 1.0)]
    assert pose_shares(1.25, times, False, 0) == [(1, 0.75), (2, 0.25)]
    # Looping over 3 s: from pose 2 at t = 2 back to pose 0 at t = 3.
    (a, u), (b, v) = pose_shares(2.5, times, True, 3.0)
    assert (a, b) == (2, 0) and abs(u - 0.5) < 1e-12
    assert pose_shares(3.25, times, True, 3.0) == pose_shares(0.25, times, True, 3.0)
    assert pose_shares(-0.75, times, True, 3.0) == pose_shares(2.25, times, True, 3.0)


def test_pose_blend_matches_the_exporters_reader():
    from reference_reader import read_glb
    from reference_reader import pose_shares as ref_shares

    path = sample_glb("robot")
    ch, ref = load_character(path), read_glb(path)
    for t in np.linspace(-1.3, 3.7, 23):
        mine = pose_shares(t, [p.time for p in ch.poses], ch.loop, ch.duration)
        theirs = ref_shares(ref, t)
        assert {p: round(u, 12) for p, u in mine if u > 1e-12} == {p: round(u, 12) for p, u in theirs if u > 1e-12}


# ---- the packed tables and the per-frame update -----------------------------------------------

def test_update_is_the_weighted_sum_of_cells():
    ch = load_character(sample_glb("chick"))
    player = Player(ch)
    f = player.update(33.0, 12.0, 0.0)
    expect = sum(w * player.table[k] for k, w in f.cells).reshape(player.shape)
    np.testing.assert_allclose(f.values, expect, atol=1e-6)
    pose = ch.poses[0]
    k = ch.grid.limited(30.0, 10.0, 0.0)[0][0]
    g = player.update(31.0, 9.0, 0.0, mode="limited")
    np.testing.assert_allclose(g.translation, pose.translation[k], atol=1e-6)
    expect_color = pose.colors[k].copy()
    expect_color[:, 3] *= pose.visible[k]
    np.testing.assert_allclose(g.color_srgb, expect_color, atol=1e-6)
    np.testing.assert_allclose(g.weights, pose.weights[k], atol=1e-6)


def test_roll_blends_on_the_circle():
    ch = load_character(sample_glb("ghost"))  # baked roll axis
    player = Player(ch)
    f = player.update(0.0, 0.0, 179.0)  # between cells at 170 and -180: no wrap-around through 0
    assert np.all(np.abs(np.abs(f.part_roll) - 179.0) < 1.01)


def test_in_plane_roll_turns_the_root():
    ch = load_character(sample_glb("chick"))
    player = Player(ch)
    a, b = player.update(20.0, 0.0, 0.0).copy(), player.update(20.0, 0.0, 35.0).copy()
    np.testing.assert_allclose(a.values, b.values)
    assert b.root_roll == pytest.approx(35.0)
    assert player.update(20.0, 0.0, 36.0, mode="limited").root_roll == 40.0  # limited: the roll snaps too


def test_hidden_parts_are_not_visible():
    path, _ = doc_glb("fading")
    ch = load_character(path)
    player = Player(ch)
    ear = [p.name for p in ch.parts].index("ear")
    assert not player.update(90, 0, 0, mode="limited").visible[ear]
    assert player.update(0, 0, 0, mode="limited").visible[ear]


def test_gpu_layout_addresses_every_delta():
    ch = load_character(sample_glb("chick"))
    m = pack_meshes(ch)
    flat = m.deltas.reshape(-1, 4)
    v0 = 0
    for i, p in enumerate(ch.parts):
        info = m.vertices["info"][v0:v0 + len(p.rest)]
        assert np.all(info[:, 0] == i) and np.all(info[:, 3] == len(p.rest))
        for t in range(len(p.targets)):
            texel = info[:, 1] + (t // 2) * info[:, 3]
            np.testing.assert_array_equal(flat[texel, 2 * (t % 2):2 * (t % 2) + 2], p.targets[t].astype(np.float32))
        np.testing.assert_array_equal(m.vertices["rest"][v0:v0 + len(p.rest)], p.rest.astype(np.float32))
        v0 += len(p.rest)
    assert m.deltas.shape[1] == DELTA_WIDTH
    assert m.indices.max() < len(m.vertices) and len(m.indices) == 3 * ch.triangle_count
    np.testing.assert_array_equal(m.commands[:, 0], m.index_count)


def test_update_reads_a_bounded_number_of_rows():
    """The per-frame work is a few table rows, whatever the grid's size (its cost is measured by
    benchmarks/bench_player.py, not here): on the 24,624-cell ghost every update blends at most
    8 cells (a baked roll axis) of at most 2 poses, the Player's preallocated 16 rows."""
    player = Player(load_character(sample_glb("ghost")))
    rng = np.random.default_rng(7)
    for yaw, pitch, roll in rng.uniform([-400, -100, -400], [400, 100, 400], (200, 3)):
        for mode in ("smooth", "limited"):
            f = player.update(yaw, pitch, roll, mode=mode)
            assert len(f.cells) * len(f.poses) <= Player.MAX_ROWS
            assert len(f.cells) == (8 if mode == "smooth" else 1)
            assert sum(w for _, w in f.cells) == pytest.approx(1.0)


# ---- controls --------------------------------------------------------------------------------

def test_controls_drag_keys_and_toggles():
    ch = load_character(sample_glb("robot"))
    c = ViewControls(ch)
    c.drag(60, 0)
    assert c.state.yaw == pytest.approx(60 * DRAG_DEGREES_PER_PIXEL)
    c.drag(0, 40)  # up: the front tilts up, the bottom comes into view
    assert c.state.pitch == pytest.approx(-40 * DRAG_DEGREES_PER_PIXEL)
    c.drag(0, -1000)
    assert c.state.pitch == 90.0
    c.set_view(0, 0, 0)
    c.drag(20, 0, roll=True)  # to the right: clockwise
    assert c.state.roll == pytest.approx(-20 * DRAG_DEGREES_PER_PIXEL)
    for key, view in (("_2", (90, 0)), ("_3", (-90, 0)), ("_4", (180, 0)), ("_5", (None, 90)), ("_6", (None, -90)),
                      ("_1", (0, 0))):
        assert c.key(key)
        if view[0] is not None:
            assert same_angle(c.state.yaw, view[0])
        assert c.state.pitch == pytest.approx(view[1])
    assert c.key("k") and c.state.key_index is not None
    first = ch.key_views[c.state.key_index]
    assert (c.state.yaw, c.state.pitch) == pytest.approx((first.yaw, first.pitch))
    c.key("k")
    assert ch.key_views[c.state.key_index].name != first.name
    c.key("k", shift=True)
    assert ch.key_views[c.state.key_index].name == first.name
    assert c.key("l") and c.state.mode == "limited"
    c.key("space")
    c.key("t")
    t0, y0 = c.state.time, c.state.yaw
    c.tick(0.1)
    assert c.state.time == pytest.approx(t0 + 0.1) and not same_angle(c.state.yaw, y0)
    c.key("right")
    c.key("r")
    assert (c.state.yaw, c.state.pitch, c.state.roll, c.state.mode, c.state.playing) == (0, 0, 0, "smooth", False)
    c.key("s")
    c.key("escape")
    assert c.pop_events() == ["screenshot", "quit"]
    assert not c.key("f7")


# ---- the renderer's draw lists (the order it actually draws, no GL needed) -------------------

def test_renderer_draw_lists_order_opaque_near_first_translucent_far_first():
    from toon25d.file_format import part_table as pt
    from toon25d.runtime.renderer import OPAQUE_ALPHA, draw_lists

    # Six parts: z and alpha chosen so every rule shows: a tie in z (parts 1 and 4), a hidden part
    # (5), alpha just under the opaque threshold (3).
    z = [0.3, 0.1, 0.5, 0.2, 0.1, 0.0]
    alpha = [1.0, 1.0, 0.5, OPAQUE_ALPHA - 1e-4, 1.0, 0.0]
    values = np.zeros((6, pt.row_width(0)), dtype=np.float32)
    values[:, pt.Z], values[:, pt.A] = z, alpha
    opaque, translucent = draw_lists(values, hidden_alpha=0.5 / 255)
    # Opaque nearest first; of the tied 1 and 4, the later part (4) is nearer, so it comes first.
    assert opaque.tolist() == [0, 4, 1]
    # Translucent farthest first; the hidden part is not drawn at all.
    assert translucent.tolist() == [3, 2]


def test_renderer_draw_lists_agree_with_the_frame_and_the_solver():
    """The renderer's lists, put together far to near, are `Frame.draw_order` (which the solver's depth
    order test pins) on real frames of a sample with translucent parts."""
    from toon25d.runtime.renderer import draw_lists

    ch = load_character(sample_glb("cat"))
    player = Player(ch)
    rng = np.random.default_rng(3)
    for yaw, pitch in rng.uniform([-180, -90], [180, 90], (60, 2)):
        f = player.update(yaw, pitch, 0.0)
        opaque, translucent = draw_lists(f.values, ch.hidden_alpha)
        drawn = set(opaque.tolist()) | set(translucent.tolist())
        assert drawn == set(f.draw_order().tolist())
        z = f.values[:, 2]
        assert np.all(np.diff(z[translucent]) >= 0) and np.all(np.diff(z[opaque]) <= 0)
