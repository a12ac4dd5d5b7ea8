"""Stacking as drawn (the importer's default ``--depth drawn``) and the mirrored missing side view.

Tolerances: the stacking's least-squares solve is SLSQP's (ftol 1e-12), so its optimum is checked to
1e-6 of the gap; key views are the model's own shapes, so they come back to 1e-9 of the height.
"""
import numpy as np
import pytest

from test_authoring_svg import PEBBLE, blob, layer, problems_of, svg
from toon25d.authoring import ImportOptions, import_drawing
from toon25d.authoring.mirror_views import side_pairing
from toon25d.authoring.drawn_stacking import disagreeing_pairs, drawn_depths, stacking_margins
from toon25d.cli.advice import advised
from toon25d.core import euler_to_matrix, model_precompute

GAP = 1.0


def test_depths_already_in_order_are_left_alone():
    z = np.array([0.0, 3.0, 5.0])
    pairs = np.array([[0, 1], [1, 2], [0, 2]])
    assert np.array_equal(drawn_depths(z, pairs, GAP), z)


def test_two_parts_the_wrong_way_round_meet_in_the_middle():
    # min (d0 - 1)^2 + (d1 - 0)^2 with d1 - d0 >= 1: both move by 1, to 0 and 1.
    d = drawn_depths(np.array([1.0, 0.0]), np.array([[0, 1]]), GAP)
    assert d == pytest.approx([0.0, 1.0], abs=1e-6)


@pytest.mark.parametrize("seed", range(6))
def test_seeded_random_stackings_hold_every_pair_and_move_little(seed):
    rng = np.random.default_rng(seed)
    P = int(rng.integers(3, 12))
    z = rng.normal(0, 3, P)
    pairs = np.array([(a, b) for b in range(P) for a in range(b) if rng.random() < 0.4]).reshape(-1, 2)
    later = rng.random(len(pairs)) < 0.5
    margins = stacking_margins(z, pairs, later, GAP)
    d = drawn_depths(z, pairs, margins)
    assert np.all(d[pairs[:, 1]] - d[pairs[:, 0]] >= margins - 1e-12)
    # Optimal: no feasible point of a seeded random family is nearer to z (a convex problem's optimum).
    for _ in range(50):
        t = d + rng.normal(0, 0.05, P)
        if np.all(t[pairs[:, 1]] - t[pairs[:, 0]] >= margins):
            assert np.linalg.norm(t - z) >= np.linalg.norm(d - z) - 1e-6
    # The wrong-way pairs and the close ones get the gap, the ones in order by more keep what they have.
    have = z[pairs[:, 1]] - z[pairs[:, 0]]
    assert np.all(margins[have < GAP] == GAP) and np.all(margins[have >= GAP] == have[have >= GAP])
    assert len(disagreeing_pairs(z, pairs)) == int((have < 0).sum())


def _eyes_on_head():
    """A head and an eye drawn on it in the front and right views; the back view leaves the eye out."""
    head_f, eye_f = blob("head", 200, 200, 80, 80, "#ffcc88"), blob("eye", 200, 190, 15, 15, "#111111")
    head_r, eye_r = blob("head", 200, 200, 70, 80, "#ffcc88"), blob("eye", 255, 190, 8, 15, "#111111")
    return svg(layer("front", head_f + eye_f) + layer("right", head_r + eye_r) + layer("back", head_f))


def _depths(model, yaws, time=0.0):
    R = np.stack([euler_to_matrix(y, 0.0, 0.0) for y in yaws])
    return model_precompute(model).evaluate(R, time=time).depths


def test_a_drawing_whose_anchors_agree_is_left_as_the_paper_stacks_it():
    # Every part shown in every view, the eye well in front of the head where they overlap (front), apart
    # in profile: nothing to correct.
    head_f, eye_f = blob("head", 200, 200, 80, 80, "#ffcc88"), blob("eye", 200, 190, 15, 15, "#111111")
    head_r, eye_r = blob("head", 200, 200, 70, 80, "#ffcc88"), blob("eye", 295, 190, 8, 15, "#111111")
    data = svg(layer("front", head_f + eye_f) + layer("right", head_r + eye_r))
    drawn = import_drawing(data, ImportOptions(auto_mirror=False)).model
    paper = import_drawing(data, ImportOptions(depth="anchors", auto_mirror=False)).model
    yaws = np.linspace(-180, 180, 37)
    assert np.array_equal(_depths(drawn, yaws), _depths(paper, yaws))


def test_a_far_eye_stays_on_the_face_until_it_is_cut():
    # Pebble's far eye (eye_l, drawn on the belly's face mask in front, hidden in the right view): by the anchors
    # alone it slips under the mask at about yaw 10 while still shown; drawn, it stays on it until it is cut.
    yaws = np.linspace(0.0, 90.0, 91)
    R = np.stack([euler_to_matrix(y, 0.0, 0.0) for y in yaws])
    for depth, stays in (("drawn", True), ("anchors", False)):
        model = import_drawing(PEBBLE, ImportOptions(depth=depth)).model
        names = [p.name for p in model.parts]
        eye, mask = names.index("eye_l"), names.index("belly")
        sol = model_precompute(model).evaluate(R)
        shown = sol.colors[:, eye, 3] > 0
        assert shown[0] and not shown[-1] and shown.sum() > 30  # cut about half way
        assert np.all(sol.depths[shown, eye] > sol.depths[shown, mask]) == stays


def test_far_from_every_key_view_the_anchors_decide():
    # Pebble from the top (drawn only from the sides): its head's parts (eyes, beak) over the body, the
    # belly under it, as the anchors' heights say; a plain blend of the key views' depths would cancel there.
    model = import_drawing(PEBBLE).model
    names = [p.name for p in model.parts]
    top = model_precompute(model).evaluate(euler_to_matrix(0.0, 90.0, 0.0)[None]).depths[0]
    for part in ("eye_l", "eye_r", "beak"):
        assert top[names.index(part)] > top[names.index("body")]
    assert top[names.index("belly")] < top[names.index("body")]


def test_a_part_drawn_behind_where_its_anchor_is_in_front_is_kept_behind_in_that_view_only():
    # The eye drawn first in the right view (behind the head, a wink seen through nothing): its anchor, from
    # where the views put it, says in front.
    right = layer("right", blob("eye", 255, 190, 8, 15, "#111111") + blob("head", 200, 200, 70, 80, "#ffcc88"))
    head_f, eye_f = blob("head", 200, 200, 80, 80, "#ffcc88"), blob("eye", 200, 190, 15, 15, "#111111")
    data = svg(layer("front", head_f + eye_f) + right + layer("back", head_f))
    result = import_drawing(data, ImportOptions(auto_mirror=False))
    model = result.model
    names = [p.name for p in model.parts]
    eye, head = names.index("eye"), names.index("head")
    d = _depths(model, [0.0, 90.0, 45.0])
    assert d[0, eye] > d[0, head]  # front: on the head, as drawn
    assert d[1, eye] < d[1, head]  # right: behind, as drawn
    line = next(w for w in result.warnings if "stacked as drawn" in w)
    assert "'head' over 'eye' in 'right'" in line and line.startswith("note: ")
    # The offset is the right view's alone: front depths equal the paper's.
    paper = import_drawing(data, ImportOptions(depth="anchors", auto_mirror=False)).model
    assert np.allclose(_depths(paper, [0.0]), d[:1], atol=1e-9 * model.height)


def test_given_depths_are_kept():
    data = _eyes_on_head().replace(b'inkscape:label="eye" id="eye-200-190"',
                                   b'inkscape:label="eye" id="eye-200-190" data-toon25d-depth="-50"')
    data = data.replace(b'inkscape:label="eye" id="eye-255-190"',
                        b'inkscape:label="eye" id="eye-255-190" data-toon25d-depth="-50"')
    model = import_drawing(data, ImportOptions(auto_mirror=False)).model
    eye = [p.name for p in model.parts].index("eye")
    assert all(v.depths[eye] == -50.0 for v in model.key_views)


# -- the mirrored missing side --------------------------------------------------------------

def test_side_pairing():
    assert side_pairing(["body", "eye_l", "eye_r", "arm.L", "arm.R"]) == ([("eye_l", "eye_r"), ("arm.L", "arm.R")], [])
    assert side_pairing(["body", "sword_r", "eye_l", "eye_r"]) == (None, ["sword_r"])
    assert side_pairing(["body"]) == ([], [])


def _sided(extra_right=""):
    front = layer("front", blob("body", 200, 220, 80, 110) + blob("eye_l", 230, 150, 10, 12, "#111111")
                  + blob("eye_r", 170, 150, 10, 12, "#111111"))
    right = layer("right", blob("body", 205, 220, 60, 110) + blob("eye_r", 245, 150, 6, 12, "#111111")
                  + extra_right)
    return front + right


def test_a_missing_left_view_is_the_right_one_mirrored_with_one_note():
    result = import_drawing(svg(_sided()))
    views = {v.name: v for v in result.model.key_views}
    assert list(views) == ["front", "right", "left"]
    notes = [w for w in result.warnings if "'left' is not drawn" in w]
    assert len(notes) == 1 and "eye_l/eye_r" in notes[0] and notes[0].startswith("note: ")
    assert views["left"].yaw == pytest.approx(-90.0)


def test_an_unpaired_side_part_leaves_the_side_undrawn_and_says_why():
    data = svg(_sided().replace('inkscape:label="front">', 'inkscape:label="front">'
                                + blob("sword_r", 120, 240, 10, 60, "#999999"), 1))
    result = import_drawing(data)
    assert [v.name for v in result.model.key_views] == ["front", "right"]
    # The library's hint names the Python option; the command line's (cli/advice.py) names the flag.
    assert any("'sword_r' has no other-side partner" in w and "mirror=[('right', 'left')]" in w
               for w in result.warnings)
    assert any("'sword_r' has no other-side partner" in w and "--mirror right:left" in w
               for w in map(advised, result.warnings))


@pytest.mark.parametrize("how", ["option", "attribute"])
def test_mirroring_can_be_turned_off(how):
    if how == "option":
        result = import_drawing(svg(_sided()), ImportOptions(auto_mirror=False))
    else:
        result = import_drawing(svg(_sided(), root_attrs='data-toon25d-mirror="none"'))
    assert [v.name for v in result.model.key_views] == ["front", "right"]


def test_a_mirrored_views_problem_names_the_view_and_element_it_comes_from():
    # A part the base view does not have, drawn in the right view only: reported in 'right' as drawn, and
    # nothing is said of a 'left' view the file does not have.
    problems = problems_of(svg(_sided(blob("tail", 120, 300, 20, 10))))
    assert any("view 'right' > part 'tail'" in p for p in problems)
    assert not any("'left'" in p for p in problems)
