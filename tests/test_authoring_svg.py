"""Drawings (SVG) to models and back: the convention, round trips, edits, and every bad drawing's located error.

Tolerances: 1e-6 of the model height for round trips (the issue's bar; the
importer keeps exact doubles, so most come back bit for bit); 0.5% of the
height for a key view against its drawing (the issue's bar for outlines).
"""
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from toon25d.authoring import DrawingError, ImportOptions, import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.authoring.read_svg import parse_view_label
from toon25d.core import area_centroid, model_precompute, read_model

REPO = Path(__file__).resolve().parent.parent
SAMPLES = sorted((REPO / "samples").glob("*.toon.json"))
PEBBLE = REPO / "samples" / "drawings" / "pebble.svg"
TOON25D = [sys.executable, "-m", "toon25d"]


def run_cli(*args):
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=300)


def svg(body, root_attrs=""):
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'width="400" height="400" viewBox="0 0 400 400" {root_attrs}>{body}</svg>').encode()


def layer(label, body, ident=None):
    ident = ident or re.sub(r"\W", "_", label)
    return f'<g inkscape:groupmode="layer" id="L{ident}" inkscape:label="{label}">{body}</g>'


def blob(name, cx, cy, rx, ry, fill="#3366cc", extra=""):
    """A four-node closed Bezier blob (an ellipse-like path), the same node structure in every view."""
    k = 0.5523
    d = (f"M {cx + rx},{cy} C {cx + rx},{cy + k * ry} {cx + k * rx},{cy + ry} {cx},{cy + ry} "
         f"C {cx - k * rx},{cy + ry} {cx - rx},{cy + k * ry} {cx - rx},{cy} "
         f"C {cx - rx},{cy - k * ry} {cx - k * rx},{cy - ry} {cx},{cy - ry} "
         f"C {cx + k * rx},{cy - ry} {cx + rx},{cy - k * ry} {cx + rx},{cy} Z")
    return f'<path inkscape:label="{name}" id="{name}-{cx}-{cy}" style="fill:{fill}" d="{d}" {extra}/>'


def simple_drawing(side_extra="", front_extra="", extra_layers=""):
    front = layer("front", blob("body", 200, 220, 80, 110) + blob("head", 200, 100, 50, 45, "#ffcc88")
                  + blob("eye_l", 220, 95, 8, 10, "#111111") + blob("eye_r", 180, 95, 8, 10, "#111111") + front_extra)
    right = layer("right", blob("body", 205, 220, 60, 110) + blob("head", 215, 100, 40, 45, "#ffcc88")
                  + blob("eye_r", 240, 95, 6, 10, "#111111") + side_extra)
    back = layer("back", blob("body", 200, 220, 80, 110) + blob("head", 200, 100, 50, 45, "#ffcc88"))
    return svg(front + right + back + extra_layers)


def problems_of(data, options=None):
    with pytest.raises(DrawingError) as err:
        import_drawing(data, options)
    return [str(p) for p in err.value.problems]


# -- the convention -------------------------------------------------------------

def test_view_labels_parse():
    assert parse_view_label("front") == ("front", (0.0, 0.0, 0.0), "front")
    assert parse_view_label("three_quarter yaw=45 pitch=10") == ("three_quarter", (45.0, 10.0, 0.0), None)
    assert parse_view_label("right roll=30") == ("right", (0.0, 0.0, 30.0), None)
    for bad, words in [("side", "needs its angles"), ("x yaw=abc", "not a number"), ("x yw=3", "did you mean 'yaw'"),
                       ("yaw=30", "starts with an angle"), ("x yaw=1 yaw=2", "twice"), ("frnt", "did you mean 'front'")]:
        with pytest.raises(ValueError, match=words):
            parse_view_label(bad)


def test_a_simple_drawing_imports_hidden_missing_and_key_views_as_drawn():
    result = import_drawing(simple_drawing())
    model = result.model
    names = [p.name for p in model.parts]
    assert names == ["body", "head", "eye_l", "eye_r"]
    views = {v.name: v for v in model.key_views}
    # No left view drawn, and eye_l/eye_r pair up: the left view is the right one mirrored, sides swapped.
    assert set(views) == {"front", "right", "back", "left"}
    assert any("'left' is not drawn: made from 'right', mirrored" in w for w in result.warnings)
    for i, name in enumerate(names):
        j = names.index({"eye_l": "eye_r", "eye_r": "eye_l"}.get(name, name))
        # Matched onto the mesh by arc length, so vertex for vertex it differs; its centroid and area do not.
        tris = model.parts[i].triangles
        mirrored = views["right"].shapes[j] * [-1.0, 1.0]
        assert np.abs(area_centroid(views["left"].shapes[i], tris)
                      - area_centroid(mirrored, model.parts[j].triangles)).max() < 1e-3 * model.height
        assert views["left"].hidden[i] == views["right"].hidden[j]
    # Left out of a view: hidden there, with an inferred shape.
    assert views["right"].hidden[names.index("eye_l")]
    assert views["back"].hidden[names.index("eye_l")] and views["back"].hidden[names.index("eye_r")]
    assert ("back", "eye_l") in result.inferred
    assert not views["right"].hidden[names.index("eye_r")]
    assert result.outline_distance < 0.005
    # y up: the head (drawn above the body on the page) is higher in the model.
    front = views["front"]
    assert front.anchors[names.index("head")][1] > front.anchors[names.index("body")][1]
    # Key views come back exactly from the solver (they are the model's shapes).
    sol = model_precompute(model).evaluate(np.stack([v.rotation for v in model.key_views]))
    for j, view in enumerate(model.key_views):
        for i in range(len(names)):
            got = sol.shapes[i][j] if isinstance(sol.shapes, list) else sol.shapes[j][i]
            assert np.abs(got - view.shapes[i]).max() < 1e-9 * model.height


def test_transforms_units_and_viewbox_are_honoured():
    plain = import_drawing(simple_drawing()).model
    # The same drawing inside a translated, scaled group on a page in millimetres (viewBox unchanged):
    # model units scale with the page, so shapes relative to the height are the same.
    body = simple_drawing().decode()
    inner = body[body.index(">") + 1: body.rindex("</svg>")]
    moved = svg(inner.replace('inkscape:label="front">', 'inkscape:label="front" transform="translate(30,-10)">')
                .replace('inkscape:label="right">', 'inkscape:label="right" transform="translate(30,-10)">')
                .replace('inkscape:label="back">', 'inkscape:label="back" transform="translate(30,-10)">'))
    shifted = import_drawing(moved).model
    for a, b in zip(plain.key_views, shifted.key_views):
        for sa, sb, part in zip(a.shapes, b.shapes, plain.parts):
            if a.name == "left":
                # The mirrored left view is matched by arc length, from the start that fits best: on these
                # mirror-symmetric blobs two starts fit alike, and rounding in the 13th digit picks one. The
                # outline is the same either way (the same area and centroid); only where it starts moves.
                assert np.abs(area_centroid(sa, part.triangles) - area_centroid(sb, part.triangles)).max() \
                    < 1e-6 * plain.height
                continue
            # The origin follows the base view's drawing, so a whole-drawing move changes nothing.
            assert np.abs(sa - sb).max() < 1e-6 * plain.height
    # Model units are the root's user units (the viewBox's numbers): a page printed in mm draws the same model.
    mm = simple_drawing().replace(b'width="400" height="400"', b'width="100mm" height="100mm"')
    assert import_drawing(mm).model.height == pytest.approx(plain.height, rel=1e-12)
    # A length with a unit inside is converted to user units at 96 per inch, as SVG says.
    rect = simple_drawing(front_extra='<rect inkscape:label="box" x="10" y="300" width="10mm" height="20" fill="red"/>')
    box = import_drawing(rect).model.parts[-1]
    # (svgelements' millimetre is 3.7795296 units: 7 digits, so 1e-6.)
    assert np.ptp(box.vertices[:, 0]) == pytest.approx(10 / 25.4 * 96, rel=1e-6)


def test_depth_order_stacks_every_key_view_as_drawn():
    result = import_drawing(simple_drawing(), ImportOptions(depth="order"))
    model = result.model
    sol = model_precompute(model).evaluate(np.stack([v.rotation for v in model.key_views]))
    front = np.argsort(sol.depths[0], kind="stable")
    # Document order in the front view is body, head, eye_l, eye_r: back to front.
    assert list(front) == [0, 1, 2, 3]


def test_mirror_makes_the_left_view_from_the_right():
    result = import_drawing(simple_drawing(), ImportOptions(mirror=(("right", "left"),)))
    model = result.model
    views = {v.name: v for v in model.key_views}
    assert "left" in views and views["left"].yaw == pytest.approx(-90.0)
    names = [p.name for p in model.parts]
    # The right view draws eye_r; mirrored, it is eye_l that shows, at minus its x.
    right, left = views["right"], views["left"]
    assert not left.hidden[names.index("eye_l")]
    assert left.anchors[names.index("eye_l")][0] == pytest.approx(-right.anchors[names.index("eye_r")][0], abs=0.5)
    # The mirrored outline is matched onto the part's own mesh with every triangle kept counter-clockwise.
    from toon25d.core import triangle_signed_areas
    for i, part in enumerate(model.parts):
        assert np.all(triangle_signed_areas(left.shapes[i], part.triangles) > 0)
    with pytest.raises(DrawingError, match="drawn already"):
        import_drawing(simple_drawing(), ImportOptions(mirror=(("front", "back"),)))


def test_gradient_fill_becomes_vertex_colors():
    grad = ('<defs><linearGradient id="g"><stop offset="0" style="stop-color:#ff0000"/>'
            '<stop offset="1" stop-color="#0000ff"/></linearGradient></defs>')
    data = simple_drawing().replace(b'<g inkscape:groupmode', grad.encode() + b'<g inkscape:groupmode', 1)
    data = data.replace(b'id="body-200-220" style="fill:#3366cc"', b'id="body-200-220" style="fill:url(#g)"', 1)
    result = import_drawing(data)
    assert not any("first stop" in w for w in result.warnings)
    body = result.model.parts[0]
    # The part's color is white; the gradient (objectBoundingBox, left red to right blue) is in its vertices.
    assert np.allclose(body.color, [1, 1, 1, 1])
    x = body.vertices[:, 0]
    left, right = body.vertex_colors[np.argmin(x)], body.vertex_colors[np.argmax(x)]
    # The extreme vertices sit on the box's sides, where the gradient is its end stops (8-bit hex: 1/255).
    assert np.allclose(left, [1, 0, 0, 1], atol=1 / 255) and np.allclose(right, [0, 0, 1, 1], atol=1 / 255)
    assert np.all(np.diff(body.vertex_colors[np.argsort(x), 0]) <= 1 / 255)  # red falls left to right


def test_poses_and_loop():
    front = blob("body", 200, 220, 80, 110)
    pose_a = ('<g inkscape:groupmode="layer" id="pa" inkscape:label="pose a t=0">'
              + layer("front", front, "a1") + layer("right", blob("body", 200, 220, 60, 110), "a2") + "</g>")
    pose_b = ('<g inkscape:groupmode="layer" id="pb" inkscape:label="pose b t=1">'
              + layer("front", front, "b1") + layer("right", blob("body", 210, 225, 60, 100), "b2") + "</g>")
    model = import_drawing(svg(pose_a + pose_b, 'data-toon25d-loop="true" data-toon25d-duration="2"')).model
    assert [p.name for p in model.poses] == ["a", "b"] and model.loop and model.duration == 2.0


# -- the sample drawing ------------------------------------------------------------

def test_pebble_has_what_the_sample_promises():
    result = import_drawing(PEBBLE)
    model = result.model
    assert len(model.parts) >= 10 and len(model.key_views) >= 4
    names = [p.name for p in model.parts]
    ring = model.parts[names.index("ring")]
    from toon25d.authoring.boundary_loops import boundary_loops
    assert len(boundary_loops(ring.triangles)) == 2  # the hole
    views = {v.name: v for v in model.key_views}
    assert views["right"].hidden[names.index("eye_l")]  # drawn hidden
    # Line art: the outlined shapes each have an outline part, right after them, with their stroke's width.
    outlined = [n[:-len("_outline")] for n in names if n.endswith("_outline")]
    assert sorted(outlined) == sorted(["body", "belly", "flipper_l", "flipper_r", "tail", "beak", "foot_l", "foot_r",
                                       "ring"])
    for name in outlined:
        outline = model.parts[names.index(name + "_outline")]
        assert names.index(name + "_outline") == names.index(name) + 1
        assert outline.line["of"] == name and outline.line["width"] == pytest.approx(2.5)
    assert ("back", "belly") in result.inferred  # left out
    assert result.outline_distance < 0.005
    assert [w for w in result.warnings if not w.startswith("note: ")] == []


def test_import_cli_writes_the_same_bytes_twice_and_validates(tmp_path):
    a, b = tmp_path / "a.toon.json", tmp_path / "b.toon.json"
    for out in (a, b):
        r = run_cli("import", PEBBLE, "-o", out)
        assert r.returncode == 0, r.stderr
    assert a.read_bytes() == b.read_bytes()
    line = r.stdout.strip()
    assert re.search(r"24 parts, 4 views, 1 pose, \d+ triangles, outline distance max 0\.\d+% of the height", line)
    assert ("toon25d import: note: view 'back' leaves out 'belly': hidden there, shaped as in view 'right', "
            "placed where the other views put it\n") in r.stderr
    assert run_cli("validate", a).returncode == 0


def test_commands_accept_a_drawing(tmp_path):
    r = run_cli("solve", PEBBLE, "--view", "30,10,0", "--json")
    assert r.returncode == 0, r.stderr
    assert len(json.loads(r.stdout)["parts"]) == 24  # 15 parts and 9 of them outlined
    r = run_cli("sheet", PEBBLE, "-o", tmp_path / "s.png", "--size", "64")
    assert r.returncode == 0 and (tmp_path / "s.png").stat().st_size > 0
    r = run_cli("export", PEBBLE, "-o", tmp_path / "p.glb")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "p.glb").read_bytes()[:4] == b"glTF"


# -- round trips --------------------------------------------------------------------

def assert_same_model(a, b, tol=1e-6):
    height = a.height
    assert [p.name for p in a.parts] == [p.name for p in b.parts]
    for pa, pb in zip(a.parts, b.parts):
        assert np.array_equal(pa.triangles, pb.triangles), pa.name
        assert np.abs(pa.vertices - pb.vertices).max() <= tol * height, pa.name
        assert pa.depth_bias == pb.depth_bias
    assert (a.alpha, a.loop, a.base_view, a.posed) == (b.alpha, b.loop, b.base_view, b.posed)
    assert a.duration == pytest.approx(b.duration, abs=1e-12)
    for qa, qb in zip(a.poses, b.poses):
        assert (qa.name, qa.time) == (qb.name, qb.time)
        assert [v.name for v in qa.views] == [v.name for v in qb.views]
        for va, vb in zip(qa.views, qb.views):
            assert np.abs(va.rotation - vb.rotation).max() < 1e-12
            for sa, sb in zip(va.shapes, vb.shapes):
                assert np.abs(sa - sb).max() <= tol * height, va.name
            assert np.abs(va.anchors - vb.anchors).max() <= tol * height
            # SVG fills carry 8 bits a channel: half a step of rounding.
            assert np.abs(va.colors - vb.colors).max() <= 0.5 / 255 + 1e-12
            assert np.array_equal(va.hidden, vb.hidden)
            assert np.allclose(va.depths, vb.depths, equal_nan=True)


@pytest.mark.parametrize("sample", SAMPLES, ids=lambda p: p.name.split(".")[0])
def test_every_sample_round_trips_through_export_svg(sample):
    model = read_model(sample)
    data = export_svg(model)
    assert export_svg(model) == data  # deterministic
    back = import_drawing(data).model
    assert_same_model(model, back)


def _edit_first_node(data, path_id, dx):
    text = data.decode()
    start = text.index(f'id="{path_id}"')
    d_at = text.index(' d="M ', start) + len(' d="M ')
    comma = text.index(",", d_at)
    x = float(text[d_at:comma])
    return (text[:d_at] + repr(x + dx) + text[comma:]).encode()


def test_editing_one_outline_changes_only_that_part_in_that_view():
    model = read_model(REPO / "samples" / "mouse.toon.json")
    data = export_svg(model)
    edited = _edit_first_node(data, "view-right-ear_l", 0.01 * model.height)
    back = import_drawing(edited).model
    names = [p.name for p in model.parts]
    for va, vb in zip(model.key_views, back.key_views):
        for i, (sa, sb) in enumerate(zip(va.shapes, vb.shapes)):
            changed = np.abs(sa - sb).max() > 1e-9 * model.height
            assert changed == (va.name == "right" and names[i] == "ear_l"), (va.name, names[i])
    # Page coordinates are the model's plus an offset: round-off of 1e-16 of the page, far under 1e-9.
    for pa, pb in zip(model.parts, back.parts):
        assert np.array_equal(pa.triangles, pb.triangles)
        assert np.abs(pa.vertices - pb.vertices).max() < 1e-9 * model.height


def test_editing_a_base_outline_keeps_the_other_views():
    model = read_model(REPO / "samples" / "chick.toon.json")
    data = export_svg(model)
    edited = _edit_first_node(data, "view-front-beak", 0.005 * model.height)
    back = import_drawing(edited).model
    names = [p.name for p in model.parts]
    i = names.index("beak")
    # The kept mesh deforms to the new outline (same triangles); every other view keeps its vertices.
    assert np.array_equal(model.parts[i].triangles, back.parts[i].triangles)
    assert np.abs(model.parts[i].vertices - back.parts[i].vertices).max() > 1e-4 * model.height
    for va, vb in zip(model.key_views[1:], back.key_views[1:]):
        for sa, sb in zip(va.shapes, vb.shapes):
            assert np.abs(sa - sb).max() < 1e-9 * model.height


# -- bad drawings: located errors, exit 1, nothing written ---------------------------------

BAD = {
    "open path": (simple_drawing(front_extra='<path inkscape:label="arm" d="M 10,10 L 50,10 L 50,50" fill="red"/>'),
                  ["view 'front' > part 'arm'", "open path", "hint"]),
    "self-intersecting": (simple_drawing(front_extra='<path inkscape:label="arm" fill="red" '
                                                     'd="M 10,10 L 60,60 L 60,10 L 10,60 Z"/>'),
                          ["part 'arm'", "crosses itself", "hint"]),
    "part not in the base view": (simple_drawing(side_extra=blob("tail", 150, 250, 10, 20)),
                                  ["view 'right' > part 'tail'", "not in the base view", "hint"]),
    "two parts with one name": (simple_drawing(front_extra=blob("head", 300, 300, 10, 10)),
                                ["view 'front' > part 'head'", "two parts named 'head'"]),
    "view label": (simple_drawing(extra_layers=layer("side yw=90", blob("body", 200, 220, 60, 110))),
                   ["layer", "unknown key 'yw'", "did you mean 'yaw'"]),
    "same rotation": (simple_drawing(extra_layers=layer("profile yaw=90", blob("body", 200, 220, 60, 110)
                                                        + blob("head", 215, 100, 40, 45))),
                      ["view 'profile'", "same rotation as view 'right'", "hint"]),
    # The body's four nodes drawn as a thin V in the side view: the round mesh must fold to fit it.
    "flip": (simple_drawing().replace(blob("body", 205, 220, 60, 110).encode(),
                                      b'<path inkscape:label="body" id="bodyV" style="fill:#3366cc" '
                                      b'd="M 265,220 L 200,330 L 135,220 L 200,325 Z"/>'),
             ["view 'right' > part 'body'", "flipping", "hint"]),
    "not svg (text)": (b"hello, this is not a drawing", ["not an SVG file"]),
    "not svg (other xml)": (b"<html><body/></html>", ["not an SVG file", "<html>"]),
    "exponential entities": (
        ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY a0 "xxxxxxxxxx">'
         + "".join(f'<!ENTITY a{i} "{("&a%d;" % (i - 1)) * 10}">' for i in range(1, 10))
         + ']><svg xmlns="http://www.w3.org/2000/svg"><g id="front"><path id="p" fill="red" d="M 0,0 L 5,0 L 0,5 Z">'
           '<title>&a9;</title></path></g></svg>').encode(), ["not an SVG file", "amplification"]),
    "external entity": (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
                        b'<svg xmlns="http://www.w3.org/2000/svg"><g id="front"><path id="p" fill="red" '
                        b'd="M 0,0 L 5,0 L 0,5 Z"><title>&x;</title></path></g></svg>', ["not an SVG file", "'x'"]),
    "huge coordinates": (simple_drawing(front_extra='<path inkscape:label="arm" fill="red" d="M 0,0 L 1e300,0 L 0,9 Z"/>'),
                         ["part 'arm'", "coordinates out of range"]),
    "no fill": (simple_drawing(front_extra='<rect inkscape:label="box" x="1" y="1" width="9" height="9" '
                                           'style="fill:none;stroke:none"/>'), ["part 'box'", "no fill"]),
    # A stroke without a fill is a line part; a line drawn in one view must be one in every view.
    "line here, fill in base": (simple_drawing(front_extra='<rect inkscape:label="box" x="1" y="1" width="9" '
                                               'height="9" style="fill:#f00"/>',
                                               side_extra='<rect inkscape:label="box" x="1" y="1" width="9" '
                                               'height="9" style="fill:none;stroke:#000"/>'),
                                ["part 'box'", "drawn as a line", "a filled shape in the base view"]),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_drawing_is_a_located_error(case):
    data, words = BAD[case]
    text = "\n".join(problems_of(data))
    for w in words:
        assert w in text, (case, text)
    assert "Traceback" not in text


@pytest.mark.parametrize("case", ["open path", "flip", "not svg (text)"])
def test_bad_drawing_cli_exits_1_and_writes_nothing(tmp_path, case):
    drawing = tmp_path / "bad.svg"
    drawing.write_bytes(BAD[case][0])
    out = tmp_path / "m.toon.json"
    r = run_cli("import", drawing, "-o", out)
    assert r.returncode == 1
    assert "Traceback" not in r.stderr and str(drawing) in r.stderr and "nothing written" in r.stderr
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.svg"]


def test_internal_entities_still_import():
    # Old Illustrator files declare the SVG namespace as an internal entity.
    data = (b'<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY ns_svg "http://www.w3.org/2000/svg">]>'
            b'<svg xmlns="&ns_svg;"><g id="front"><path id="p" fill="red" d="M 0,0 L 50,0 L 0,50 Z"/></g></svg>')
    assert [p.name for p in import_drawing(data).model.parts] == ["p"]


def test_element_lines_are_reported():
    data = simple_drawing(front_extra='\n\n<path inkscape:label="arm" d="M 10,10 L 50,10" fill="red"/>')
    problems = problems_of(data)
    assert re.match(r"<drawing>:3: ", problems[0]), problems


def test_watching_a_drawing_reloads_good_saves_and_reports_bad_ones(tmp_path):
    """The watcher behind ``toon25d view DRAWING.svg --watch``, without a window (a fake clock)."""
    import io

    from toon25d.source_watcher import SourceWatcher
    from toon25d.runtime import Character

    path = tmp_path / "drawing.svg"
    path.write_bytes(simple_drawing())
    now = [0.0]
    w = SourceWatcher(str(path), clock=lambda: now[0], background=False, log=io.StringIO())

    def later(dt):
        now[0] += dt
        return w.poll()

    assert w.load_now().part_count == 4
    path.write_bytes(simple_drawing(front_extra='<path inkscape:label="arm" d="M 10,10 L 50,10 L 50,50" fill="red"/>'))
    later(0.0)
    message = later(0.5)
    assert isinstance(message, str) and "view 'front' > part 'arm'" in message and "open path" in message
    path.write_bytes(simple_drawing(front_extra=blob("tail", 100, 300, 10, 10)))
    later(0.0)
    character = later(0.5)
    assert isinstance(character, Character) and character.part_count == 5


@pytest.mark.parametrize("rule, inner_reversed, holes", [("evenodd", False, 1), ("nonzero", True, 1),
                                                          ("nonzero", False, 0)])
def test_fill_rules_decide_what_is_a_hole(rule, inner_reversed, holes):
    # SVG's rules: with nonzero, an inner loop running the same way as the outline is filled, not a hole.
    inner = "M 180,200 L 180,240 L 220,240 L 220,200 Z" if inner_reversed else "M 180,200 L 220,200 L 220,240 L 180,240 Z"
    ring = (f'<path inkscape:label="ring" style="fill:#ff0000;fill-rule:{rule}" '
            f'd="M 150,170 L 250,170 L 250,270 L 150,270 Z {inner}"/>')
    model = import_drawing(simple_drawing(front_extra=ring)).model
    from toon25d.authoring.boundary_loops import boundary_loops
    part = model.parts[[p.name for p in model.parts].index("ring")]
    assert len(boundary_loops(part.triangles)) == 1 + holes


def test_an_outline_started_at_another_node_is_warned_about():
    # The right view's body drawn starting at its bottom node instead of its right one.
    k = 0.5523
    cx, cy, rx, ry = 205, 220, 60, 110
    shifted = (f"M {cx},{cy + ry} C {cx - k * rx},{cy + ry} {cx - rx},{cy + k * ry} {cx - rx},{cy} "
               f"C {cx - rx},{cy - k * ry} {cx - k * rx},{cy - ry} {cx},{cy - ry} "
               f"C {cx + k * rx},{cy - ry} {cx + rx},{cy - k * ry} {cx + rx},{cy} "
               f"C {cx + rx},{cy + k * ry} {cx + k * rx},{cy + ry} {cx},{cy + ry} Z")
    data = simple_drawing().replace(blob("body", 205, 220, 60, 110).encode(),
                                    f'<path inkscape:label="body" id="b2" style="fill:#3366cc" d="{shifted}"/>'.encode())
    result = import_drawing(data)
    assert any("view 'right' > part 'body'" in w and "start" in w for w in result.warnings), result.warnings
    assert not any("start" in w for w in import_drawing(simple_drawing()).warnings)


def _blob_path(points, bulge=0.2):
    """A closed Bezier path through `points` (page units), each segment bulging outward a little."""
    c = points.mean(axis=0)
    d = f"M {points[0, 0]:.3f},{points[0, 1]:.3f} "
    for a, b in zip(points, np.roll(points, -1, axis=0)):
        out = (a + b) / 2 - c
        m1 = a + (b - a) / 3 + bulge * out
        m2 = a + 2 * (b - a) / 3 + bulge * out
        d += f"C {m1[0]:.3f},{m1[1]:.3f} {m2[0]:.3f},{m2[1]:.3f} {b[0]:.3f},{b[1]:.3f} "
    return d + "Z"


def _random_part_views(rng, cx, cy, r, n_views):
    """One part drawn in several views the way an artist would: the base outline, then per view a
    squashed, turned, moved copy, sometimes redrawn with another number of nodes."""
    nodes = int(rng.integers(4, 9))
    angles = np.linspace(0, 2 * np.pi, nodes, endpoint=False) + rng.uniform(-0.25, 0.25, nodes) * 2 * np.pi / nodes
    radii = r * rng.uniform(0.8, 1.0, nodes)
    base = np.stack([radii * np.cos(angles), -radii * np.sin(angles)], axis=1)
    out = [base + [cx, cy]]
    for _ in range(n_views - 1):
        pts = base
        if rng.uniform() < 0.3:
            # Redrawn: another node count, evenly around.
            k = int(rng.integers(4, 9))
            a = np.linspace(0, 2 * np.pi, k, endpoint=False) + rng.uniform(-0.2, 0.2)
            pts = np.stack([r * 0.9 * np.cos(a), -r * 0.9 * np.sin(a)], axis=1)
        t = np.radians(rng.uniform(-30, 30))
        rot = np.array([[np.cos(t), -np.sin(t)], [np.sin(t), np.cos(t)]])
        squash = np.diag([rng.uniform(0.5, 1.2), rng.uniform(0.8, 1.2)])
        out.append(pts @ squash @ rot.T + [cx + rng.normal(0, 8), cy + rng.normal(0, 3)])
    return out


@pytest.mark.parametrize("seed", range(8))
def test_seeded_random_drawings_import_as_drawn(seed):
    """Drawings nobody wrote by hand: random parts, squashed and turned per view, some redrawn with
    other node counts, under layer transforms. They import, and every key view comes back as drawn."""
    rng = np.random.default_rng(seed)
    views = ["front", "right", "back", "three_q yaw=45 pitch=10", "top"]
    n_parts = int(rng.integers(3, 8))
    drawn = [(f"p{i}", _random_part_views(rng, rng.uniform(120, 280), rng.uniform(100, 300), rng.uniform(15, 45),
                                          len(views))) for i in range(n_parts)]
    body = ""
    for j, label in enumerate(views):
        shapes = "".join(f'<path inkscape:label="{name}" id="{label.split()[0]}-{name}" '
                         f'style="fill:#{int(rng.integers(0, 0xFFFFFF)):06x}" d="{_blob_path(outlines[j])}"/>'
                         for name, outlines in drawn)
        shift = rng.normal(0, 2, 2)
        body += (f'<g inkscape:groupmode="layer" id="L{j}" inkscape:label="{label}" '
                 f'transform="translate({shift[0]:.2f},{shift[1]:.2f})">{shapes}</g>')
    result = import_drawing(svg(body))
    assert result.outline_distance < 0.005
    # No left view is drawn and no part has a side: the left view is the right one mirrored, after the drawn ones.
    assert [v.name for v in result.model.key_views] == [v.split()[0] for v in views] + ["left"]
    assert len(result.model.parts) == n_parts
