"""Key views as drawn (issue 20): toon25d's rendering of each view layer against Inkscape's own.

Every drawing under tests/data/drawn (one feature each, written by make_drawn.py) and the sample
frog go through `drawn_pixels.key_views`: one Inkscape call for all of a drawing's layers, one
import and bake. A view passes when at most `MAX_SHARE` of the character's pixels disagree by
more than `THRESHOLD` in a channel and at most `MAX_SOLID` of them form solid patches (the
module docstring of drawn_pixels.py says why those numbers); a failure writes the diff image.

Views that need a feature of issue 20 that is not built yet are strict xfails: the test turns
red (XPASS) the day the feature lands, and the mark must then be removed.
"""
import runpy

import numpy as np
import pytest

import drawn_pixels
from conftest import REPO
from drawn_pixels import MAX_SHARE, compare, key_views, mirror_about
from toon25d.authoring import DrawingError

pytestmark = pytest.mark.needs_inkscape

DRAWN = REPO / "tests" / "data" / "drawn"
FROG = REPO / "samples" / "drawings" / "frog.svg"
# Undrawn views toon25d renders too, by drawing (one bake each): yaw -90 of the drawing without a left view.
EXTRA = {"no_left.svg": {"left": (-90.0, 0.0, 0.0, 0.0)}}
# What an unbuilt feature's test may raise: the comparison's own failure, or the import's refusal.
NOT_BUILT = (AssertionError, DrawingError)


def not_built(feature):
    return pytest.mark.xfail(strict=True, raises=NOT_BUILT, reason=f"issue 20: {feature} not built yet")


@pytest.fixture(scope="module")
def renders():
    """drawing path -> (page, Inkscape images, toon25d images), each drawing imported and rendered once."""
    cache = {}

    def get(path):
        key = str(path)
        if key not in cache:
            try:
                cache[key] = key_views(path, extra=EXTRA.get(path.name))
            except DrawingError as e:
                cache[key] = e
        if isinstance(cache[key], DrawingError):
            raise cache[key]
        return cache[key]

    return get


def check_view(renders, path, view, tmp_path):
    page, inkscape, toon = renders(path)
    layer = f"layer-{view}"
    comparison = compare(inkscape[layer], toon[layer])
    share = drawn_pixels.check(comparison, f"{path.name} {view}", tmp_path / f"{path.stem}-{view}-diff.png")
    print(f"{path.name} {view}: {100 * share:.2f}% of {comparison.counted} pixels disagree, "
          f"{comparison.solid} solid")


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
    _, inkscape, _ = renders(DRAWN / "plain.svg")
    image = inkscape["layer-front"]
    c = compare(image, image)
    assert c.share == 0.0 and c.solid == 0 and c.counted > 10_000


@pytest.mark.parametrize("which", ["inkscape", "toon25d"])
def test_a_rendering_shifted_by_3_pixels_fails(renders, tmp_path, which):
    _, inkscape, toon = renders(DRAWN / "plain.svg")
    image = (inkscape if which == "inkscape" else toon)["layer-front"]
    shifted = np.full_like(image, 255)
    shifted[:, 3:] = image[:, :-3]
    diff = tmp_path / "shifted-diff.png"
    with pytest.raises(AssertionError, match="disagree"):
        drawn_pixels.check(compare(inkscape["layer-front"], shifted), "shifted", diff)
    assert diff.exists()
    # Well over the limit, not at its edge: a 3-pixel shift of Bean's outline is about 5% of its pixels.
    assert compare(inkscape["layer-front"], shifted).share > 3 * MAX_SHARE


def test_a_missing_small_part_fails(renders, tmp_path):
    """An eye painted over with the body's color is under 2% of the pixels, but a solid patch."""
    _, inkscape, _ = renders(DRAWN / "plain.svg")
    image = inkscape["layer-front"].copy()
    skin = image[200, 150].copy()
    eye = (np.abs(image.astype(int) - (0x14, 0x14, 0x14)).max(axis=-1) < 8)
    eye[:, 150:] = False                               # only the eye on screen left
    image[eye] = skin
    with pytest.raises(AssertionError, match="solid"):
        drawn_pixels.check(compare(inkscape["layer-front"], image), "no eye", tmp_path / "d.png")


def test_mirroring_about_the_turning_point(renders):
    page, inkscape, _ = renders(DRAWN / "plain.svg")
    front = inkscape["layer-front"]
    size = (front.shape[1], front.shape[0])
    assert np.array_equal(mirror_about(mirror_about(front, page, size), page, size), front)
    # Bean's front is symmetric about x = 150, the turning point: its mirror image is itself,
    # up to antialiasing (cairo's coverage is not exactly symmetric).
    assert compare(front, mirror_about(front, page, size)).share < 0.002


def test_the_turning_point_is_the_importers(renders):
    page, _, _ = renders(DRAWN / "plain.svg")
    assert page.origin == (150.0, 166.0)              # the front view's box: x 59..241, y 60..272
    assert drawn_pixels.read_page(DRAWN / "gradients.svg").origin == (150.0, 166.0)


# ---------------------------------------------------------------- key views against Inkscape
@pytest.mark.parametrize("view", ["front", "right", "back", "top"])
def test_plain_fills(renders, tmp_path, view):
    check_view(renders, DRAWN / "plain.svg", view, tmp_path)


@not_built("line art (strokes, open stroked lines)")
@pytest.mark.parametrize("view", ["front", "right"])
def test_strokes(renders, tmp_path, view):
    check_view(renders, DRAWN / "strokes.svg", view, tmp_path)


@not_built("gradient fills")
@pytest.mark.parametrize("view", ["front", "right"])
def test_gradients(renders, tmp_path, view):
    check_view(renders, DRAWN / "gradients.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right"])
def test_mirrored_parts(renders, tmp_path, view):
    check_view(renders, DRAWN / "mirrored.svg", view, tmp_path)


@pytest.mark.parametrize("view", [
    "front", "back",
    pytest.param("right", marks=not_built("stacking as drawn (pupils on the eyes in profile)")),
    pytest.param("top", marks=not_built("stacking as drawn (the nose on the head from above)")),
])
def test_surface_parts(renders, tmp_path, view):
    check_view(renders, DRAWN / "surface.svg", view, tmp_path)


@pytest.mark.parametrize("view", ["front", "right", "back"])
def test_no_left_key_views(renders, tmp_path, view):
    check_view(renders, DRAWN / "no_left.svg", view, tmp_path)


@not_built("unseen sides mirrored")
def test_the_undrawn_left_side_is_the_right_side_mirrored(renders, tmp_path):
    path = DRAWN / "no_left.svg"
    page, inkscape, toon = renders(path)
    right = inkscape["layer-right"]
    expected = mirror_about(right, page, (right.shape[1], right.shape[0]))
    comparison = compare(expected, toon["left"])
    share = drawn_pixels.check(comparison, "no_left.svg yaw -90", tmp_path / "no_left-left-diff.png")
    print(f"no_left.svg left: {100 * share:.2f}%, {comparison.solid} solid")


@not_built("line art (the frog's outlines and its smile)")
@pytest.mark.parametrize("view", ["front", "right", "back", "top"])
def test_the_frog(renders, tmp_path, view):
    check_view(renders, FROG, view, tmp_path)
