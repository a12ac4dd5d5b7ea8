"""Parts that turn over: an outline drawn mirrored in a view (Inkscape's Flip Horizontal) is the part turned over.

What is proved: a part flipped in the side view (a path with its coordinates flipped, an ellipse
kept flipped by ``scale(-1,1)``, a path under Inkscape's ``matrix(-1,0,0,1,tx,0)``) imports with
every triangle of that view clockwise, the key views come back exactly, its signed area goes from
positive through zero (edge-on) to negative along the yaw sweep, no start-node warning is given,
while a real start-node offset in a mirrored outline is still warned about; an outline that cannot
be laid either way is refused with the drawn nodes near the flipped triangles, in page units y down.
Parts that are not mirrored blend exactly as before (bit for bit).
"""
import re

import numpy as np
import pytest

from toon25d.authoring import DrawingError, import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.core import (arap_blend_precompute, arap_system_precompute, euler_to_matrix, model_precompute,
                          polar_2x2, triangle_signed_areas)
from toon25d.core.polar_2x2 import signed_polar_2x2

# A foot pointing left (toe at page x 150, heel at 230), page units, y down: five nodes.
FOOT = [(230.0, 300.0), (200.0, 272.0), (150.0, 285.0), (150.0, 312.0), (225.0, 315.0)]
# A boot (an L: heel up at the right, toe to the left): no turn lays it onto its mirror image.
BOOT = [(230.0, 255.0), (230.0, 315.0), (130.0, 315.0), (130.0, 292.0), (195.0, 285.0), (195.0, 255.0)]
# The page x the flipped copies are mirrored about.
FLIP_AT = 190.0
BODY = '<rect inkscape:label="body" id="body-{}" x="150" y="100" width="100" height="170" fill="#3366cc"/>'


def svg(body):
    return ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" '
            f'width="400" height="400" viewBox="0 0 400 400">{body}</svg>').encode()


def layer(label, body):
    return f'<g inkscape:groupmode="layer" id="L{label.split()[0]}" inkscape:label="{label}">{body}</g>'


def path_d(nodes):
    """A closed path through `nodes`, each side bulging a little (Bezier), so the outline is curved."""
    pts = np.asarray(nodes, dtype=float)
    c = pts.mean(axis=0)
    d = f"M {pts[0, 0]:g},{pts[0, 1]:g} "
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        out = (a + b) / 2 - c
        m1, m2 = a + (b - a) / 3 + 0.15 * out, a + 2 * (b - a) / 3 + 0.15 * out
        d += f"C {m1[0]:g},{m1[1]:g} {m2[0]:g},{m2[1]:g} {b[0]:g},{b[1]:g} "
    return d + "Z"


def flipped(nodes, at=FLIP_AT):
    """What Flip Horizontal writes into a path's d: every x mirrored, the nodes in the same order."""
    return [(2 * at - x, y) for x, y in nodes]


def foot(ident, d, extra=""):
    return f'<path inkscape:label="foot" id="{ident}" style="fill:#884422" d="{d}" {extra}/>'


def ellipse(ident, cx, extra=""):
    return f'<ellipse inkscape:label="foot" id="{ident}" cx="{cx}" cy="300" rx="40" ry="15" fill="#884422" {extra}/>'


def drawing(front_foot, side_foot, side="right"):
    return svg(layer("front", BODY.format(1) + front_foot) + layer(side, BODY.format(2) + side_foot))


CASES = {
    # The foot fits its mirror image far better than itself only up to 6% RMS: its nodes tell.
    "path": lambda: drawing(foot("f1", path_d(FOOT)), foot("f2", path_d(flipped(FOOT)))),
    # The boot's shape tells alone.
    "boot": lambda: drawing(foot("f1", path_d(BOOT)), foot("f2", path_d(flipped(BOOT)))),
    # Inkscape keeps a flipped ellipse an ellipse, under a transform (its cx negated).
    "ellipse": lambda: drawing(ellipse("e1", 180), ellipse("e2", -200, 'transform="scale(-1,1)"')),
    "matrix": lambda: drawing(foot("f1", path_d(FOOT)),
                              foot("f2", path_d(FOOT), f'transform="matrix(-1,0,0,1,{2 * FLIP_AT:g},0)"')),
}


def foot_index(model):
    return [p.name for p in model.parts].index("foot")


def sweep(model, solver, yaws):
    """The foot's signed area and x extent along a yaw sweep."""
    i = foot_index(model)
    sol = solver.evaluate(np.stack([euler_to_matrix(y, 0.0, 0.0) for y in yaws]))
    shapes = sol.shapes[i]
    return triangle_signed_areas(shapes, model.parts[i].triangles).sum(axis=1), np.ptp(shapes[..., 0], axis=1)


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_flipped_part_imports_turned_over_and_its_key_views_come_back(case):
    result = import_drawing(CASES[case]())
    model = result.model
    i = foot_index(model)
    views = {v.name: v for v in model.key_views}
    areas = triangle_signed_areas(views["right"].shapes[i], model.parts[i].triangles)
    # Every triangle reflected alike: the mesh laid onto the mirrored outline, then mirrored.
    assert areas.max() < 0
    assert result.document["views"][1]["parts"]["foot"]["mirrored"] is True
    assert "mirrored" not in result.document["views"][1]["parts"]["body"]
    # The outline is where it was drawn: the 0.5% of the height.
    assert result.outline_distance < 0.005
    assert not any("start" in w for w in result.warnings), result.warnings
    sol = model_precompute(model).evaluate(np.stack([v.rotation for v in model.key_views]))
    for j, view in enumerate(model.key_views):
        for k in range(len(model.parts)):
            # Key views are the model's shapes: exact up to the global solve's rounding.
            assert np.abs(sol.shapes[k][j] - view.shapes[k]).max() < 1e-9 * model.height


@pytest.mark.parametrize("case", sorted(CASES))
def test_between_the_views_the_part_turns_over_through_edge_on(case):
    model = import_drawing(CASES[case]()).model
    solver = model_precompute(model)
    yaws = np.linspace(0.0, 90.0, 31)
    area, width = sweep(model, solver, yaws)
    assert area[0] > 0 and area[-1] < 0
    # One sign change, and the area falls all the way (a turn, not a wobble): rounding-level steps allowed.
    assert np.all(np.diff(area) < 1e-9 * abs(area[0]))
    (k,) = np.flatnonzero(np.diff(np.sign(area)))
    # Near the middle: the two views' weights are alike there (a view made for the undrawn side pulls a little).
    assert 35.0 <= yaws[k] and yaws[k + 1] <= 55.0
    # Where the area is zero the part is edge-on: bisect the yaw down to where the area changes sign.
    lo, hi = float(yaws[k]), float(yaws[k + 1])
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        if sweep(model, solver, [mid])[0][0] > 0:
            lo = mid
        else:
            hi = mid
    # The width there: the least-squares global step cannot make a field of zero-width maps exact where
    # the stretch varies over the part (6e-6 of the height measured); the bisection adds 2^-40 of 3 degrees.
    assert sweep(model, solver, [lo])[1][0] < 1e-4 * model.height
    # The width shrinks to zero and grows back: the part turns about the vertical axis, not spinning.
    assert width[0] == pytest.approx(width[-1], rel=0.05)


def test_a_turned_over_part_round_trips_through_export_svg():
    model = import_drawing(CASES["boot"]()).model
    again = import_drawing(export_svg(model))
    i = foot_index(model)
    assert again.document["views"][1]["parts"]["foot"]["mirrored"] is True
    for va, vb in zip(model.key_views, again.model.key_views):
        # The kept vertices come back (run the other way round): the round trip's 1e-6 of the height.
        assert np.abs(va.shapes[i] - vb.shapes[i]).max() < 1e-6 * model.height


def test_a_shifted_start_in_a_mirrored_outline_is_still_warned_about():
    # The flipped boot, its path started two nodes along (its shape says it is mirrored, not its nodes).
    shifted = flipped(BOOT)[2:] + flipped(BOOT)[:2]
    result = import_drawing(drawing(foot("f1", path_d(BOOT)), foot("f2", path_d(shifted))))
    spin = [w for w in result.warnings if "start" in w]
    assert len(spin) == 1 and "drawn mirrored" in spin[0] and "part 'foot'" in spin[0], result.warnings
    # Still turned over.
    model = result.model
    i = foot_index(model)
    assert triangle_signed_areas(model.key_views[1].shapes[i], model.parts[i].triangles).max() < 0


def test_seen_from_behind_a_flipped_ellipse_is_not_turned_over_nor_warned_about():
    # A back view made by flipping: every outline from behind is the front's mirror image (a volume).
    result = import_drawing(drawing(ellipse("e1", 180), ellipse("e2", -200, 'transform="scale(-1,1)"'), side="back"))
    model = result.model
    i = foot_index(model)
    assert triangle_signed_areas(model.key_views[1].shapes[i], model.parts[i].triangles).min() > 0
    assert not any("start" in w for w in result.warnings), result.warnings
    assert "mirrored" not in result.document["views"][1]["parts"]["foot"]


@pytest.mark.parametrize("word, turned", [("false", False), ("true", True)])
def test_the_reading_can_be_forced_on_the_element(word, turned):
    data = drawing(ellipse("e1", 180), ellipse("e2", -200, f'transform="scale(-1,1)" data-toon25d-mirrored="{word}"'))
    model = import_drawing(data).model
    i = foot_index(model)
    areas = triangle_signed_areas(model.key_views[1].shapes[i], model.parts[i].triangles)
    assert (areas.max() < 0) if turned else (areas.min() > 0)


def test_parts_not_drawn_mirrored_are_not_turned_over():
    # The same foot, squashed and moved in the side view: plainly not mirrored.
    squashed = [(x * 0.8 + 30, y) for x, y in FOOT]
    result = import_drawing(drawing(foot("f1", path_d(FOOT)), foot("f2", path_d(squashed))))
    assert not any(e.get("mirrored") for v in result.document["views"] for e in v["parts"].values())


def test_an_outline_that_cannot_be_laid_either_way_names_its_nodes_in_page_units():
    bar = "M 100,190 L 300,190 L 300,210 L 100,210 Z"
    # The bar folded into a tight hairpin: its inner corners are at (240, 110) and (240, 240).
    hairpin = [(150, 100), (250, 100), (250, 250), (150, 250), (150, 240), (240, 240), (240, 110), (150, 110)]
    u = "M " + " L ".join(f"{x},{y}" for x, y in hairpin) + " Z"
    tall = '<rect inkscape:label="body" id="r{}" x="20" y="20" width="40" height="360" fill="blue"/>'
    data = svg(layer("front", tall.format(1) + f'<path inkscape:label="bar" id="b1" d="{bar}" fill="red"/>')
               + layer("right", tall.format(2) + f'<path inkscape:label="bar" id="b2" d="{u}" fill="red"/>'))
    with pytest.raises(DrawingError) as err:
        import_drawing(data)
    problems = [str(p) for p in err.value.problems]
    # The right view, and the left view made from it when no left is drawn: both name the drawn nodes.
    assert "view 'right' > part 'bar' (#b2)" in problems[0]
    for problem in problems:
        assert "flipping" in problem and "hint:" in problem and "#b2" in problem
        named = [(float(x), float(y)) for x, y in re.findall(r"\((-?[\d.]+), (-?[\d.]+)\)", problem)]
        # Every place named is one of the drawn nodes, as the page has it (y down), to the printed 0.1.
        assert named and all(min(np.hypot(x - hx, y - hy) for hx, hy in hairpin) < 0.06 for x, y in named)
        # The nearest to most flipped triangles comes first: an inner corner of the fold.
        assert named[0] in [(240.0, 110.0), (240.0, 240.0)]


# -- the blend -------------------------------------------------------------------

def test_signed_polar_is_polar_bit_for_bit_where_det_is_positive_and_inverts_where_negative():
    rng = np.random.default_rng(7)
    M = rng.normal(size=(500, 2, 2))
    theta, S, side = signed_polar_2x2(M)
    det = np.linalg.det(M)
    assert np.array_equal(side, np.where(det < 0, -1.0, 1.0))
    t0, s0 = polar_2x2(M[det > 0])
    assert np.array_equal(theta[det > 0], t0) and np.array_equal(S[det > 0], s0)
    # M = R(theta) S diag(side, 1), S positive definite.
    c, s = np.cos(theta), np.sin(theta)
    R = np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)
    Sm = np.stack([np.stack([S[:, 0], S[:, 1]], -1), np.stack([S[:, 1], S[:, 2]], -1)], -2)
    back = R @ Sm @ np.stack([np.diag([f, 1.0]) for f in side])
    np.testing.assert_allclose(back, M, atol=1e-12)  # rounding of a few products of O(1) numbers
    assert np.all(S[:, 0] * S[:, 2] - S[:, 1] ** 2 > 0) and np.all(S[:, 0] > 0)
    # The angles keep the input's memory layout (a key's maps come strided from a broadcast product):
    # a later product of them then rounds the same, so the samples' bakes keep their bits.
    strided = np.abs(rng.normal(size=(30, 4, 2, 2))).transpose(1, 0, 2, 3) + 2 * np.eye(2)
    t_old, t_new = polar_2x2(strided)[0], signed_polar_2x2(strided)[0]
    weights = rng.uniform(size=30)
    assert t_new.strides == t_old.strides and np.array_equal(t_new @ weights, t_old @ weights)


def disc(rings=2, sectors=10):
    pts = [[0.0, 0.0]]
    for r in range(1, rings + 1):
        for k in range(sectors):
            a = 2 * np.pi * k / sectors
            pts.append([r * np.cos(a) / rings, r * np.sin(a) / rings])
    pts = np.array(pts)
    from scipy.spatial import Delaunay
    tri = Delaunay(pts).simplices
    tri = np.where((triangle_signed_areas(pts, tri) < 0)[:, None], tri[:, [0, 2, 1]], tri)
    return pts, tri


def test_a_turned_over_key_blends_through_zero_width_and_plain_keys_are_untouched():
    v, t = disc()
    stretched = v * [1.5, 0.8]
    system = arap_system_precompute(v, t)
    # Without turn_over a mirrored key is still refused.
    with pytest.raises(ValueError, match="flipped"):
        arap_blend_precompute(system, np.stack([v, stretched * [-1.0, 1.0]]))
    blend = arap_blend_precompute(system, np.stack([v, stretched * [-1.0, 1.0]]), turn_over=True)
    assert blend.turns_over and list(blend.key_sides) == [1.0, -1.0]
    w = np.column_stack([1 - np.linspace(0, 1, 21), np.linspace(0, 1, 21)])
    shapes = blend.solve(w)
    np.testing.assert_allclose(shapes[0], v, atol=1e-12)  # key shapes exact: the maps reproduce them
    np.testing.assert_allclose(shapes[-1], stretched * [-1.0, 1.0], atol=1e-12)
    # Halfway the width is exactly zero (the side factor is 0); the area falls monotonically through it.
    assert np.ptp(shapes[10][:, 0]) < 1e-12
    area = triangle_signed_areas(shapes, t).sum(axis=1)
    assert np.all(np.diff(area) < 0) and area[9] > 0 > area[11]
    # A pose without a turned-over key takes exactly the old path: sides all 1, maps the same bits.
    plain = arap_blend_precompute(system, np.stack([v, stretched]), turn_over=True)
    assert not plain.turns_over
    before = arap_blend_precompute(system, np.stack([v, stretched]))
    assert np.array_equal(plain.blend_maps(w), before.blend_maps(w))
    assert np.array_equal(plain.solve(w), before.solve(w))


# -- the frog: turned over behind and on the undrawn side ------------------------------------------

FROG = "samples/drawings/frog.svg"


def turn_of(rest, shape):
    """The turn (degrees) of the best linear map from `rest` (n, 2) to `shape` (n, 2), a reflection
    taken out first, and whether there was one."""
    a = np.linalg.lstsq(rest - rest.mean(axis=0), shape - shape.mean(axis=0), rcond=None)[0].T
    side = 1.0 if np.linalg.det(a) >= 0 else -1.0
    u, _, vt = np.linalg.svd(a @ np.diag([side, 1.0]))
    r = u @ vt
    return float(np.degrees(np.arctan2(r[1, 0], r[0, 0]))), side < 0


@pytest.fixture(scope="module")
def frog():
    from pathlib import Path
    return import_drawing((Path(__file__).resolve().parents[1] / FROG).read_bytes())


def test_the_frogs_feet_turn_over_behind_and_on_the_mirrored_side_as_in_profile(frog):
    # foot_r is drawn flipped in the right view; the back sees both feet mirrored, and the made left
    # view is the right one mirrored: the feet read turned over where their neighbours have them so.
    turned = {v["name"]: sorted(k for k, e in v["parts"].items() if e.get("mirrored") and "outline" not in k)
              for v in frog.document["views"]}
    assert turned == {"front": [], "right": ["foot_r"], "back": ["foot_l", "foot_r"], "top": [], "left": ["foot_l"]}
    model = frog.model
    names = [p.name for p in model.parts]
    for name in ("foot_l", "foot_r"):
        i = names.index(name)
        for view in model.key_views:
            # Each key view is the base foot moved, maybe mirrored, never turned upside down (the old
            # readings turned it 173 degrees in the back and left views); 5 degrees: the top view's squash.
            assert abs(turn_of(model.key_views[0].shapes[i], view.shapes[i])[0]) < 5.0, (name, view.name)


def test_the_frogs_feet_never_stand_up_as_sticks_over_a_full_turn(frog):
    model = frog.model
    names = [p.name for p in model.parts]
    yaws = np.arange(0.0, 360.0, 7.5)
    sol = model_precompute(model).evaluate(np.stack([euler_to_matrix(y, 0.0, 0.0) for y in yaws]))
    for name, edge_on in (("foot_r", (45.0, 225.0)), ("foot_l", (135.0, 315.0))):
        i = names.index(name)
        rest = model.key_views[0].shapes[i]
        area = triangle_signed_areas(sol.shapes[i], model.parts[i].triangles).sum(axis=1)
        turns = np.array([turn_of(rest, s)[0] for s in sol.shapes[i]])
        # The foot only ever turns about the vertical axis: no spin (the old blend turned it 90 degrees at
        # 135, 225 and 315); 5 degrees: the ARAP blend's wobble between nearly alike keys.
        assert np.abs(turns).max() < 5.0, name
        # Its width goes through zero exactly twice, half way between a view with it turned over and one
        # without (7.5 degrees: the sweep's step).
        crossings = yaws[np.flatnonzero(np.diff(np.sign(np.append(area, area[0]))))]
        assert len(crossings) == 2 and np.allclose(crossings, edge_on, atol=7.5), (name, crossings)
        # Away from edge-on it keeps nearly its whole area (a sliver is what a spin through 90 leaves).
        away = np.min(np.abs(yaws[:, None] - np.array(edge_on)[None]), axis=1) > 30.0
        assert np.abs(area[away]).min() > 0.8 * abs(area[0]), name


def test_a_side_part_mirrored_onto_itself_comes_back_as_drawn():
    # One boot (no side in its name), flipped in the right view: the made left view is that view mirrored,
    # the boot as the front draws it, so it is not turned over there.
    result = import_drawing(CASES["boot"]())
    views = {v["name"]: v for v in result.document["views"]}
    assert "left" in views
    assert views["right"]["parts"]["foot"].get("mirrored") is True
    assert "mirrored" not in views["left"]["parts"]["foot"]
