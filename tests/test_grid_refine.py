"""The exporter's refined grid: extra nodes where smooth mode needs them, limited mode untouched."""
import numpy as np
import pytest

from toon25d.core import model_precompute
from toon25d.exporter import ExportOptions
from toon25d.exporter.bake import BakeOptions, bake
from toon25d.exporter.export import export_bytes
from toon25d.exporter.grid_refine import RefineOptions, _second_differences, refine_grid
from toon25d.exporter.view_grid import GridOptionError, GridOptions, view_grid
from toon25d.file_format.grid_axis import ArrayAxis as Axis

from glb_compare import assert_same_character
from sample_files import sample_model as _model


def test_a_refined_axis_keeps_the_coarse_nodes_and_snaps_to_them_only():
    yaw = Axis("yaw", -180.0, 10.0, 36, True).refined([35.0, 42.5, 175.0])
    assert yaw.count == 39 and yaw.coarse_count == 36
    assert yaw.as_json()["values"][:1] == [-180.0] and 42.5 in yaw.as_json()["values"]
    v = yaw.values
    # Limited mode: the nearest multiple of 10 (ties up, like the runtimes' floor(f + 0.5)), never an extra node.
    for angle, expect in ((42.5, 40.0), (44.9, 40.0), (45.0, 50.0), (-45.0, -40.0), (45.1, 50.0), (176.0, 180.0 - 360.0),
                          (-184.0, -180.0)):
        assert v[yaw.nearest(angle)] == expect, angle
    # Smooth mode: linear inside each interval, weight 1 on a node, the last interval wraps to start + 360.
    i0, i1, t = yaw.neighbours(np.array([38.75, 42.5, 177.5, -180.0]))
    assert (v[i0[0]], v[i1[0]], t[0]) == (35.0, 40.0, 0.75)
    assert v[i0[1]] == 42.5 and t[1] == 0.0
    assert (v[i0[2]], i1[2], t[2]) == (175.0, 0, 0.5)
    assert i0[3] == 0 and t[3] == 0.0


def test_a_uniform_axis_blends_as_before():
    """No extra nodes: the arithmetic of the runtime contract, start + i * step (the same floats)."""
    axis = Axis("pitch", -90.0, 10.0, 19, False)
    angles = np.random.default_rng(4).uniform(-95, 95, 200)
    i0, i1, t = axis.neighbours(angles)
    f = (angles - axis.start) / axis.step
    inside = (f >= 0) & (f < 18)
    assert np.array_equal(t[inside], (f - np.floor(f))[inside])
    assert np.all(t[~inside] == 0.0) and np.all(i0[angles < -90] == 0) and np.all(i0[angles >= 90] == 18)


def test_refined_pitch_axis_interpolates_the_node_angles():
    """Seeded random angles: the weights of the two cells blend their angles back to the angle."""
    axis = Axis("pitch", -90.0, 10.0, 19, False).refined([-85.0, -87.5, 5.0, 2.5, 62.5])
    a = np.random.default_rng(5).uniform(-90, 90, 500)
    i0, i1, t = axis.neighbours(a)
    v = axis.values
    np.testing.assert_allclose((1 - t) * v[i0] + t * v[i1], a, atol=1e-12)  # float rounding of t only
    assert np.all((t >= 0) & (t <= 1))


def test_extra_nodes_out_of_range_are_refused():
    with pytest.raises(GridOptionError, match="extra_pitch angles must be numbers strictly between -90 and 90"):
        GridOptions(extra_pitch=(95.0,))
    with pytest.raises(ValueError, match="grid_refine: p95_error must be a fraction"):
        RefineOptions(p95_error=0.0)


def test_second_differences_are_exact_on_a_parabola():
    """f = x^2 has f'' = 2 everywhere: the divided second difference is exact on uneven nodes."""
    x = np.array([-90.0, -80.0, -75.0, -72.5, -60.0, 0.0, 10.0])
    d = _second_differences((x ** 2)[:, None], x, 0, False)[:, 0]
    np.testing.assert_allclose(d[1:-1], 2.0, rtol=1e-12)
    assert d[0] == 0.0 and d[-1] == 0.0  # no neighbour beyond a non-wrapping end
    # Wrapping: sin(x) over a full turn, its second derivative -sin(x) (in degrees^-2) within h^2/12.
    y = np.arange(-180.0, 180.0, 5.0)
    k = np.pi / 180
    d = _second_differences(np.sin(k * y)[:, None], y, 0, True)[:, 0]
    np.testing.assert_allclose(d, -k * k * np.sin(k * y), atol=k ** 4 * 25 / 12)


def test_the_cat_needs_the_refinement_and_gets_it():
    """The coarse 10-degree grid misses the bar on the cat (its tail curls 341 degrees within ~30 of
    yaw); the refined grid meets it on the same seeded views."""
    model = _model("cat")
    solver = model_precompute(model)
    grid = view_grid(model)
    key_turns = [np.round(solver.key_turns(i), 9) for i in range(len(model.parts))]
    coarse = refine_grid(solver, grid, key_turns, model.height, 0.5 / 255, RefineOptions(enabled=False))
    assert coarse.extra_yaw == () and coarse.max_error > 0.05
    fine = refine_grid(solver, grid, key_turns, model.height, 0.5 / 255)
    assert fine.extra_yaw and fine.max_error <= RefineOptions().max_error and fine.p95_error <= RefineOptions().p95_error
    # Every extra node halves an interval, at most `levels` times: a multiple of 10 / 2^levels, off the
    # coarse nodes.
    finest = 10.0 / 2 ** RefineOptions().levels
    for a in fine.extra_yaw + fine.extra_pitch:
        assert (a / finest).is_integer() and not (a / 10.0).is_integer()
    assert 0 < fine.rounds <= RefineOptions().rounds


def test_the_refined_bake_is_the_bake_of_its_nodes():
    """The bake reuses the refinement's node solutions: the file is the file of the same extra nodes
    given explicitly, without refinement (the solver run afresh at every cell). The two solve the
    same cells in other chunks, so another BLAS may round a few values to the neighbouring float32:
    the same character within float32 rounding, not the same bytes (glb_compare says why)."""
    model = _model("chick")
    refined = bake(model)
    assert refined.grid.yaw.nodes is not None
    g = refined.options.grid
    explicit = BakeOptions(grid=GridOptions(extra_yaw=g.extra_yaw, extra_pitch=g.extra_pitch),
                           refine=RefineOptions(enabled=False))
    a, _ = export_bytes(model, ExportOptions(bake=BakeOptions()))
    b, _ = export_bytes(model, ExportOptions(bake=explicit))
    assert_same_character(a, b)


def test_a_model_that_needs_no_refinement_keeps_the_coarse_grid():
    """The ghost's parts only roll (exact under the contract's in-plane blend): no extra node."""
    model = _model("ghost")
    b = bake(model, BakeOptions(grid=GridOptions(roll="off")))
    assert b.grid.yaw.nodes is None and b.grid.pitch.nodes is None and b.grid.count == 684
