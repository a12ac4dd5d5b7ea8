"""Line art: strokes become strip meshes that turn and morph with their shapes (authoring/line_art.py).

Tolerances: strip geometry is exact arithmetic on a few points (1e-9 of the width); a strip's width
measured in an imported view is compared with the stroke width to 1% (the fill's matched boundary,
which the strip follows, is a polyline through the drawn curve).
"""
import numpy as np
import pytest

from test_authoring_svg import blob, layer, problems_of, svg
from toon25d.authoring import ImportOptions, import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.authoring.line_art import (MAX_LINE_SAMPLES, cap_vertex_count, line_mesh, line_plan, line_vertices,
                                        resample_line, view_line_vertices)
from toon25d.core import model_precompute, triangle_signed_areas

SQUARE = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])


def test_a_square_outline_is_the_ring_between_its_offsets():
    vertices, triangles, _ = line_mesh([SQUARE], True, 2.0)
    areas = triangle_signed_areas(vertices, triangles)
    assert np.all(areas > 0)
    # Miter joins at right angles: the ring between the squares [-1, 11] and [1, 9]: 144 - 64.
    assert areas.sum() == pytest.approx(144.0 - 64.0, rel=1e-12)
    assert np.allclose(np.sort(np.abs(vertices - 5.0).max(axis=1)), [4.0] * 4 + [6.0] * 4)


def test_miter_limit_and_round_joins_cut_the_corner():
    # A right angle's miter ratio is sqrt(2): a limit under it bevels, as SVG says.
    for join, limit, corner in (("miter", 4.0, 1.0), ("miter", 1.2, 1.0 / np.sqrt(2)), ("round", 4.0, 1.0 / np.sqrt(2))):
        vertices, _, _ = line_mesh([SQUARE], True, 2.0, join=join, miter_limit=limit)
        outer = vertices[4]  # the outer vertex at the corner (0, 0)
        assert np.hypot(*outer) == pytest.approx(np.sqrt(2) * corner, rel=1e-9)


@pytest.mark.parametrize("cap,extra", [("butt", 0.0), ("square", 2 * 2.0), ("round", np.pi)])
def test_caps_add_their_area(cap, extra):
    line = np.array([[0.0, 0.0], [10.0, 0.0]])
    vertices, triangles, _ = line_mesh([line], False, 2.0, cap=cap)
    assert len(vertices) == 4 + 2 * cap_vertex_count(cap)
    areas = triangle_signed_areas(vertices, triangles)
    assert np.all(areas > 0)
    if cap == "round":
        # Two half discs as polygons of ROUND_CAP_SEGMENTS sides: within 3% of pi.
        assert areas.sum() - 20.0 == pytest.approx(extra, rel=0.03)
    else:
        assert areas.sum() == pytest.approx(20.0 + extra, rel=1e-12)


def test_a_hairpin_strip_does_not_fold_over():
    # A turn much tighter than the width: the inner offsets shrink until no triangle turns over.
    hairpin = np.array([[0.0, 0.0], [10.0, 0.0], [10.2, 0.3], [0.0, 0.6]])
    vertices, triangles, scale = line_mesh([hairpin], False, 2.0, cap="round")
    assert np.all(triangle_signed_areas(vertices, triangles) > 0)


def test_view_vertices_keep_a_strip_from_folding_where_the_base_did_not():
    straight = np.array([[0.0, 0.0], [5.0, 0.0], [10.0, 0.0]])
    vertices, triangles, scale = line_mesh([straight], False, 2.0)
    bent = np.array([[0.0, 0.0], [5.0, 0.0], [0.5, 0.4]])
    assert np.any(triangle_signed_areas(line_vertices([bent], False, 2.0), triangles) <= 0)
    fixed = view_line_vertices([bent], False, 2.0, triangles, scale=scale)
    assert np.all(triangle_signed_areas(fixed, triangles) > 0)


def test_resampling_goes_node_to_node_with_the_base_views_plan():
    rng = np.random.default_rng(4)
    for _ in range(20):
        m = int(rng.integers(3, 40))
        pts = np.cumsum(rng.normal(0, 1, (m, 2)), axis=0)
        nodes = rng.random(m) < 0.3
        nodes[0] = nodes[-1] = True
        plan = line_plan(pts, nodes, False, spacing=0.7)
        samples = resample_line(pts, nodes, False, plan)
        assert len(samples) == plan.sum() + 1
        # Every node is a sample, at the plan's place: the start of each span.
        starts = np.concatenate([[0], np.cumsum(plan)])
        assert np.allclose(samples[starts], pts[np.flatnonzero(nodes)])
    # A line of another node count is sampled evenly by arc length, to the same count.
    other = resample_line(np.array([[0.0, 0.0], [3.0, 0.0], [4.0, 0.0]]), np.array([True, False, True]), False,
                          np.array([2, 2, 2]))
    assert np.allclose(other[:, 0], np.linspace(0, 4, 7))
    assert line_plan(np.array([[0.0, 0.0], [1e6, 0.0]]), np.array([True, True]), False, 1.0).sum() < MAX_LINE_SAMPLES


def _stroked(front_stroke="stroke:#102030;stroke-width:3", side_stroke="stroke:#102030;stroke-width:3",
             mouth=True):
    k = 'style="fill:#3366cc;{}"'
    body_f = blob("body", 200, 220, 80, 110).replace('style="fill:#3366cc"', k.format(front_stroke))
    body_s = blob("body", 205, 220, 60, 110).replace('style="fill:#3366cc"', k.format(side_stroke))
    front, side = body_f, body_s
    if mouth:
        front += ('<path inkscape:label="mouth" id="m1" style="fill:none;stroke:#000000;stroke-width:4;'
                  'stroke-linecap:round" d="M 170,200 Q 200,230 230,200"/>')
        side += ('<path inkscape:label="mouth" id="m2" style="fill:none;stroke:#000000;stroke-width:4;'
                 'stroke-linecap:round" d="M 235,200 Q 250,215 262,202"/>')
    return svg(layer("front", front) + layer("right", side))


def _strip_width(vertices, n_side):
    """Mean distance from each left-side vertex to the nearest right-side vertex of a closed strip."""
    left, right = vertices[:n_side], vertices[n_side:2 * n_side]
    return float(np.mean(np.linalg.norm(left[:, None] - right[None], axis=2).min(axis=1)))


def test_a_stroked_shape_gets_an_outline_part_that_follows_it_in_every_view():
    result = import_drawing(_stroked(side_stroke="stroke:#ff0000;stroke-width:6"))
    model = result.model
    names = [p.name for p in model.parts]
    assert names == ["body", "body_outline", "mouth"]
    outline = model.parts[1]
    assert outline.line == {"of": "body", "width": 3.0, "join": "miter", "cap": "butt", "miter_limit": 4.0}
    views = {v.name: v for v in model.key_views}
    assert set(views) == {"front", "right", "left"}  # the left one mirrored from the right
    n = len(outline.vertices) // 2
    for name, width, color in (("front", 3.0, [0x10 / 255, 0x20 / 255, 0x30 / 255]), ("right", 6.0, [1, 0, 0])):
        view = views[name]
        assert _strip_width(view.shapes[1], n) == pytest.approx(width, rel=0.01)
        assert np.allclose(view.colors[1][:3], color)
        # Centred on the fill's boundary: the mean of each side pair is on the fill's outline.
        fill = view.shapes[0]
        centre = 0.5 * (view.shapes[1][:n] + view.shapes[1][n:2 * n])
        assert np.abs(np.linalg.norm(centre[:, None] - fill[None], axis=2).min(axis=1)).max() < 0.02 * width
    assert views["right"].line_widths[1] == 6.0 and np.isnan(views["front"].line_widths[0])
    # The same anchor as its fill in every view, so the same 3D anchor and depth: drawn just over it.
    sol = model_precompute(model).evaluate(np.stack([v.rotation for v in model.key_views]))
    assert np.allclose(sol.depths[:, 0], sol.depths[:, 1])
    for v in model.key_views:
        assert np.allclose(v.anchors[0], v.anchors[1])


def test_an_open_stroked_path_is_a_line_part_with_its_caps():
    model = import_drawing(_stroked()).model
    mouth = model.parts[2]
    assert mouth.line["cap"] == "round" and mouth.line["closed"] == [False]
    samples = mouth.line["samples"][0]
    assert len(mouth.vertices) == 2 * samples + 2 * cap_vertex_count("round")
    front = model.key_views[0]
    # The strip is 4 wide about the drawn curve; its ends are the path's end points, capped.
    centre = 0.5 * (front.shapes[2][:samples] + front.shapes[2][samples:2 * samples])
    # Model units: page x minus the turning point (200, 220, the body's box centre), y up.
    assert np.allclose(centre[0], [170 - 200, 220 - 200], atol=1e-6)
    assert np.allclose(centre[-1], [230 - 200, 220 - 200], atol=1e-6)
    widths = np.linalg.norm(front.shapes[2][:samples] - front.shapes[2][samples:2 * samples], axis=1)
    assert np.allclose(widths[1:-1], 4.0, rtol=0.05)
    assert np.all(triangle_signed_areas(front.shapes[2], mouth.triangles) > 0)
    # In the right view it is the right view's curve: its chord runs from x=235 to x=262 on the page.
    right = model.key_views[1]
    centre = 0.5 * (right.shapes[2][:samples] + right.shapes[2][samples:2 * samples])
    assert centre[-1, 0] - centre[0, 0] == pytest.approx(262 - 235, abs=0.01)


def test_a_line_drawn_the_other_way_round_runs_as_in_the_base_view():
    data = _stroked().replace(b'd="M 235,200 Q 250,215 262,202"', b'd="M 262,202 Q 250,215 235,200"')
    model = import_drawing(data).model
    right = model.key_views[1]
    assert np.all(triangle_signed_areas(right.shapes[2], model.parts[2].triangles) > 0)


def test_line_and_fill_must_agree_across_views():
    data = _stroked().replace(b'id="m2" style="fill:none;', b'id="m2" style="fill:#ff0000;')
    data = data.replace(b'd="M 235,200 Q 250,215 262,202"', b'd="M 235,200 Q 250,215 262,202 Z"')
    problems = problems_of(data)
    assert any("part 'mouth'" in p and "drawn as a filled shape here" in p for p in problems)


def test_export_svg_writes_line_art_back_as_strokes_and_imports_to_the_same_model():
    model = import_drawing(_stroked(side_stroke="stroke:#ff0000;stroke-width:6")).model
    text = export_svg(model).decode()
    # No path of its own for the outline: a stroke on the body; the mouth a stroked path without a fill.
    assert 'inkscape:label="body_outline"' not in text
    assert text.count("stroke-width:3.0;") == 1 and text.count("stroke-width:6.0;") == 2  # right and left
    assert text.count('fill:none;stroke:#000000') == 3
    back = import_drawing(text.encode()).model
    assert [p.name for p in back.parts] == [p.name for p in model.parts]
    for a, b in zip(model.parts[:2], back.parts[:2]):
        # The fill keeps its mesh, so its outline is rebuilt exactly.
        assert np.abs(a.vertices - b.vertices).max() < 1e-9 * model.height
    for va, vb in zip(model.key_views, back.key_views):
        assert np.abs(va.shapes[1] - vb.shapes[1]).max() < 1e-6 * model.height
        # The line is resampled from its written centre line: within a thousandth of the height.
        assert np.abs(va.shapes[2] - vb.shapes[2]).max() < 1e-3 * model.height


def test_outline_name_taken_is_a_located_error():
    data = _stroked(mouth=False).replace(b"</g></svg>", b'<rect inkscape:label="body_outline" x="1" y="1" '
                                         b'width="9" height="9" style="fill:#f00"/></g></svg>', 1)
    data = data.replace(b'inkscape:label="front">', b'inkscape:label="front"><rect inkscape:label="body_outline" '
                        b'x="1" y="1" width="9" height="9" style="fill:#f00"/>', 1)
    problems = problems_of(data, ImportOptions(auto_mirror=False))
    assert any("would be named 'body_outline'" in p for p in problems)


@pytest.mark.needs_inkscape
def test_inkscapes_stroke_to_path_imports_to_the_same_outlines(tmp_path):
    """Path > Stroke to Path makes each stroked shape a group of its fill and its stroke's area, as a filled path of
    two subpaths: read back as the part and its outline, with Inkscape's own width and color."""
    import shutil
    import subprocess

    exe = shutil.which("inkscape")
    if exe is None:
        pytest.fail("Inkscape is not installed: run bash tools/setup.sh --test (it installs Debian's inkscape)")
    source = tmp_path / "stroked.svg"
    source.write_bytes(_stroked(side_stroke="stroke:#ff0000;stroke-width:6", mouth=False))
    out = tmp_path / "paths.svg"
    actions = f"select-all:all;object-stroke-to-path;export-filename:{out};export-do"
    r = subprocess.run([exe, f"--actions={actions}", str(source)], capture_output=True, text=True, timeout=180)
    assert r.returncode == 0 and out.exists(), r.stderr
    text = out.read_text()
    assert "stroke:#102030" not in text and "stroke:#ff0000" not in text  # really converted to fills
    options = ImportOptions(auto_mirror=False)
    a, b = import_drawing(source, options).model, import_drawing(out, options).model
    assert [p.name for p in b.parts] == ["body", "body_outline"]
    for va, vb in zip(a.key_views, b.key_views):
        assert np.allclose(va.colors, vb.colors, atol=1 / 255)
        assert np.nanmax(np.abs(np.nan_to_num(va.line_widths) - np.nan_to_num(vb.line_widths))) < 1e-6
    assert b.parts[1].line["width"] == pytest.approx(3.0)
