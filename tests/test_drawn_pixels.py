"""Key views as drawn (issue 20): toon25d's rendering of each view layer against Inkscape's own.

Every drawing under tests/data/drawn (one feature each, written by make_drawn.py) and the sample
frog go through `drawn_pixels.key_views`: one Inkscape call for all of a drawing's layers, one
import and bake. A view passes when at most `MAX_SHARE` of the character's pixels disagree by
more than `THRESHOLD` in a channel and at most `MAX_SOLID` of them form solid patches (the
module docstring of drawn_pixels.py says why those numbers); a failure writes the diff image.

A view that toon25d does not draw as drawn, by design, is a strict xfail naming why (the frog's
profile: its belly has a gradient of its own there, and the base view's gradient is the one that
plays); its test turns red (XPASS) the day that changes, and the mark must then be removed. The
view is also checked against what toon25d is documented to play there.

Line art also goes back to Inkscape: each stroked drawing's model through ``toon25d export-svg``
(strokes written back as strokes), Inkscape's rendering of the exported layers against toon25d's
key views of the model (`drawn_pixels.exported_key_views`).
"""
import runpy

import numpy as np
import pytest
from lxml import etree
from shapely import distance, points
from shapely.geometry import LinearRing

import drawn_pixels
from conftest import REPO
from drawn_pixels import INKSCAPE_NS, MAX_SHARE, SVG_NS, compare, inkscape_layers, key_views, mirror_about
from toon25d.authoring.boundary_loops import boundary_loops
from toon25d.core import euler_to_matrix, model_precompute, triangle_signed_areas

pytestmark = pytest.mark.needs_inkscape

DRAWN = REPO / "tests" / "data" / "drawn"
FROG = REPO / "samples" / "drawings" / "frog.svg"
FROG_SCRIPT = REPO / "samples" / "drawings" / "make_frog_svg.py"
# Undrawn views toon25d renders too, by drawing (one bake each): yaw -90 of the drawings without a left view.
LEFT = {"left": (-90.0, 0.0, 0.0, 0.0)}
EXTRA = {"no_left.svg": LEFT, "frog.svg": LEFT}
# An outline stays on its fill between the key views when every one of its vertices is within this many
# stroke widths of the fill's boundary: each part is blended on its own, and the frog's outlines drift up to
# 1.9 widths at mid-turn (measured: the belly 1.45, the feet 1.7-1.9; 0.5 at the key views, the strip's half
# width); the outline of the foot turned over in profile, made with its sides swapped, left it by 6.5.
OUTLINE_DRIFT = 2.5
# Yaws of that sweep, degrees: a full turn at pitch 0 in 5-degree steps (every key view of the frog and
# every turn-over between them).
SWEEP_YAWS = np.arange(0.0, 360.0, 5.0)


@pytest.fixture(scope="module")
def renders():
    """drawing path -> `drawn_pixels.KeyViews`, each drawing imported, baked and rendered once."""
    cache = {}

    def get(path):
        key = str(path)
        if key not in cache:
            cache[key] = key_views(path, extra=EXTRA.get(path.name))
        return cache[key]

    return get


def check_view(renders, path, view, tmp_path):
    views = renders(path)
    layer = f"layer-{view}"
    comparison = compare(views.inkscape[layer], views.toon25d[layer])
    share = drawn_pixels.check(comparison, f"{path.name} {view}", tmp_path / f"{path.stem}-{view}-diff.png")
    print(f"{path.name} {view}: {100 * share:.2f}% of {comparison.counted} pixels disagree, "
          f"{comparison.solid} solid")


def check_undrawn_left(renders, path, expected_right, tmp_path):
    """toon25d's yaw -90 of a drawing with no left view against `expected_right` mirrored about the turning point."""
    views = renders(path)
    expected = mirror_about(expected_right, views.page, (expected_right.shape[1], expected_right.shape[0]))
    comparison = compare(expected, views.toon25d["left"])
    share = drawn_pixels.check(comparison, f"{path.name} yaw -90", tmp_path / f"{path.stem}-left-diff.png")
    print(f"{path.name} left: {100 * share:.2f}% of {comparison.counted} pixels disagree, {comparison.solid} solid")


# ---------------------------------------------------------------- the drawings are their script's
def test_drawings_are_what_their_scripts_write():
    made = runpy.run_path(str(DRAWN / "make_drawn.py"))["drawings"]()
    for name, data in made.items():
        assert (DRAWN / name).read_bytes() == data, f"{name} is stale: run tests/data/drawn/make_drawn.py"
    frog = runpy.run_path(str(REPO / "samples" / "drawings" / "make_frog_svg.py"))["build"]()
    assert FROG.read_text() == frog, "frog.svg is stale: run samples/drawings/make_frog_svg.py"


def test_the_frog_is_the_issues_frog():
    text = FROG.read_text()
    layers = [line.split('inkscape:label="')[1].split('"')[0] for line in text.splitlines()
              if 'inkscape:groupmode="layer"' in line]
    assert layers == ["front", "right", "back", "top"]
    front = text[text.index('id="layer-front"'):text.index('id="layer-right"')]
    labels = {line.split('inkscape:label="')[1].split('"')[0] for line in front.splitlines() if "inkscape:label" in line}
    assert len(labels - {"front"}) == 17
    # Every shape of every view outlined, 2-3 px; the smile an open line; the belly a gradient.
    shapes = text.count("<ellipse") + text.count("<path")
    assert text.count("stroke:#1f2d16;stroke-width:") == shapes == 17 * 4
    assert "stroke-linecap:round" in text and 'xlink:href="#belly-stops"' in text
    assert text.count('<g id="f-eye') == 2 and text.count('<g id="f-pupil') == 2


# ---------------------------------------------------------------- the harness itself
def test_the_same_rendering_agrees(renders):
    image = renders(DRAWN / "plain.svg").inkscape["layer-front"]
    c = compare(image, image)
    assert c.share == 0.0 and c.solid == 0 and c.counted > 10_000


@pytest.mark.parametrize("which", ["inkscape", "toon25d"])
def test_a_rendering_shifted_by_3_pixels_fails(renders, tmp_path, which):
    views = renders(DRAWN / "plain.svg")
    image = getattr(views, which)["layer-front"]
    shifted = np.full_like(image, 255)
    shifted[:, 3:] = image[:, :-3]
    diff = tmp_path / "shifted-diff.png"
    with pytest.raises(AssertionError, match="disagree"):
        drawn_pixels.check(compare(views.inkscape["layer-front"], shifted), "shifted", diff)
    assert diff.exists()
    # Well over the limit, not at its edge: a 3-pixel shift of Bean's outline is about 5% of its pixels.
    assert compare(views.inkscape["layer-front"], shifted).share > 3 * MAX_SHARE


def test_a_missing_small_part_fails(renders, tmp_path):
    """An eye painted over with the body's color is under 2% of the pixels, but a solid patch."""
    front = renders(DRAWN / "plain.svg").inkscape["layer-front"]
    image = front.copy()
    skin = image[200, 150].copy()
    eye = (np.abs(image.astype(int) - (0x14, 0x14, 0x14)).max(axis=-1) < 8)
    eye[:, 150:] = False                               # only the eye on screen left
    image[eye] = skin
    with pytest.raises(AssertionError, match="solid"):
        drawn_pixels.check(compare(front, image), "no eye", tmp_path / "d.png")


def test_mirroring_about_the_turning_point(renders):
    views = renders(DRAWN / "plain.svg")
    front = views.inkscape["layer-front"]
    size = (front.shape[1], front.shape[0])
    assert np.array_equal(mirror_about(mirror_about(front, views.page, size), views.page, size), front)
    # Bean's front is symmetric about x = 150, the turning point: its mirror image is itself,
    # up to antialiasing (cairo's coverage is not exactly symmetric).
    assert compare(front, mirror_about(front, views.page, size)).share < 0.002


def test_the_turning_point_is_the_importers(renders):
    assert renders(DRAWN / "plain.svg").page.origin == (150.0, 166.0)  # the front view's box: x 59..241, y 60..272
    assert drawn_pixels.read_page(DRAWN / "gradients.svg").origin == (150.0, 166.0)


# ---------------------------------------------------------------- key views against Inkscape
@pytest.mark.parametrize("view", ["front", "right", "back", "top"])
def test_plain_fills(renders, tmp_path, view):
    check_view(renders, DRAWN / "plain.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right"])
def test_strokes(renders, tmp_path, view):
    check_view(renders, DRAWN / "strokes.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right"])
def test_gradients(renders, tmp_path, view):
    check_view(renders, DRAWN / "gradients.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right"])
def test_mirrored_parts(renders, tmp_path, view):
    check_view(renders, DRAWN / "mirrored.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "back", "right", "top"])
def test_surface_parts(renders, tmp_path, view):
    check_view(renders, DRAWN / "surface.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right", "back"])
def test_no_left_key_views(renders, tmp_path, view):
    check_view(renders, DRAWN / "no_left.svg", view, tmp_path)


def test_the_undrawn_left_side_is_the_right_side_mirrored(renders, tmp_path):
    path = DRAWN / "no_left.svg"
    check_undrawn_left(renders, path, renders(path).inkscape["layer-right"], tmp_path)


# The frog's profile fills the belly with a gradient of its own (its highlight 8 px toward the nose, its
# radius not squashed with the belly); toon25d plays the base view's gradient in every view, as documented,
# with a warning that names the view. The belly's nose side then disagrees (about 1%, 64 solid pixels).
OWN_GRADIENT = pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the frog's profile has a belly gradient of its own, and the base view's is the one that plays"))


@pytest.mark.parametrize("view", ["front", pytest.param("right", marks=OWN_GRADIENT), "back", "top"])
def test_the_frog(renders, tmp_path, view):
    check_view(renders, FROG, view, tmp_path)


@pytest.fixture(scope="module")
def frog_profile_as_played(tmp_path_factory):
    """Inkscape's rendering of the frog's profile with the belly's gradient carried along from the front
    (`make_frog_svg.gradients(carried=True)`): what toon25d is documented to play there."""
    text = runpy.run_path(str(FROG_SCRIPT))["build"](carried_gradient=True)
    path = tmp_path_factory.mktemp("frog") / "frog-carried.svg"
    path.write_text(text)
    return inkscape_layers(path, ["layer-right"])["layer-right"]


def test_the_frog_profile_with_the_gradient_toon25d_plays(renders, frog_profile_as_played, tmp_path):
    """Everything in the profile but the belly's own gradient (outlines, the smile, the feet turned over,
    the stacking) as drawn."""
    views = renders(FROG)
    comparison = compare(frog_profile_as_played, views.toon25d["layer-right"])
    share = drawn_pixels.check(comparison, "frog.svg right (front gradient carried)", tmp_path / "frog-right-diff.png")
    print(f"frog.svg right, the gradient carried: {100 * share:.2f}% of {comparison.counted} pixels disagree, "
          f"{comparison.solid} solid")


def test_the_frogs_undrawn_left_side_is_its_profile_mirrored(renders, frog_profile_as_played, tmp_path):
    check_undrawn_left(renders, FROG, frog_profile_as_played, tmp_path)


def test_outlines_stay_on_their_fills_between_the_views(renders):
    """Between the key views each outline is blended on its own: it must stay round its fill, a turned-over
    one (the frog's feet, mirrored in profile and from behind) included."""
    model = renders(FROG).model
    solver = model_precompute(model)
    shapes = solver.evaluate(np.stack([euler_to_matrix(yaw, 0.0, 0.0) for yaw in SWEEP_YAWS])).shapes
    index = {part.name: i for i, part in enumerate(model.parts)}
    outlines = [(i, index[part.line["of"]]) for i, part in enumerate(model.parts)
                if part.line is not None and "of" in part.line]
    right = next(v for v in model.key_views if v.name == "right")
    assert len(outlines) == 16                        # every part but the smile (a line) is outlined
    assert np.all(triangle_signed_areas(right.shapes[index["foot_r"]], model.parts[index["foot_r"]].triangles) < 0)
    worst = {}
    for o, f in outlines:
        loops = boundary_loops(model.parts[f].triangles)
        width = model.parts[o].line["width"]
        drift = [np.min([distance(LinearRing(fill[loop]), points(outline)) for loop in loops], axis=0).max() / width
                 for fill, outline in zip(shapes[f], shapes[o])]
        worst[model.parts[o].name] = (max(drift), float(SWEEP_YAWS[int(np.argmax(drift))]))
    print({name: f"{d:.2f} widths at yaw {yaw:g}" for name, (d, yaw) in worst.items()})
    far = {name: d for name, d in worst.items() if d[0] > OUTLINE_DRIFT}
    assert not far, f"outlines off their fills by more than {OUTLINE_DRIFT} stroke widths (widths, yaw): {far}"
    # The feet turn over (mirrored in profile) and their outlines with them.
    assert worst["foot_r_outline"][0] < OUTLINE_DRIFT and worst["foot_l_outline"][0] < OUTLINE_DRIFT


# ---------------------------------------------------------------- round trips through export-svg
@pytest.fixture(scope="module")
def exported(renders, tmp_path_factory):
    """drawing path -> (exported drawing, its page, Inkscape images, toon25d images) of its model through
    `toon25d export-svg`."""
    cache = {}

    def get(path):
        key = str(path)
        if key not in cache:
            cache[key] = drawn_pixels.exported_key_views(renders(path), tmp_path_factory.mktemp(path.stem))
        return cache[key]

    return get


@pytest.mark.parametrize("view", ["front", "right", "left"])
def test_strokes_round_trip_through_export_svg(exported, tmp_path, view):
    """strokes.svg's outlines, smile and brows written back as strokes: Inkscape draws the exported drawing
    as toon25d draws the model (left: the view toon25d made from the right one, mirrored)."""
    _, page, inkscape, toon = exported(DRAWN / "strokes.svg")
    (layer,) = [layer for layer, v in page.views.items() if v.name == view]
    comparison = compare(inkscape[layer], toon[layer])
    share = drawn_pixels.check(comparison, f"strokes.svg through export-svg, {view}",
                               tmp_path / f"strokes-exported-{view}-diff.png")
    print(f"strokes.svg through export-svg, {view}: {100 * share:.2f}% of {comparison.counted} pixels disagree, "
          f"{comparison.solid} solid")


def _strokes_by_label(svg_path, layer_label):
    """label -> (stroke width, cap) of every visible element drawn with a stroke in one layer; labels of the rest."""
    root = etree.parse(str(svg_path)).getroot()
    (layer,) = [g for g in root.iter(f"{{{SVG_NS}}}g") if g.get(f"{{{INKSCAPE_NS}}}label") == layer_label]
    out = {}
    for element in layer:
        style = dict(s.split(":", 1) for s in element.get("style", "").split(";") if ":" in s)
        if style.get("display") == "none":
            continue
        stroked = style.get("stroke", "none") != "none"
        out[element.get(f"{{{INKSCAPE_NS}}}label")] = ((float(style["stroke-width"]), style.get("stroke-linecap", "butt"))
                                                       if stroked else None)
    return out


@pytest.mark.parametrize("view, strokes", [("front", 10), ("right", 8)])
def test_the_exported_drawing_writes_the_strokes_back(exported, view, strokes):
    """Every drawn stroke comes back as a stroke on its own element (no outline part of its own), with its
    width and cap."""
    svg_path, _, _, _ = exported(DRAWN / "strokes.svg")
    drawn, written = _strokes_by_label(DRAWN / "strokes.svg", view), _strokes_by_label(svg_path, view)
    # Front: 7 outlined shapes, the smile and 2 brows; the profile hides an eye and a brow.
    assert sum(v is not None for v in drawn.values()) == strokes
    assert written == drawn
