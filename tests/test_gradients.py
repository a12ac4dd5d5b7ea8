"""Gradient fills: SVG gradients evaluated against analytic values, the import's vertex colors, COLOR_0 in the
`.glb` (Khronos glTF-Validator clean), and the runtime's render of a gradient belly.

Tolerances: 1e-12 for the gradient math (closed forms in float64); 0.5/255 plus float rounding for colors
stored as 8-bit hex in the source format; the render's bound is stated where it is used.
"""
import json
import struct
from pathlib import Path

import numpy as np
import pytest
from lxml import etree

from toon25d.authoring import import_drawing
from toon25d.authoring.svg_gradients import FOCUS_INSIDE, GradientError, parse_transform, read_gradient
from toon25d.core import parse_model
from toon25d.exporter import ValidatorUnavailable, export_model, validate_glb
from toon25d.runtime import Offscreen, Player, load_character

DATA = Path(__file__).resolve().parent / "data"
BELLY = DATA / "gradient_belly.svg"
SVG = "http://www.w3.org/2000/svg"
RED, BLUE = np.array([1.0, 0, 0, 1]), np.array([0, 0, 1.0, 1])
# The belly's stops (tests/data/gradient_belly.svg) and its axis: page y from 150 to 320.
BELLY_STOPS = (np.array([0.0, 0.6, 1.0]), np.array([[0xff, 0xf3, 0xb0], [0xff, 0xc6, 0x40], [0xe8, 0x73, 0x1c]]) / 255)


def gradients(body):
    """id -> element of gradients written in a <defs> (with the xlink namespace)."""
    root = etree.fromstring(f'<svg xmlns="{SVG}" xmlns:xlink="http://www.w3.org/1999/xlink"><defs>{body}</defs></svg>')
    return {e.get("id"): e for e in root.iter() if isinstance(e.tag, str) and e.get("id")}


RED_BLUE = '<stop offset="0" stop-color="#ff0000"/><stop offset="1" stop-color="#0000ff"/>'


def linear(attrs, stops=RED_BLUE, ident="g"):
    return read_gradient(gradients(f'<linearGradient id="{ident}" {attrs}>{stops}</linearGradient>'), ident, 64)


def mix(t):
    """Red to blue at t."""
    return RED * (1 - t) + BLUE * t


# -- gradients against closed forms ----------------------------------------------------------

def test_linear_user_space_pad_reflect_repeat():
    attrs = 'gradientUnits="userSpaceOnUse" x1="0" y1="0" x2="100" y2="0"'
    points = np.array([[25.0, 7.0], [-50.0, 3.0], [150.0, -9.0], [250.0, 0.0], [-30.0, 0.0], [130.0, 0.0]])
    # t = x / 100, then the spread method maps t into [0, 1].
    expected_t = {"pad": [0.25, 0.0, 1.0, 1.0, 0.0, 1.0],
                  "reflect": [0.25, 0.5, 0.5, 0.5, 0.3, 0.7],
                  "repeat": [0.25, 0.5, 0.5, 0.5, 0.7, 0.3]}
    for spread, ts in expected_t.items():
        g = linear(attrs + f' spreadMethod="{spread}"')
        got = g.colors_at(points)
        assert np.allclose(got, [mix(t) for t in ts], atol=1e-12), spread


def test_linear_defaults_and_bounding_box_units():
    # objectBoundingBox (the default units), x1=0% x2=100% (the default axis): t is across the box's width.
    g = linear("")
    box = np.array([10.0, 20.0, 110.0, 70.0])
    got = g.colors_at(np.array([[60.0, 30.0], [35.0, 69.0], [110.0, 20.0]]), box)
    assert np.allclose(got, [mix(0.5), mix(0.25), mix(1.0)], atol=1e-12)
    # Percentages in the box: a vertical axis from 20% to 80% of its height.
    g = linear('x1="0" y1="20%" x2="0" y2="80%"')
    got = g.colors_at(np.array([[50.0, 20.0 + 0.2 * 50], [50.0, 45.0], [0.0, 20.0 + 0.8 * 50]]), box)
    assert np.allclose(got, [mix(0.0), mix(0.5), mix(1.0)], atol=1e-12)
    with pytest.raises(ValueError, match="bounding box"):
        g.colors_at(np.zeros((1, 2)))


def test_gradient_transform():
    # rotate(90) turns the x axis onto y: t = y / 100.
    g = linear('gradientUnits="userSpaceOnUse" x1="0" y1="0" x2="100" y2="0" gradientTransform="rotate(90)"')
    assert np.allclose(g.colors_at(np.array([[0.0, 25.0], [40.0, 25.0]])), [mix(0.25)] * 2, atol=1e-12)
    # translate(10,0) scale(2): the axis runs from x = 10 to x = 210.
    g = linear('gradientUnits="userSpaceOnUse" x1="0" y1="0" x2="100" y2="0" '
               'gradientTransform="translate(10,0) scale(2)"')
    assert np.allclose(g.colors_at(np.array([[60.0, 5.0], [160.0, 0.0]])), [mix(0.25), mix(0.75)], atol=1e-12)
    # A transform list composes left to right, as SVG's does.
    assert np.allclose(parse_transform("translate(10,0) scale(2)"), [[2, 0, 10], [0, 2, 0]])
    assert np.allclose(parse_transform("matrix(1 2 3 4 5 6)"), [[1, 3, 5], [2, 4, 6]])
    assert np.allclose(parse_transform("rotate(90 10 0)") @ [0, 0, 1], [10, -10])


def test_radial_centred_and_with_focus():
    body = '<radialGradient id="r" gradientUnits="userSpaceOnUse" cx="0" cy="0" r="10" {}>' + RED_BLUE + \
        "</radialGradient>"
    g = read_gradient(gradients(body.format("")), "r", 64)
    assert np.allclose(g.colors_at(np.array([[3.0, 4.0], [0.0, 0.0], [20.0, 0.0]])), [mix(0.5), mix(0), mix(1)],
                       atol=1e-12)
    # Focus at (5, 0): the circle of parameter t has centre (5 - 5t, 0) and radius 10t, so (7.5, 0) lies on
    # t = 0.5 (centre 2.5, radius 5), the centre on t = 1/3 (5 - 5t = 10t), the focus on t = 0.
    g = read_gradient(gradients(body.format('fx="5" fy="0"')), "r", 64)
    points = np.array([[7.5, 0.0], [0.0, 0.0], [5.0, 0.0], [10.0, 0.0], [-10.0, 0.0]])
    assert np.allclose(g.colors_at(points), [mix(0.5), mix(1 / 3), mix(0.0), mix(1.0), mix(1.0)], atol=1e-12)
    # Seeded random points: each lies on its circle, |p - f - t (c - f)| = t r.
    rng = np.random.default_rng(3)
    p = rng.uniform(-9, 9, (200, 2))
    t = g.parameter(p)
    f, c = np.array([5.0, 0.0]), np.zeros(2)
    assert np.allclose(np.linalg.norm(p - f - t[:, None] * (c - f), axis=1), 10 * t, atol=1e-9)
    # A focus outside the circle is moved just inside it (SVG 1.1).
    g = read_gradient(gradients(body.format('fx="30" fy="0"')), "r", 64)
    assert g.parameter(np.array([[10 * FOCUS_INSIDE, 0.0]]))[0] == pytest.approx(0.0, abs=1e-9)


def test_radial_in_a_bounding_box_is_an_ellipse():
    g = read_gradient(gradients(f'<radialGradient id="r">{RED_BLUE}</radialGradient>'), "r", 64)
    box = np.array([10.0, 20.0, 110.0, 70.0])  # centre (60, 45), semi-axes 50 and 25
    got = g.colors_at(np.array([[60.0, 45.0], [85.0, 45.0], [60.0, 57.5], [110.0, 45.0]]), box)
    assert np.allclose(got, [mix(0), mix(0.5), mix(0.5), mix(1)], atol=1e-12)


def test_stops_offsets_opacity_and_sharp_edges():
    stops = ('<stop offset="0" style="stop-color:#ff0000;stop-opacity:0.5"/>'
             '<stop offset="50%" stop-color="#0000ff"/>'
             '<stop offset="0.3" stop-color="#00ff00"/>'  # under the previous offset: taken as 0.5
             '<stop offset="1" stop-color="#00ff00"/>')
    g = linear('gradientUnits="userSpaceOnUse" x1="0" y1="0" x2="1" y2="0"', stops)
    assert np.allclose(g.offsets, [0, 0.5, 0.5, 1])
    got = g.colors_at(np.array([[0.0, 0], [0.25, 0], [0.5, 0], [0.75, 0]]))
    red_half = np.array([1, 0, 0, 0.5])
    # Straight RGBA interpolated (cairo's way): alpha 0.75 halfway from 0.5 to 1.
    assert np.allclose(got[0], red_half) and np.allclose(got[1], (red_half + BLUE) / 2)
    # At an edge of equal offsets the later stop wins.
    assert np.allclose(got[2], [0, 1, 0, 1]) and np.allclose(got[3], [0, 1, 0, 1])
    # A zero-length axis paints the last stop.
    assert np.allclose(linear('x1="0.5" x2="0.5"').colors_at(np.zeros((1, 2)), [0, 0, 1, 1]), BLUE)


def test_href_chains_inherit_attributes_and_stops():
    defs = gradients(
        f'<linearGradient id="stops" spreadMethod="reflect">{RED_BLUE}</linearGradient>'
        '<linearGradient id="geometry" xlink:href="#stops" gradientUnits="userSpaceOnUse" x1="0" x2="10"/>'
        '<linearGradient id="moved" xlink:href="#geometry" gradientTransform="translate(5,0)"/>'
        '<radialGradient id="round" xlink:href="#geometry" cx="0" cy="0" r="10"/>')
    g = read_gradient(defs, "moved", 64)
    # Stops from 'stops', reflect from 'stops', the axis from 'geometry', the transform its own.
    assert g.spread == "reflect" and g.units == "userSpaceOnUse"
    assert np.allclose(g.colors_at(np.array([[7.5, 0.0], [20.0, 0.0]])), [mix(0.25), mix(0.5)], atol=1e-12)
    # A radial gradient takes the linear one's stops and units, not its x1/x2.
    r = read_gradient(defs, "round", 64)
    assert r.kind == "radial" and np.allclose(r.colors_at(np.array([[6.0, 8.0]])), [mix(1.0)])
    with pytest.raises(GradientError, match="names no gradient"):
        read_gradient(defs, "missing", 64)
    loop = gradients('<linearGradient id="a" xlink:href="#b"/><linearGradient id="b" xlink:href="#a"/>')
    with pytest.raises(GradientError, match="no stops"):
        read_gradient(loop, "a", 64)
    chain = gradients(f'<linearGradient id="g0">{RED_BLUE}</linearGradient>'
                      + "".join(f'<linearGradient id="g{k}" xlink:href="#g{k - 1}"/>' for k in range(1, 10)))
    assert read_gradient(chain, "g9", 10).kind == "linear"
    with pytest.raises(GradientError, match="longer than 9 links") as e:
        read_gradient(chain, "g9", 9)
    assert e.value.chain_too_long


def test_bad_values_say_what_is_wrong():
    with pytest.raises(GradientError, match="spreadMethod='sideways'"):
        linear('spreadMethod="sideways"')
    with pytest.raises(GradientError, match="x1='left'"):
        linear('x1="left"')
    with pytest.raises(GradientError, match="stop-opacity 'half' is not a number"):
        linear("", '<stop offset="0" stop-color="#fff" stop-opacity="half"/>')
    with pytest.raises(GradientError, match="offset='1/2' is not a number"):
        linear("", '<stop offset="1/2" stop-color="#fff"/>')


# -- the import ----------------------------------------------------------------------------

def belly_colors(page_y):
    """The belly's gradient (sRGB) at page heights: t = (y - 150) / 170, three stops."""
    t = np.clip((np.asarray(page_y, dtype=float) - 150.0) / 170.0, 0.0, 1.0)
    offsets, colors = BELLY_STOPS
    return np.column_stack([np.interp(t, offsets, colors[:, k]) for k in range(3)])


@pytest.fixture(scope="module")
def imported():
    return import_drawing(BELLY)


def test_import_puts_the_base_views_gradient_at_the_vertices(imported):
    names = [p.name for p in imported.model.parts]
    body, belly, cheek = (imported.model.parts[names.index(n)] for n in ("body", "belly", "cheek"))
    assert body.vertex_colors is None
    assert not any("gradient" in w or "fill it otherwise" in w for w in imported.warnings), imported.warnings
    # Origin 200 200 (data-toon25d-origin): page y = 200 - model y.
    want = belly_colors(200.0 - belly.vertices[:, 1])
    # 8-bit hex in the source format.
    assert np.abs(belly.vertex_colors[:, :3] - want).max() <= 0.5 / 255 + 1e-9
    assert np.all(belly.vertex_colors[:, 3] == 1.0)
    # The part's own color is white: glTF's baseColorFactor x COLOR_0 is the gradient.
    assert np.allclose(belly.color, 1.0) and np.allclose(cheek.color, 1.0)
    assert cheek.vertex_colors is not None and np.ptp(cheek.vertex_colors[:, 0]) > 0.1
    # The document holds them as mesh.colors, and reads back.
    entry = next(p for p in imported.document["parts"] if p["name"] == "belly")
    assert len(entry["mesh"]["colors"]) == len(belly.vertices) and entry["mesh"]["colors"][0].startswith("#")


def test_another_views_fill_is_one_warning_per_part():
    data = BELLY.read_bytes()
    flat = data.replace(b'id="belly-r" inkscape:label="belly" style="fill:url(#bellyRight)"',
                        b'id="belly-r" inkscape:label="belly" style="fill:#ff0000"')
    result = import_drawing(flat)
    notes = [w for w in result.warnings if "belly" in w and "fill it otherwise" in w]
    assert len(notes) == 1 and "'right' (a flat color)" in notes[0], result.warnings
    # Every view plays the gradient: the right view's color is white, not the flat red (which the mesh's colors
    # would multiply).
    names = [p.name for p in result.model.parts]
    right = next(v for v in result.model.key_views if v.name == "right")
    assert np.allclose(right.colors[names.index("belly")], 1.0)
    # A gradient that does not move with its shape is another gradient.
    moved = data.replace(b'x1="210" y1="150" x2="210" y2="320"', b'x1="210" y1="100" x2="210" y2="200"')
    notes = [w for w in import_drawing(moved).warnings if "fill it otherwise" in w]
    assert len(notes) == 1 and "'right' (another gradient)" in notes[0]
    # A flat base view with a gradient elsewhere: that view plays the gradient's mean color.
    base_flat = data.replace(b'id="belly" inkscape:label="belly" style="fill:url(#bellyFront)"',
                             b'id="belly" inkscape:label="belly" style="fill:#ffffff"')
    result = import_drawing(base_flat)
    assert result.model.parts[names.index("belly")].vertex_colors is None
    right = next(v for v in result.model.key_views if v.name == "right")
    mean = right.colors[names.index("belly")]
    assert belly_colors(320).min() - 1e-9 <= mean[2] <= belly_colors(150).max() + 1e-9 and mean[2] < 0.6
    assert any("'right' (a gradient, played as its mean color)" in w for w in result.warnings)


def test_mesh_colors_in_the_source_format_are_checked(imported):
    doc = json.loads(json.dumps(imported.document))
    belly = next(p for p in doc["parts"] if p["name"] == "belly")
    belly["mesh"]["colors"] = belly["mesh"]["colors"][:-1]
    with pytest.raises(Exception, match=r"parts\[belly\]\.mesh\.colors: expected \d+ colors"):
        parse_model(doc)
    belly["mesh"]["colors"] = ["#00ff00"] * (len(belly["mesh"]["vertices"]) - 1) + ["green"]
    with pytest.raises(Exception, match=r"mesh\.colors\[\d+\]: expected '#rrggbb'"):
        parse_model(doc)


def test_radial_gradient_on_the_default_mesh(imported):
    """How far the default mesh's linear interpolation is from the gradient itself, inside each part.

    Measured (seeded points, 20 a triangle, 8-bit steps): belly (linear, 371 vertices, a kink at the 0.6
    stop) max 1.3, mean 0.03; cheek (radial with its focus off centre, 40 units wide, 34 vertices) max
    20.1, mean 1.8, 99th percentile 12.7, worst at the focus, where the gradient has a cone's tip; with
    --edge 4 (103 vertices) max 5.4, mean 0.5. The bounds are those figures with room for remeshing.
    """
    drawing_parts = _drawn_base_parts()
    rng = np.random.default_rng(7)
    worst = {}
    for part in imported.model.parts:
        if part.vertex_colors is None:
            continue
        g = drawing_parts[part.name].gradient
        page = part.vertices + np.array([200.0, -200.0])  # model to page, y up
        exact_at_vertices = g.colors(page)
        w = rng.dirichlet(np.ones(3), (len(part.triangles), 20))  # (F, 20, 3) barycentric weights
        tri = page[part.triangles]  # (F, 3, 2)
        points = np.einsum("fsk,fkd->fsd", w, tri).reshape(-1, 2)
        interpolated = np.einsum("fsk,fkc->fsc", w, exact_at_vertices[part.triangles]).reshape(-1, 4)
        worst[part.name] = float(np.abs(g.colors(points) - interpolated).max() * 255)
    print("interpolation error, 8-bit steps:", worst)
    assert worst["belly"] <= 3.0  # a linear gradient is linear between stops: only the kink at 0.6 costs
    assert worst["cheek"] <= 24.0  # coarse for a radial one: the measured 20.1, with room


def _drawn_base_parts():
    from toon25d.authoring.read_svg import read_svg_file

    drawing = read_svg_file(BELLY)
    return {p.name: p for p in drawing.poses[0].views[0].parts}


# -- the .glb and the runtime --------------------------------------------------------------

@pytest.fixture(scope="module")
def exported(imported, tmp_path_factory):
    path = tmp_path_factory.mktemp("gradient") / "belly.glb"
    export_model(imported.model, path)
    return path


def glb_json(path):
    data = Path(path).read_bytes()
    length = struct.unpack_from("<I", data, 12)[0]
    return json.loads(data[20:20 + length])


def test_color_0_is_linear_float_on_the_gradient_parts_only(imported, exported):
    doc = glb_json(exported)
    by_name = {m["name"]: m["primitives"][0]["attributes"] for m in doc["meshes"]}
    assert "COLOR_0" not in by_name["body"]
    for name in ("belly", "cheek"):
        acc = doc["accessors"][by_name[name]["COLOR_0"]]
        assert acc["type"] == "VEC3" and acc["componentType"] == 5126 and not acc.get("normalized")
    ch = load_character(exported)
    part = next(p for p in imported.model.parts if p.name == "belly")
    loaded = next(p for p in ch.parts if p.name == "belly")
    # Back through linear float32 to sRGB: float32 rounding only.
    assert np.abs(loaded.vertex_colors - part.vertex_colors).max() < 1e-5
    assert loaded.alpha_mode == "OPAQUE"


@pytest.mark.needs_node  # (the Khronos glTF-Validator runs in Node)
def test_validator_is_clean(exported):
    try:
        report = validate_glb(exported)
    except ValidatorUnavailable as e:
        pytest.fail(str(e))
    issues = report["issues"]
    # Infos only: the toon25d extension it cannot check, and the zero accessors of unchanged targets.
    assert issues["numErrors"] == 0 and issues["numWarnings"] == 0, issues["messages"]


def test_stop_opacity_makes_a_translucent_vec4(tmp_path):
    data = BELLY.read_bytes().replace(b'<stop offset="1" style="stop-color:#e8731c;stop-opacity:1"/>',
                                      b'<stop offset="1" style="stop-color:#e8731c;stop-opacity:0.4"/>')
    path = tmp_path / "belly.glb"
    export_model(import_drawing(data).model, path)
    doc = glb_json(path)
    belly = next(i for i, m in enumerate(doc["meshes"]) if m["name"] == "belly")
    acc = doc["accessors"][doc["meshes"][belly]["primitives"][0]["attributes"]["COLOR_0"]]
    assert acc["type"] == "VEC4" and acc["min"][3] == pytest.approx(0.4, abs=0.5 / 255) if "min" in acc else True
    assert doc["materials"][doc["meshes"][belly]["primitives"][0]["material"]]["alphaMode"] == "BLEND"
    ch = load_character(path)
    loaded = next(p for p in ch.parts if p.name == "belly")
    assert loaded.translucent and loaded.vertex_colors[:, 3].min() == pytest.approx(0.4, abs=1 / 255)


def test_loader_refuses_unnormalized_integer_colors(exported, tmp_path):
    from sample_files import pack_glb, split_glb

    doc, bin_chunk = split_glb(exported.read_bytes())
    belly = next(m for m in doc["meshes"] if m["name"] == "belly")
    index = belly["primitives"][0]["attributes"]["COLOR_0"]
    doc["accessors"][index]["componentType"] = 5121  # UNSIGNED_BYTE, not normalized
    doc["accessors"][index]["type"] = "VEC4"
    bad = tmp_path / "bad.glb"
    bad.write_bytes(pack_glb(doc, bin_chunk))
    with pytest.raises(Exception, match="COLOR_0 of integer components must be normalized"):
        load_character(bad)


def test_offscreen_render_follows_the_gradient(exported):
    """The runtime's render of the front key view against the gradient itself at points inside the belly.

    Bound: 4/255 per channel = 1.5/255 of the mesh's linear interpolation (measured above) + 0.5/255 of
    the source's 8-bit colors + 1/255 of the float32 linear round trip and the shader's 8-bit output,
    with 1/255 to spare.
    """
    ch = load_character(exported)
    off = Offscreen(ch, (320, 320), samples=4)
    frame = Player(ch).update(0, 0, 0, mode="limited")
    img = np.asarray(off.image(frame, (1, 1, 1, 1))).astype(float)
    off.release()
    page = np.array([[200.0, 165.0], [200.0, 200.0], [200.0, 240.0], [170.0, 252.0], [230.0, 252.0],
                     [200.0, 280.0], [185.0, 305.0]])
    model = np.column_stack([page[:, 0] - 200.0, 200.0 - page[:, 1]])
    pixels = np.round(off.camera.to_pixels(model * ch.model_scale, frame.root_roll)).astype(int)
    got = np.array([img[y, x, :3] for x, y in pixels])
    want = belly_colors(page[:, 1]) * 255
    assert np.abs(got - want).max() <= 4.0, np.abs(got - want).max(axis=1)
    # And it is a gradient, not one color: the top and the bottom differ by far more than the bound.
    assert np.abs(got[0] - got[-1]).max() > 100
