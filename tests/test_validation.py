"""Every kind of bad input in the source format (docs/source-format.md) gets a located error, and nothing else escapes."""
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from factory import copy_doc, two_view_doc, walk_doc_for_validation
from toon25d.core import ModelError, parse_model, read_model


def problems_of(doc):
    with pytest.raises(ModelError) as info:
        parse_model(doc)
    return [str(p) for p in info.value.problems]


def assert_problem(doc, path, fragment):
    found = problems_of(doc)
    assert any(p.startswith(path + ":") and fragment in p for p in found), found


def mutate(fn):
    doc = two_view_doc()
    fn(doc)
    return doc


def test_valid_document_parses():
    model = parse_model(two_view_doc())
    assert [p.name for p in model.parts] == ["head", "ear"]


def test_wrong_vertex_count():
    doc = mutate(lambda d: d["views"][1]["parts"]["ear"].update(
        {"vertices": d["parts"][1]["mesh"]["vertices"][:-1]}) or d["views"][1]["parts"]["ear"].pop("transform"))
    n = len(doc["parts"][1]["mesh"]["vertices"])
    assert_problem(doc, "views[right].parts.ear.vertices", f"expected {n} points, got {n - 1}")


def test_unknown_field():
    assert_problem(mutate(lambda d: d.update(colour="red")), "colour", "unknown field")
    assert_problem(mutate(lambda d: d["views"][0]["parts"]["head"].update(shift=1)), "views[front].parts.head.shift",
                   "unknown field")


def test_missing_field():
    assert_problem(mutate(lambda d: d["parts"][0].pop("mesh")), "parts[head]", "missing field 'mesh'")
    assert_problem(mutate(lambda d: d["views"][1].pop("rotation")), "views[right]", "missing field 'rotation'")


def test_wrong_format_and_version():
    assert_problem(mutate(lambda d: d.update(format="svg")), "format", "expected 'toon25d/model'")
    assert_problem(mutate(lambda d: d.update(version=2)), "version", "expected 1")


def test_unknown_part_name_in_view():
    assert_problem(mutate(lambda d: d["views"][1]["parts"].update(tail={})), "views[right].parts.tail", "unknown part name")


def test_view_missing_a_part():
    assert_problem(mutate(lambda d: d["views"][1]["parts"].pop("ear")), "views[right].parts", "missing part 'ear'")


def test_unknown_preset():
    assert_problem(mutate(lambda d: d["views"][1].update(rotation={"preset": "side"})), "views[right].rotation.preset",
                   "unknown preset 'side'")


def test_non_finite_number():
    doc = mutate(lambda d: d["parts"][0]["mesh"]["vertices"][3].__setitem__(0, math.inf))
    assert_problem(doc, "parts[head].mesh.vertices[3][0]", "finite")
    assert_problem(mutate(lambda d: d["views"][1].update(rotation={"yaw": 90, "pitch": math.nan})),
                   "views[right].rotation.pitch", "finite")


def test_nan_in_json_text_is_located(tmp_path):
    path = tmp_path / "m.toon.json"
    path.write_text(json.dumps(two_view_doc()).replace('"alpha"', '"alpha"').replace('"version": 1', '"version": NaN'))
    with pytest.raises(ModelError, match="NaN is not a number"):
        read_model(path)


def test_invalid_json_reports_line_and_column(tmp_path):
    path = tmp_path / "m.toon.json"
    path.write_text('{\n  "format": "toon25d/model",\n  "version": 1,,\n}')
    with pytest.raises(ModelError, match="line 3 column"):
        read_model(path)


def test_missing_file():
    with pytest.raises(ModelError, match="cannot read file"):
        read_model("/nonexistent/x.toon.json")


def test_degenerate_triangle_in_base_view():
    def squash(d):
        v = d["parts"][0]["mesh"]["vertices"]
        t = d["parts"][0]["mesh"]["triangles"][0]
        v[t[2]] = [(v[t[0]][0] + v[t[1]][0]) / 2, (v[t[0]][1] + v[t[1]][1]) / 2]
    assert_problem(mutate(squash), "parts[head].mesh.triangles[0]", "degenerate")


def test_clockwise_triangle_in_base_view():
    def flip(d):
        t = d["parts"][0]["mesh"]["triangles"]
        t[4] = [t[4][0], t[4][2], t[4][1]]
    assert_problem(mutate(flip), "parts[head].mesh.triangles[4]", "clockwise")


def test_flipped_triangle_in_another_view():
    # One vertex pulled across the disc flips the fan triangles around it, not the whole shape.
    def pull(d):
        v = copy_doc(d["parts"][0]["mesh"]["vertices"])
        v[1] = [-0.5, -0.2]
        d["views"][1]["parts"]["head"] = {"vertices": v}
    found = problems_of(mutate(pull))
    assert len(found) == 1 and found[0].startswith("views[right].parts.head.vertices: triangle ")
    assert "is flipped in this view (det <= 0)" in found[0] and "mirrored" not in found[0]


def test_two_key_views_with_the_same_rotation():
    doc = mutate(lambda d: d["views"][1].update(rotation={"yaw": 0, "pitch": 0, "roll": 0}))
    assert_problem(doc, "views[right].rotation", "same rotation as view 'front'")


def test_matrix_that_is_not_a_rotation():
    doc = mutate(lambda d: d["views"][1].update(rotation={"matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}))
    assert_problem(doc, "views[right].rotation.matrix", "not a rotation matrix")
    doc = mutate(lambda d: d["views"][1].update(rotation={"matrix": [[1, 0], [0, 1]]}))
    assert_problem(doc, "views[right].rotation.matrix", "3x3")


def test_rotation_with_two_kinds():
    doc = mutate(lambda d: d["views"][1].update(rotation={"preset": "right", "yaw": 3}))
    assert_problem(doc, "views[right].rotation", "exactly one of")


def test_duplicate_names():
    assert_problem(mutate(lambda d: d["parts"][1].update(name="head")), "parts[1].name", "duplicate part name")
    assert_problem(mutate(lambda d: d["views"][1].update(name="front")), "views[1].name", "duplicate view name")


def test_bad_color():
    assert_problem(mutate(lambda d: d["parts"][0].update(color="#12345")), "parts[head].color", "'#rrggbb'")
    assert_problem(mutate(lambda d: d["parts"][0].update(color=[1, 0, 0, 2])), "parts[head].color", "0..1")


def test_triangle_index_out_of_range():
    doc = mutate(lambda d: d["parts"][0]["mesh"]["triangles"].append([0, 1, 999]))
    assert_problem(doc, "parts[head].mesh.triangles[{}]".format(len(doc["parts"][0]["mesh"]["triangles"]) - 1), "out of range")


def test_vertices_and_transform_together():
    doc = mutate(lambda d: d["views"][1]["parts"]["ear"].update(vertices=d["parts"][1]["mesh"]["vertices"]))
    assert_problem(doc, "views[right].parts.ear", "either 'vertices' or 'transform'")


def test_base_view_must_be_the_mesh():
    doc = mutate(lambda d: d["views"][0]["parts"]["ear"].update(transform={"translate": [1, 0]}))
    assert_problem(doc, "views[front].parts.ear.transform", "base view's shape is the part's mesh")


def test_alpha_must_be_negative():
    assert_problem(mutate(lambda d: d.update(alpha=2)), "alpha", "negative")


def test_unknown_base_view():
    assert_problem(mutate(lambda d: d.update(base_view="side")), "base_view", "no view named 'side'")


def test_depth_given_in_some_views_only():
    doc = mutate(lambda d: d["views"][0]["parts"]["head"].update(depth=1.0))
    assert_problem(doc, "views[right].parts.head.depth", "every view must give it")


def test_hidden_must_be_boolean():
    assert_problem(mutate(lambda d: d["views"][1]["parts"]["ear"].update(hidden="yes")), "views[right].parts.ear.hidden",
                   "true or false")


def test_views_and_poses_are_exclusive():
    found = problems_of(mutate(lambda d: d.update(poses=[])))
    assert "expected exactly one of 'views' or 'poses'" in found


def test_pose_times_must_increase():
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = 0.0
    assert_problem(doc, "poses[b].time", "must increase")


def test_every_problem_is_reported_at_once():
    def many(d):
        d["alpha"] = 1
        d["views"][1]["rotation"] = {"preset": "side"}
        d["parts"][0]["color"] = "red"
    assert len(problems_of(mutate(many))) >= 3


def _paths(doc, prefix=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield prefix + (k,)
            yield from _paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc[:4]):
            yield prefix + (i,)
            yield from _paths(v, prefix + (i,))


ALL_PATHS = list(_paths(two_view_doc()))
JUNK = st.one_of(st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True, allow_infinity=True),
                 st.text(max_size=5), st.lists(st.integers(-1, 40), max_size=4),
                 st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(st.sampled_from(ALL_PATHS), JUNK, st.booleans()), min_size=1, max_size=3))
def test_random_corruption_gives_model_errors_only(edits):
    doc = copy_doc(two_view_doc())
    for path, junk, delete in edits:
        node = doc
        try:
            for key in path[:-1]:
                node = node[key]
            if delete and isinstance(node, dict):
                node.pop(path[-1], None)
            else:
                node[path[-1]] = junk
        except (KeyError, IndexError, TypeError):
            continue
    try:
        parse_model(doc)
    except ModelError as e:
        assert e.problems and all(isinstance(str(p), str) for p in e.problems)


def test_the_source_format_page_example_is_valid():
    from conftest import REPO
    text = (REPO / "docs" / "source-format.md").read_text()
    block = text.split("```json\n", 1)[1].split("```", 1)[0]
    model = parse_model(json.loads(block))
    assert [v.name for v in model.key_views] == ["front", "side"]


def test_huge_coordinates_are_rejected_not_overflowed():
    doc = mutate(lambda d: d["parts"][0]["mesh"]["vertices"][2].__setitem__(1, 1e300))
    assert_problem(doc, "parts[head].mesh.vertices[2]", "coordinate too large")


# -- every problem at once ---------------------------------------------------------

def test_a_bad_preset_does_not_hide_misspelled_fields():
    def many(d):
        d["views"][1]["rotation"] = {"preset": "frnt"}
        d["views"][1]["parts"]["ear"]["vertice"] = []
        d["parts"][1]["colr"] = "#ffffff"
        d["colour"] = "red"
    found = problems_of(mutate(many))
    assert len(found) == 4, found
    for path in ("views[right].rotation.preset", "views[right].parts.ear.vertice", "parts[ear].colr", "colour"):
        assert any(p.startswith(path + ":") for p in found), (path, found)


def test_every_stage_goes_on_after_a_problem():
    def many(d):
        d.pop("name")
        d["parts"][0]["mesh"]["triangles"].append([0, 1, 999])
        d["parts"][1]["color"] = "#12345"
        d["views"][0]["rotation"] = {"yaw": "a lot"}
        d["views"][1]["parts"]["ear"]["hidden"] = "yes"
        d["views"][1]["parts"]["head"]["transform"]["rotate"] = None
    found = problems_of(mutate(many))
    n = len(two_view_doc()["parts"][0]["mesh"]["triangles"])
    assert "missing field 'name'" in found
    for path, fragment in [(f"parts[head].mesh.triangles[{n}]", "out of range"), ("parts[ear].color", "'#rrggbb'"),
                           ("views[front].rotation.yaw", "expected a number"),
                           ("views[right].parts.ear.hidden", "true or false"),
                           ("views[right].parts.head.transform.rotate", "expected a number")]:
        assert any(p.startswith(path + ":") and fragment in p for p in found), (path, found)


def test_the_entries_of_a_part_with_a_bad_mesh_are_still_checked():
    def bad(d):
        d["parts"][1]["mesh"]["vertices"][0] = [0, math.nan]
        d["views"][1]["parts"]["ear"]["anchor"] = [0, "up"]
    found = problems_of(mutate(bad))
    assert found == ["parts[ear].mesh.vertices[0][1]: expected a finite number, got nan",
                     "views[right].parts.ear.anchor[1]: expected a number, got the string 'up'"]


def test_every_bad_point_is_reported_and_a_long_list_summed_up():
    doc = mutate(lambda d: [d["parts"][0]["mesh"]["vertices"].__setitem__(k, [k, None]) for k in (2, 4)])
    assert problems_of(doc) == ["parts[head].mesh.vertices[2][1]: expected a number, got null",
                                "parts[head].mesh.vertices[4][1]: expected a number, got null"]
    doc = mutate(lambda d: d["parts"][0]["mesh"].update(vertices=[[0, "x"]] * 21))
    found = problems_of(doc)
    assert found[:5] == [f"parts[head].mesh.vertices[{k}][1]: expected a number, got the string 'x'" for k in range(5)]
    assert found[5:] == ["parts[head].mesh.vertices: and 16 more problems in this list"]


def test_problems_in_several_poses_are_all_reported():
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = 0.0
    doc["poses"][1]["views"][1]["rotation"] = {"preset": "rigth"}
    doc["poses"][0]["views"][1]["parts"]["ear"]["color"] = "#00"
    found = problems_of(doc)
    assert len(found) == 3, found
    assert_problem(doc, "poses[b].time", "must increase")
    assert_problem(doc, "poses[b].views[right].rotation.preset", "unknown preset 'rigth'")
    assert_problem(doc, "poses[a].views[right].parts.ear.color", "'#rrggbb'")


def test_an_unknown_base_view_does_not_stop_the_views_checks():
    doc = mutate(lambda d: d.update(base_view="side") or d["views"][1]["parts"]["ear"].update(anchor=[1]))
    assert_problem(doc, "base_view", "no view named 'side'")
    assert_problem(doc, "views[right].parts.ear.anchor", "expected [x, y]")


def test_a_transform_that_moves_the_shape_too_far():
    doc = mutate(lambda d: d["views"][1]["parts"]["head"]["transform"].update(scale=1e300))
    assert_problem(doc, "views[right].parts.head.transform", "moves the shape too far")


# -- views, poses and parts named by name -------------------------------------------

def test_paths_name_views_poses_and_parts():
    doc = walk_doc_for_validation()
    doc["poses"][1]["views"][1]["parts"]["ear"]["hidden"] = 1
    doc["parts"][1]["depth_bias"] = "x"
    found = problems_of(doc)
    assert found == ["parts[ear].depth_bias: expected a number, got the string 'x'",
                     "poses[b].views[right].parts.ear.hidden: expected true or false, got the number 1"]


@pytest.mark.parametrize("name", [None, "front", "2", "a[1]", " right", 7])
def test_paths_fall_back_to_the_index(name):
    def rename(d):
        if name is None:
            d["views"][1].pop("name")
        else:
            d["views"][1]["name"] = name
        d["views"][1]["parts"]["ear"]["hidden"] = "no"
    found = problems_of(mutate(rename))
    assert "views[1].parts.ear.hidden: expected true or false, got the string 'no'" in found, found
    if name == "front":
        # Both views of a duplicated name are written by index.
        assert "views[1].name: duplicate view name 'front'" in found
        assert not any(p.startswith("views[front]") for p in found)


def test_a_part_without_a_valid_name_is_written_by_index():
    found = problems_of(mutate(lambda d: d["parts"][1].update(name="", color="red")))
    assert "parts[1].name: expected a non-empty string, got the string ''" in found
    assert "parts[1].color: expected '#rrggbb' or '#rrggbbaa', got 'red'" in found
    # The views' 'ear' entries are not called unknown: the part whose name was wrong may be it.
    assert not any("unknown part name" in p for p in found), found


# -- did you mean ------------------------------------------------------------------

def test_near_misses_get_a_hint():
    cases = [
        (lambda d: d["views"][1]["parts"]["ear"].update(vertice=[]), "views[right].parts.ear.vertice",
         "unknown field; did you mean 'vertices'?"),
        (lambda d: d["views"][1]["parts"].update(eer=d["views"][1]["parts"].pop("ear")), "views[right].parts.eer",
         "unknown part name; did you mean 'ear'? (expected one of: ear, head)"),
        (lambda d: d["views"][1].update(rotation={"preset": "frnt"}), "views[right].rotation.preset",
         "unknown preset 'frnt'; did you mean 'front'? (expected one of: front, right,"),
        (lambda d: d["views"][1].update(rotation={"preset": "Right"}), "views[right].rotation.preset",
         "did you mean 'right'?"),
        (lambda d: d.update(base_view="rigth"), "base_view",
         "no view named 'rigth'; did you mean 'right'? (views: front, right)"),
        (lambda d: d["parts"][0].update(depth_bais=1), "parts[head].depth_bais", "did you mean 'depth_bias'?"),
    ]
    for fn, path, fragment in cases:
        assert_problem(mutate(fn), path, fragment)


def test_no_hint_when_nothing_is_close():
    found = problems_of(mutate(lambda d: d["views"][1].update(rotation={"preset": "sideways"})))
    assert found == ["views[right].rotation.preset: unknown preset 'sideways' "
                     "(expected one of: front, right, left, back, top, bottom)"]
    found = problems_of(mutate(lambda d: d.update(colour="red")))
    assert found == ["colour: unknown field (expected one of: alpha, base_view, duration, format, loop, name, "
                     "parts, poses, version, views)"]


# -- mirrored drawings ---------------------------------------------------------------

def _mirrored(doc, i, flip=(-1, 1)):
    return (np.array(doc["parts"][i]["mesh"]["vertices"]) * flip).tolist()


def test_a_mirrored_part_is_named_as_such():
    doc = mutate(lambda d: d["views"][1]["parts"].update(ear={"vertices": _mirrored(d, 1)}))
    assert problems_of(doc) == ["views[right].parts.ear.vertices: the whole shape is mirrored (every triangle is "
                                "clockwise): drawn flipped left-right or with y pointing down?"]
    doc = mutate(lambda d: d["views"][1]["parts"]["head"].update(transform={"scale": [-1.0, 1.0]}))
    assert_problem(doc, "views[right].parts.head.transform", "the whole shape is mirrored (every triangle is clockwise)")


def test_a_nearly_mirrored_part_is_named_as_such():
    # Mirrored, then the center pulled out past a rim vertex: 2 of the 30 triangles turn back.
    def nearly(d, pull):
        v = np.array(_mirrored(d, 0))
        v[0] = v[1] * pull
        d["views"][1]["parts"]["head"] = {"vertices": v.tolist()}
    assert_problem(mutate(lambda d: nearly(d, 1.3)), "views[right].parts.head.vertices",
                   "the whole shape is mirrored (28 of 30 triangles are clockwise)")
    # 26 of 30 is under 90%: the triangles are listed instead.
    assert_problem(mutate(lambda d: nearly(d, 2.0)), "views[right].parts.head.vertices",
                   "is flipped in this view (det <= 0), and 25 more:")


def test_a_single_flipped_triangle_keeps_its_message():
    def dent(d):
        v = copy_doc(d["parts"][0]["mesh"]["vertices"])
        v[11] = [0.8, 0.0]
        d["views"][1]["parts"]["head"] = {"vertices": v}
    assert problems_of(mutate(dent)) == [
        "views[right].parts.head.vertices: triangle 29 [10, 11, 1] is flipped in this view (det <= 0)"]


@pytest.mark.parametrize("flip", [(1, -1), (-1, 1)])
def test_a_view_drawn_y_down_is_named_once(flip):
    def y_down(d):
        d["views"][1]["parts"] = {"head": {"vertices": _mirrored(d, 0, flip)}, "ear": {"vertices": _mirrored(d, 1, flip)}}
    assert problems_of(mutate(y_down)) == [
        "views[right]: every part is mirrored in this view: was it drawn with y down (SVG/screen coordinates) "
        "or flipped? Source models use y up"]


def test_a_view_with_some_parts_mirrored_names_each():
    doc = walk_doc_for_validation()
    views = doc["poses"][1]["views"]
    views[1]["parts"]["ear"] = {"vertices": _mirrored(doc, 1)}
    found = problems_of(doc)
    assert found == ["poses[b].views[right].parts.ear.vertices: the whole shape is mirrored (every triangle is "
                     "clockwise): drawn flipped left-right or with y pointing down?"]


def test_a_mesh_drawn_y_down_is_named_as_such():
    doc = mutate(lambda d: d["parts"][1]["mesh"].update(vertices=_mirrored(d, 1, (1, -1))))
    assert problems_of(doc) == ["parts[ear].mesh.triangles: every triangle is clockwise: drawn with y pointing down "
                                "(SVG/screen coordinates) or flipped left-right? Source models use y up, "
                                "triangles counter-clockwise"]

    def all_y_down(d):
        for i, p in enumerate(d["parts"]):
            p["mesh"]["vertices"] = _mirrored(d, i, (1, -1))
    assert problems_of(mutate(all_y_down)) == [
        "parts: every part's mesh is clockwise: was the model drawn with y down (SVG/screen coordinates) or "
        "flipped? Source models use y up"]


def test_nothing_is_returned_when_anything_is_wrong():
    from toon25d.core.read_model import validate_model
    doc = mutate(lambda d: d["views"][1]["parts"]["ear"].update(vertice=[]))
    assert [str(p) for p in validate_model(doc)] == problems_of(doc)
    assert validate_model(two_view_doc()) == []


# -- magnitudes and nesting (issue 13: no input that crashes) ------------------------------

def test_integers_past_float64_are_located():
    big = int("9" * 400)
    doc = mutate(lambda d: d["parts"][0]["mesh"]["vertices"][3].__setitem__(0, big))
    assert problems_of(doc) == ["parts[head].mesh.vertices[3][0]: number too large: an integer of 400 digits "
                                "(a float64 holds at most 1.8e+308)"]
    assert_problem(mutate(lambda d: d.update(alpha=-big)), "alpha", "number too large")
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = big
    assert_problem(doc, "poses[b].time", "number too large")


def test_alpha_under_minus_50_is_refused():
    assert_problem(mutate(lambda d: d.update(alpha=-51)), "alpha", "expected -50 or more, got -51")
    parse_model(mutate(lambda d: d.update(alpha=-50)))


def test_pose_times_are_bounded_and_apart():
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = 2e9
    assert_problem(doc, "poses[b].time", "expected at most 1e+09 seconds in magnitude, got 2e+09")
    doc = walk_doc_for_validation()
    doc["poses"][0]["time"], doc["poses"][1]["time"] = 1e6, 1e6 + 1e-3
    assert_problem(doc, "poses[b].time", "is only 0.001 after the pose before: a .glb writes times with 9 "
                                         "significant digits")
    doc = walk_doc_for_validation()
    doc.update(loop=True, duration=0.5 * (1 + 1e-9))
    doc["poses"][0]["time"], doc["poses"][1]["time"] = 0.0, 0.5
    assert_problem(doc, "duration", "is too close to the poses' span")


def test_depths_are_bounded():
    assert_problem(mutate(lambda d: d["parts"][0].update(depth_bias=1e300)), "parts[head].depth_bias",
                   "expected at most 1e+09 in magnitude (model units)")

    def depth(d):
        for j, view in enumerate(d["views"]):
            view["parts"]["head"]["depth"] = -1e12 if j else 0.0
    assert_problem(mutate(depth), "views[right].parts.head.depth", "expected at most 1e+09 in magnitude")


@pytest.mark.parametrize("fn,path", [
    (lambda d: d["views"][1]["parts"]["ear"]["transform"].update(translate=[1e8, 0]), "views[right].parts.ear.transform"),
    (lambda d: d["views"][1]["parts"]["ear"].update(anchor=[0, -1e9]), "views[right].parts.ear.anchor"),
    (lambda d: d["parts"][1]["mesh"].update(vertices=(np.array(d["parts"][1]["mesh"]["vertices"]) + [1e6, 0]).tolist()),
     "parts[ear].mesh.vertices[11]"),
])
def test_coordinates_past_1e4_heights_are_refused(fn, path):
    found = problems_of(mutate(fn))
    assert any(p.startswith(path + ":") and "model heights from the origin" in p and "within 10000 heights" in p
               for p in found), found


def test_coordinates_within_1e4_heights_are_kept():
    height = parse_model(two_view_doc()).height
    parse_model(mutate(lambda d: d["views"][1]["parts"]["ear"].update(anchor=[9000 * height, 0])))


def test_deep_nesting_is_located(tmp_path):
    path = tmp_path / "m.toon.json"
    doc = two_view_doc()
    doc["colour"] = 0
    path.write_text(json.dumps(doc).replace('"colour": 0', '"colour": ' + "[" * 40 + "]" * 40))
    with pytest.raises(ModelError, match=r"^.*: invalid JSON: nested deeper than 32 levels at line 1 column \d+"):
        read_model(path)
    # 20 levels under an unknown field: only the unknown field is reported.
    path.write_text(json.dumps(doc).replace('"colour": 0', '"colour": ' + "[" * 20 + "]" * 20))
    assert_problem(json.loads(path.read_text()), "colour", "unknown field")
