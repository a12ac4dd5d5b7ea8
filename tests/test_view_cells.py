"""view_cells on refined axes (format page 2.2, 2.3; "values" on a grid axis): hand-built axes checked
against the format's rules, uniform axes against the old arithmetic, and a round trip through the exporter.

A refined axis lists its cells' angles: every coarse node ``start + m * step`` and extra nodes between
them. Smooth mode interpolates between neighbouring values (the last interval of a wrapping axis ends
at ``start + 360``, cell 0); limited mode snaps to coarse nodes only.
"""
import math
import os
import random

import pytest

from sample_files import SAMPLES
from toon25d.file_format.angles import wrap180
from toon25d.file_format.grid_axis import ScalarAxis as Axis, coarse_nodes
from toon25d.runtime import Player, load_character
from toon25d.runtime.view_cells import GridAxes

COARSE_YAW = [-180.0 + 10.0 * m for m in range(36)]
COARSE_PITCH = [-90.0 + 10.0 * m for m in range(19)]
# Extra nodes: one in the wrapping interval (172.5 .. 180 = cell 0), a run of halvings (35, 42.5),
# one near the start, and pitch nodes at and between coarse ones.
YAW_VALUES = sorted(COARSE_YAW + [-177.5, -125.0, 35.0, 42.5, 45.0, 172.5])
PITCH_VALUES = sorted(COARSE_PITCH + [-45.0, 5.0, 87.5])
YAW = Axis(-180.0, 10.0, len(YAW_VALUES), True, tuple(YAW_VALUES))
PITCH = Axis(-90.0, 10.0, len(PITCH_VALUES), False, tuple(PITCH_VALUES))
ROLL_VALUES = sorted([-180.0 + 30.0 * m for m in range(12)] + [-15.0, 100.0, 165.0])
ROLL = Axis(-180.0, 30.0, len(ROLL_VALUES), True, tuple(ROLL_VALUES))
IN_PLANE = GridAxes(YAW, PITCH, Axis(0.0, 10.0, 1, False), "inPlane")
BAKED = GridAxes(YAW, PITCH, ROLL, "baked")


def weights(pairs):
    """The (index, weight) pairs as {index: total weight}, zero weights dropped."""
    out = {}
    for i, w in pairs:
        if w != 0.0:
            out[i] = out.get(i, 0.0) + w
    return out


# ---- the old uniform arithmetic, copied from view_cells before "values" ---------------------------

def old_value(a, i):
    return a.start + i * a.step


def old_nearest(a, angle):
    i = math.floor((angle - a.start) / a.step + 0.5)
    return i % a.count if a.wrap else min(max(i, 0), a.count - 1)


def old_neighbours(a, angle):
    f = (angle - a.start) / a.step
    i0 = math.floor(f)
    t = f - i0
    if a.wrap:
        return (i0 % a.count, 1.0 - t), ((i0 + 1) % a.count, t)
    if i0 < 0:
        return (0, 1.0), (0, 0.0)
    if i0 >= a.count - 1:
        return (a.count - 1, 1.0), (a.count - 1, 0.0)
    return (i0, 1.0 - t), (i0 + 1, t)


UNIFORM = [Axis(-180.0, 10.0, 36, True), Axis(-90.0, 10.0, 19, False), Axis(-180, 30, 12, True),
           Axis(0.0, 10.0, 1, False), Axis(-90.0, 5.0, 37, False), Axis(-180.0, 7.5, 48, True)]


def test_uniform_axes_give_exactly_the_old_results():
    """No "values": the old arithmetic, bit for bit (a uniform file plays as before)."""
    rng = random.Random(12)
    angles = [rng.uniform(-720.0, 720.0) for _ in range(2000)]
    angles += [-180.0, 180.0, -90.0, 90.0, 0.0, 175.0, -175.0, 5.0, -5.0, 1e-300, -1e-17, 359.99999999999994]
    for a in UNIFORM:
        assert a.values is None and a.coarse is None
        for i in range(a.count):
            assert a.value(i) == old_value(a, i)
        for x in angles:
            assert a.nearest(x) == old_nearest(a, x), (a, x)
            assert a.neighbours(x) == old_neighbours(a, x), (a, x)  # == on floats: the same bits
    grid = GridAxes(UNIFORM[0], UNIFORM[1], UNIFORM[2], "baked")
    for _ in range(200):
        y, p, r = rng.uniform(-180, 180), rng.uniform(-90, 90), rng.uniform(-180, 180)
        want = [((iy * 19 + ip) * 12 + ir, wy * wp * wr) for iy, wy in old_neighbours(UNIFORM[0], y)
                for ip, wp in old_neighbours(UNIFORM[1], p) for ir, wr in old_neighbours(UNIFORM[2], r)]
        assert grid.smooth(y, p, r) == want
        k = (old_nearest(UNIFORM[0], y) * 19 + old_nearest(UNIFORM[1], p)) * 12 + old_nearest(UNIFORM[2], r)
        assert grid.limited(y, p, r) == [(k, 1.0)]


def test_values_are_the_cells_angles():
    assert [YAW.value(i) for i in range(YAW.count)] == YAW_VALUES
    assert [PITCH.value(i) for i in range(PITCH.count)] == PITCH_VALUES
    assert [YAW.value(i) for i in YAW.coarse] == COARSE_YAW
    assert [PITCH.value(i) for i in PITCH.coarse] == COARSE_PITCH
    # Cell order unchanged (yaw, pitch, roll; roll fastest), over the refined counts.
    k = BAKED.index(YAW_VALUES.index(42.5), PITCH_VALUES.index(5.0), ROLL_VALUES.index(100.0))
    assert BAKED.cell_angles(k) == (42.5, 5.0, 100.0)
    assert BAKED.count == len(YAW_VALUES) * len(PITCH_VALUES) * len(ROLL_VALUES)


@pytest.mark.parametrize("axis", [YAW, PITCH, ROLL], ids=["yaw", "pitch", "roll"])
def test_a_view_on_a_node_reads_that_cell_alone(axis):
    for i in range(axis.count):
        assert weights(axis.neighbours(axis.value(i))) == {i: 1.0}, i
        if axis.wrap:  # the same angle a turn away
            assert weights(axis.neighbours(axis.value(i) + 360.0)) == {i: 1.0}, i
            assert weights(axis.neighbours(axis.value(i) - 720.0)) == {i: 1.0}, i


@pytest.mark.parametrize("axis", [YAW, PITCH, ROLL], ids=["yaw", "pitch", "roll"])
def test_t_is_linear_inside_an_interval(axis):
    ends = list(axis.values) + ([axis.start + 360.0] if axis.wrap else [])
    for i in range(len(ends) - 1):
        v0, v1 = ends[i], ends[i + 1]
        for u in (0.125, 0.25, 0.5, 0.75, 0.9):
            (i0, w0), (i1, w1) = axis.neighbours(v0 + u * (v1 - v0))
            assert (i0, i1) == (i, (i + 1) % axis.count)
            assert w1 == pytest.approx(u, abs=1e-12) and w0 + w1 == pytest.approx(1.0, abs=1e-15)


def test_the_wrapping_interval_runs_from_the_last_value_to_cell_0():
    last = YAW.count - 1
    assert YAW.value(last) == 172.5
    for angle in (176.0, 176.0 - 360.0, 176.0 + 720.0):  # the same view, however it is written
        (i0, w0), (i1, w1) = YAW.neighbours(angle)
        assert (i0, i1) == (last, 0)
        assert w1 == pytest.approx((176.0 - 172.5) / 7.5, abs=1e-12)
    assert weights(YAW.neighbours(180.0)) == {0: 1.0}
    assert weights(YAW.neighbours(-180.0)) == {0: 1.0}
    # Just under a turn after the start: the top of the last interval, by rounding or not.
    for angle in (180.0 - 1e-13, -180.0 - 1e-14, 540.0 - 1e-13):
        cells = weights(YAW.neighbours(angle))
        assert set(cells) <= {last, 0} and cells.get(0, 0.0) == pytest.approx(1.0, abs=1e-12)


def test_a_non_wrapping_axis_clamps_at_its_ends():
    assert PITCH.neighbours(-90.0) == ((0, 1.0), (0, 0.0))
    assert PITCH.neighbours(-120.0) == ((0, 1.0), (0, 0.0))
    assert PITCH.neighbours(90.0) == ((PITCH.count - 1, 1.0), (PITCH.count - 1, 0.0))
    assert PITCH.neighbours(400.0) == ((PITCH.count - 1, 1.0), (PITCH.count - 1, 0.0))
    (i0, w0), (i1, w1) = PITCH.neighbours(88.75)  # between the extra node 87.5 and the end
    assert PITCH.value(i0) == 87.5 and i1 == PITCH.count - 1 and w1 == pytest.approx(0.5)


def test_limited_mode_snaps_to_coarse_multiples_only():
    """Never to an extra node: nearest is the coarse node floor((a - start) / step + 0.5), wrapped or clamped."""
    rng = random.Random(3)
    extras = {i for i in range(YAW.count)} - set(YAW.coarse)
    for angle in [rng.uniform(-540.0, 540.0) for _ in range(3000)] + YAW_VALUES:
        i = YAW.nearest(angle)
        assert i not in extras
        m = math.floor((angle + 180.0) / 10.0 + 0.5) % 36
        assert YAW.value(i) == COARSE_YAW[m]
        assert abs(wrap180(YAW.value(i) - angle)) <= 5.0 + 1e-9
    # On an extra node: the coarse node it rounds to (a tie rounds up, as on a uniform axis).
    assert YAW.value(YAW.nearest(42.5)) == 40.0
    assert YAW.value(YAW.nearest(35.0)) == 40.0
    assert YAW.value(YAW.nearest(172.5)) == 170.0
    assert YAW.value(YAW.nearest(176.0)) == -180.0  # wraps
    assert PITCH.value(PITCH.nearest(87.5)) == 90.0
    assert PITCH.value(PITCH.nearest(5.0)) == 10.0
    assert PITCH.nearest(-400.0) == 0 and PITCH.nearest(400.0) == PITCH.count - 1
    assert PITCH.value(PITCH.nearest(-46.0)) == -50.0
    for p in (rng.uniform(-120.0, 120.0) for _ in range(1000)):
        assert PITCH.value(PITCH.nearest(p)) == COARSE_PITCH[min(max(math.floor((p + 90.0) / 10.0 + 0.5), 0), 18)]
    # The grid's limited mode: one cell at coarse angles.
    (k, w), = BAKED.limited(41.0, 6.0, 101.0)
    assert w == 1.0 and BAKED.cell_angles(k) == (40.0, 10.0, 90.0)
    (k, w), = IN_PLANE.limited(-176.0, 88.0, 33.0)
    assert IN_PLANE.cell_angles(k) == (-180.0, 90.0, 0.0)


def test_random_views_blend_back_to_themselves():
    """Seeded: weights >= 0 summing to 1, and sum of w * angle (the wrap unrolled) is the view, per axis."""
    rng = random.Random(2024)
    for grid in (IN_PLANE, BAKED):
        for _ in range(3000):
            y, p, r = rng.uniform(-540.0, 540.0), rng.uniform(-90.0, 90.0), rng.uniform(-540.0, 540.0)
            cells = grid.smooth(y, p, r)
            assert len(cells) == (8 if grid is BAKED else 4)
            assert min(w for _, w in cells) >= -1e-15
            assert sum(w for _, w in cells) == pytest.approx(1.0, abs=1e-12)
            angles = [grid.cell_angles(k) for k, _ in cells]
            # The neighbouring cells lie within one interval of the view: unroll each to the view's turn.
            yaw = sum(w * (y + wrap180(a[0] - y)) for (_, w), a in zip(cells, angles))
            pitch = sum(w * a[1] for (_, w), a in zip(cells, angles))
            assert yaw == pytest.approx(y, abs=1e-9) and pitch == pytest.approx(p, abs=1e-9)
            if grid is BAKED:
                roll = sum(w * (r + wrap180(a[2] - r)) for (_, w), a in zip(cells, angles))
                assert roll == pytest.approx(r, abs=1e-9)


# ---- the rules, for code that builds an Axis (the loader's located errors: test_runtime_loader) ------

BAD = [
    ("wrong length", (-180.0, 10.0, 37, True, COARSE_YAW), "36 values for 37 cells"),
    ("first is not start", (-180.0, 10.0, 37, True, [-181.0] + COARSE_YAW), "values[0] is -181, but the axis starts"),
    ("not increasing", (-180.0, 10.0, 36, True, COARSE_YAW[:3] + [COARSE_YAW[4], COARSE_YAW[3]] + COARSE_YAW[5:]),
     "values must increase: values[4] = -150 after -140"),
    ("repeated value", (-180.0, 10.0, 37, True, sorted(COARSE_YAW + [0.0])), "values must increase: values[19] = 0 after 0"),
    ("last at start + 360", (-180.0, 10.0, 37, True, COARSE_YAW + [180.0]), "must stay under start + 360 = 180"),
    ("coarse node missing", (-180.0, 10.0, 36, True, [v if v != 40.0 else 41.0 for v in COARSE_YAW]),
     "the coarse node 40 (start + 22 x 10) is not one of the values"),
    ("coarse steps do not cover 360", (-180.0, 10.5, 36, True, COARSE_YAW), "34 coarse steps x 10.5 do not"),
    ("last is not a coarse node", (-90.0, 10.0, 19, False, COARSE_PITCH[:-1] + [89.0]), "the last value 89 is not a coarse"),
    ("past the coarse nodes", (-90.0, 10.0, 3, False, [-90.0, -80.0, 1e308]), "is past the 3 coarse nodes"),
    ("no cells", (0.0, 10.0, 0, False, []), "0 values for 0 cells"),
]


@pytest.mark.parametrize("args, message", [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_values_that_break_a_rule_are_refused(args, message):
    with pytest.raises(ValueError) as e:
        Axis(*args[:4], tuple(args[4]))
    assert message in str(e.value)


def test_coarse_nodes_within_the_tolerance():
    """A coarse node written with rounding (1e-7 off) is found; the nearer of two close values is it."""
    values = list(COARSE_PITCH)
    values[5] = -40.0 + 1e-7
    assert coarse_nodes(-90.0, 10.0, 19, False, values)[5] == 5
    values = sorted(COARSE_PITCH + [-40.0 + 8e-7])
    assert coarse_nodes(-90.0, 10.0, 20, False, values)[5] == 5
    values = sorted(COARSE_PITCH[:5] + [-40.0 - 9e-7, -40.0 + 2e-7] + COARSE_PITCH[6:])
    assert coarse_nodes(-90.0, 10.0, 20, False, values)[5] == 6


def test_a_refined_axis_that_lists_only_the_coarse_nodes_plays_like_the_uniform_one():
    refined = Axis(-180.0, 10.0, 36, True, tuple(COARSE_YAW))
    uniform = Axis(-180.0, 10.0, 36, True)
    rng = random.Random(5)
    for angle in [rng.uniform(-400.0, 400.0) for _ in range(500)]:
        assert refined.nearest(angle) == uniform.nearest(angle)
        (a0, u0), (a1, u1) = refined.neighbours(angle)
        (b0, v0), (b1, v1) = uniform.neighbours(angle)
        assert (a0, a1) == (b0, b1) and u1 == pytest.approx(v1, abs=1e-9)


# ---- through the exporter and the loader ------------------------------------------------------------

EXTRA_YAW, EXTRA_PITCH = (35.0, 42.5, -125.0), (-45.0, 5.0)


def test_a_refined_export_plays_its_extra_nodes_in_smooth_mode_only(tmp_path):
    """The chick with extra nodes (refinement off, so only these): the values come back; at every cell,
    limited mode at a coarse cell's angles reads that cell, smooth mode at any cell's angles reads it alone."""
    from toon25d.exporter import ExportOptions, export_model
    from toon25d.exporter.bake import BakeOptions
    from toon25d.exporter.grid_refine import RefineOptions
    from toon25d.exporter.view_grid import GridOptions

    path = tmp_path / "chick_refined.glb"
    export_model(os.path.join(SAMPLES, "chick.toon.json"), path, ExportOptions(bake=BakeOptions(
        grid=GridOptions(extra_yaw=EXTRA_YAW, extra_pitch=EXTRA_PITCH), refine=RefineOptions(enabled=False))))
    ch = load_character(path)
    grid = ch.grid
    assert grid.yaw.values == tuple(sorted(COARSE_YAW + list(EXTRA_YAW)))
    assert grid.pitch.values == tuple(sorted(COARSE_PITCH + list(EXTRA_PITCH)))
    assert grid.roll.values is None and grid.roll_mode == "inPlane"
    assert ch.cell_count == grid.count == 39 * 21
    assert ch.extension["axes"]["yaw"]["values"] == list(grid.yaw.values)
    player = Player(ch)
    coarse = {grid.index(iy, ip) for iy in grid.yaw.coarse for ip in grid.pitch.coarse}
    assert len(coarse) == 36 * 19
    checked = 0
    for k in range(grid.count):
        yaw, pitch, roll = grid.cell_angles(k)
        if abs(pitch) == 90.0:
            continue  # at the poles yaw folds into roll (canonical angles): no one cell to expect
        if k in coarse:
            assert player.update(yaw, pitch, roll, mode="limited").cells == [(k, 1.0)], k
        else:  # an extra node: limited mode reads the coarse cell it rounds to
            (got, _), = player.update(yaw, pitch, roll, mode="limited").cells
            assert got in coarse
        # (The player takes canonical angles, through a rotation: a cell's angles come back 1e-14 off.)
        cells = {i: w for i, w in weights(player.update(yaw, pitch, roll, mode="smooth").cells).items() if w > 1e-12}
        assert cells == pytest.approx({k: 1.0}, abs=1e-12), k
        checked += 1
    assert checked == 39 * 19
