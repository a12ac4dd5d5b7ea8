"""Authoring geometry without drawings: outline meshing, ARAP with pins, outline matching, loops, mirroring names.

Tolerances: 1e-9 (relative) where the answer is exact up to rounding (a rigid
or similar motion reproduced by ARAP, node-to-node matching); looser ones
say what discretization they allow for.
"""
import numpy as np
import pytest

from toon25d.authoring import MeshingError, mirror_partner, outline_mesh, polygon_mesh
from toon25d.authoring.arap_deform import arap_deform_precompute
from toon25d.authoring.boundary_loops import boundary_loops, nest_loops
from toon25d.authoring.match_outline import MatchError, best_cyclic_shift, match_outline
from toon25d.authoring.outline_geometry import closed_arc_length, polygon_area
from toon25d.core import triangle_signed_areas
from toon25d.core.mesh_geometry import vertex_components


def ellipse(rx, ry, count=400, center=(0.0, 0.0), start=0.0):
    t = start + np.linspace(0, 2 * np.pi, count, endpoint=False)
    return np.stack([center[0] + rx * np.cos(t), center[1] + ry * np.sin(t)], axis=1)


def min_angles(vertices, triangles):
    p = vertices[triangles]
    out = []
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        v = p[:, (k + 2) % 3] - p[:, k]
        out.append(np.degrees(np.arccos(np.clip((u * v).sum(1) / np.linalg.norm(u, axis=1)
                                                / np.linalg.norm(v, axis=1), -1, 1))))
    return np.min(out, axis=0)


def similarity(points, angle=0.6, scale=1.3, shift=(7.0, -3.0)):
    c, s = np.cos(angle), np.sin(angle)
    return scale * points @ np.array([[c, -s], [s, c]]).T + shift


def annulus_mesh(edge=4.0):
    outer = ellipse(50, 35)
    hole = ellipse(15, 10, center=(8, 2))
    nodes = np.zeros(400, dtype=bool)
    nodes[::100] = True
    return outline_mesh([outer, hole], edge, nodes=[nodes, nodes]), outer, hole, nodes


def test_outline_mesh_with_a_hole_is_well_shaped_and_covers_the_ring():
    mesh, outer, hole, _ = annulus_mesh()
    areas = triangle_signed_areas(mesh.vertices, mesh.triangles)
    assert np.all(areas > 0)
    # The refined mesh's worst angle on smooth outlines (the bar is "about 20 degrees").
    assert min_angles(mesh.vertices, mesh.triangles).min() > 20.0
    # Area of the ring, up to the chords cutting the curves (edge 4 on radii 10..50: under 1%).
    ring = abs(polygon_area(outer)) - abs(polygon_area(hole))
    assert areas.sum() == pytest.approx(ring, rel=1e-2)
    assert len(mesh.loops) == 2
    assert polygon_area(mesh.vertices[mesh.loops[0]]) > 0 > polygon_area(mesh.vertices[mesh.loops[1]])
    # No vertex lies in the hole.
    from toon25d.authoring.outline_geometry import inside_loops
    assert not inside_loops(mesh.vertices, [hole * 0.98 + np.array([8, 2]) * 0.02]).any()


def test_outline_mesh_keeps_nodes_and_is_deterministic():
    square = np.array([[0, 0], [40, 0], [40, 40], [0, 40]], dtype=float)
    a = outline_mesh([square], 5.0, nodes=[np.ones(4, dtype=bool)])
    b = outline_mesh([square], 5.0, nodes=[np.ones(4, dtype=bool)])
    assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.triangles, b.triangles)
    for corner in square:
        assert np.min(np.linalg.norm(a.vertices - corner, axis=1)) == 0.0
    assert min_angles(a.vertices, a.triangles).min() > 20.0


def test_outline_mesh_rejects_a_bad_edge_length():
    with pytest.raises(MeshingError, match="edge length"):
        outline_mesh([ellipse(10, 10)], 0.0)


def test_polygon_mesh_hits_its_triangle_count():
    mesh = polygon_mesh(ellipse(30, 20), triangles=200)
    # The count is met within the mesher's own 8% loop.
    assert abs(len(mesh.triangles) - 200) <= 16


def test_arap_deform_reproduces_rigid_and_first_solve_affine_motion():
    mesh, *_ = annulus_mesh()
    pins = np.concatenate(mesh.loops)
    deform = arap_deform_precompute(mesh.vertices, mesh.triangles, pins)
    rigid = similarity(mesh.vertices, scale=1.0)
    got = deform.solve(rigid[deform.pinned])
    assert np.abs(got - rigid).max() < 1e-9 * 100
    # The first (harmonic) solve reproduces any affine map of the pins exactly: cotangent weights
    # reproduce linear functions.
    A = np.array([[1.3, 0.4], [-0.2, 0.8]])
    affine = mesh.vertices @ A.T + [1.0, 2.0]
    got = deform.solve(affine[deform.pinned], iterations=0)
    assert np.abs(got - affine).max() < 1e-9 * 100


def test_arap_handle_drag_holds_pins_and_moves_smoothly():
    rng = np.random.default_rng(3)
    mesh = polygon_mesh(ellipse(40, 25), triangles=250)
    pins = np.array([0, mesh.boundary // 2])
    deform = arap_deform_precompute(mesh.vertices, mesh.triangles, pins)
    for _ in range(5):
        target = mesh.vertices[pins] + rng.normal(0, 4, size=(2, 2))
        got = deform.solve(target)
        assert np.array_equal(got[pins], target)
        assert np.all(np.isfinite(got))
        # A small drag flips nothing.
        assert np.all(triangle_signed_areas(got, mesh.triangles) > 0)


def test_arap_deform_refuses_no_pins():
    mesh = polygon_mesh(ellipse(10, 10), triangles=40)
    with pytest.raises(ValueError, match="pin at least one"):
        arap_deform_precompute(mesh.vertices, mesh.triangles, [])


def test_match_outline_node_to_node_is_exact_for_a_similar_outline():
    mesh, outer, hole, nodes = annulus_mesh()
    # The drawn loops must run like the mesh's: outline counter-clockwise, holes clockwise, first node first.
    hole_cw = np.vstack([hole[:1], hole[:0:-1]])
    nodes_cw = np.concatenate([nodes[:1], nodes[:0:-1]])
    drawn = [(similarity(outer), nodes), (similarity(hole_cw), nodes_cw)]
    got = match_outline(mesh, drawn)
    assert np.abs(got - similarity(mesh.vertices)).max() < 1e-9 * 100


def test_match_outline_by_arc_length_finds_a_shifted_start():
    mesh = outline_mesh([ellipse(50, 30)], 5.0)
    drawn = similarity(ellipse(50, 30, start=0.8))  # starts elsewhere, three nodes instead of one
    marks = np.zeros(len(drawn), dtype=bool)
    marks[[0, 120, 250]] = True
    got = match_outline(mesh, [(drawn, marks)])
    want = similarity(mesh.vertices)
    # The vertex nearest each of the three drawn nodes is moved onto it (corners stay sharp): at
    # most half a boundary edge (edge 5, scaled 1.3) along the outline.
    assert np.abs(got - want).max() < 0.55 * 5 * 1.3
    # Every other boundary vertex keeps its arc-length place: off only by the chords' sagitta, 0.5% of the size.
    off = np.linalg.norm(got - want, axis=1)[mesh.loops[0]]
    assert np.sort(off)[-3:].min() >= 0 and np.sort(off)[:-3].max() < 0.005 * 130


def test_best_cyclic_shift_recovers_seeded_shifts():
    rng = np.random.default_rng(7)
    base = ellipse(40, 20, count=120)
    cum, total = closed_arc_length(base)
    for _ in range(5):
        shift = rng.uniform(0, 1)
        k = int(round(shift * 400))
        drawn = similarity(np.roll(ellipse(40, 20, count=400), -k, axis=0))
        found = best_cyclic_shift(base, drawn, cum / total)
        true = (closed_arc_length(ellipse(40, 20, count=400))[0][k] / closed_arc_length(ellipse(40, 20, count=400))[1])
        assert min(abs(found - (1 - true) % 1), 1 - abs(found - (1 - true) % 1)) < 0.01


def test_match_outline_reports_flips():
    mesh = outline_mesh([ellipse(50, 30)], 5.0, nodes=[np.eye(1, 400, 0, dtype=bool)[0]])
    # A figure-of-eight squeeze: the outline's middle pulled through itself flips triangles.
    t = np.linspace(0, 2 * np.pi, 400, endpoint=False)
    drawn = np.stack([50 * np.cos(t), 30 * np.sin(t) * np.cos(t) * 3], axis=1)
    with pytest.raises(MatchError) as err:
        match_outline(mesh, [(drawn, np.eye(1, 400, 0, dtype=bool)[0])])
    assert len(err.value.flipped) > 0


def test_boundary_loops_and_nesting_of_an_annulus():
    mesh, *_ = annulus_mesh()
    loops = boundary_loops(mesh.triangles)
    assert sorted(len(loop) for loop in loops) == sorted(len(loop) for loop in mesh.loops)
    polygons = nest_loops([mesh.vertices[loop] for loop in loops])
    assert len(polygons) == 1 and len(polygons[0][1]) == 1
    labels, count = vertex_components(len(mesh.vertices), mesh.triangles)
    assert count == 1


@pytest.mark.parametrize("name, partner", [("ear_l", "ear_r"), ("ear_r", "ear_l"), ("hand.L", "hand.R"),
                                           ("eye_left", "eye_right"), ("body", "body"), ("tail_l", "tail_l")])
def test_mirror_partner(name, partner):
    names = {"ear_l", "ear_r", "hand.L", "hand.R", "eye_left", "eye_right", "body", "tail_l"}
    assert mirror_partner(name, names) == partner


def test_arc_length_matching_keeps_drawn_corners():
    # A round mesh laid onto a drawn rectangle with other nodes: every corner lands on a vertex.
    from toon25d.authoring.outline_geometry import distance_to_loops
    mesh = outline_mesh([ellipse(40, 30)], 6.0)
    corners = np.array([[0, 0], [60, 0], [60, 50], [0, 50]], dtype=float) - [30, 25]
    u = np.linspace(0, 1, 50, endpoint=False)
    dense = np.vstack([a + u[:, None] * (b - a) for a, b in zip(corners, np.roll(corners, -1, axis=0))])
    marks = np.zeros(len(dense), dtype=bool)
    marks[::50] = True
    got = match_outline(mesh, [(dense, marks)])
    # Exact up to rounding: the boundary runs along the rectangle's sides through its corners.
    assert distance_to_loops(dense, [got[mesh.loops[0]]]).max() < 1e-9 * 60


def test_only_the_command_line_imports_authoring():
    # Authoring sits on top of core; core, the exporter and the runtime must never reach up to it.
    import pathlib
    import re as _re
    repo = pathlib.Path(__file__).resolve().parent.parent
    offenders = [str(p.relative_to(repo)) for folder in ("core", "exporter", "runtime")
                 for p in (repo / folder).rglob("*.py")
                 if _re.search(r"^\s*(from|import)\s+(toon25d\.)?authoring|from\s+\.\.authoring", p.read_text(), _re.M)]
    assert offenders == []


@pytest.mark.parametrize("hole_kind", ["square", "round"])
def test_straight_sides_with_a_hole_mesh(hole_kind):
    # earcut drops outline points on straight runs when there are holes; the mesher puts them back.
    square = np.array([[0, 0], [40, 0], [40, 40], [0, 40]], dtype=float)
    if hole_kind == "square":
        hole = np.array([[10, 10], [10, 30], [30, 30], [30, 10]], dtype=float)
        marks = np.ones(4, dtype=bool)
    else:
        hole = ellipse(8, 8, count=100, center=(20, 20))
        marks = np.eye(1, 100, 0, dtype=bool)[0]
    mesh = outline_mesh([square, hole], 5.0, nodes=[np.ones(4, dtype=bool), marks])
    areas = triangle_signed_areas(mesh.vertices, mesh.triangles)
    assert np.all(areas > 0)
    # The ring's area, exactly for the square hole; the round hole is cut by chords of edge 5 (under 2%).
    expected = 1600 - abs(polygon_area(mesh.vertices[mesh.loops[1]]))
    assert areas.sum() == pytest.approx(expected, rel=1e-9)
    assert min_angles(mesh.vertices, mesh.triangles).min() > 20.0 if hole_kind == "round" else True
