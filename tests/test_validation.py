"""Every kind of bad input in DESIGN section 4 gets a located error, and nothing else escapes."""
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
    assert_problem(doc, "views[1].parts.ear.vertices", f"expected {n} points, got {n - 1}")


def test_unknown_field():
    assert_problem(mutate(lambda d: d.update(colour="red")), "colour", "unknown field")
    assert_problem(mutate(lambda d: d["views"][0]["parts"]["head"].update(shift=1)), "views[0].parts.head.shift", "unknown field")


def test_missing_field():
    assert_problem(mutate(lambda d: d["parts"][0].pop("mesh")), "parts[0]", "missing field 'mesh'")
    assert_problem(mutate(lambda d: d["views"][1].pop("rotation")), "views[1]", "missing field 'rotation'")


def test_wrong_format_and_version():
    assert_problem(mutate(lambda d: d.update(format="svg")), "format", "expected 'toon25d/model'")
    assert_problem(mutate(lambda d: d.update(version=2)), "version", "expected 1")


def test_unknown_part_name_in_view():
    assert_problem(mutate(lambda d: d["views"][1]["parts"].update(tail={})), "views[1].parts.tail", "unknown field")


def test_view_missing_a_part():
    assert_problem(mutate(lambda d: d["views"][1]["parts"].pop("ear")), "views[1].parts", "missing field 'ear'")


def test_unknown_preset():
    assert_problem(mutate(lambda d: d["views"][1].update(rotation={"preset": "side"})), "views[1].rotation.preset", "unknown preset 'side'")


def test_non_finite_number():
    doc = mutate(lambda d: d["parts"][0]["mesh"]["vertices"][3].__setitem__(0, math.inf))
    assert_problem(doc, "parts[0].mesh.vertices[3][0]", "finite")
    assert_problem(mutate(lambda d: d["views"][1].update(rotation={"yaw": 90, "pitch": math.nan})), "views[1].rotation.pitch", "finite")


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
    assert_problem(mutate(squash), "parts[0].mesh.triangles[0]", "degenerate")


def test_clockwise_triangle_in_base_view():
    def flip(d):
        t = d["parts"][0]["mesh"]["triangles"]
        t[4] = [t[4][0], t[4][2], t[4][1]]
    assert_problem(mutate(flip), "parts[0].mesh.triangles[4]", "clockwise")


def test_flipped_triangle_in_another_view():
    doc = mutate(lambda d: d["views"][1]["parts"]["head"].update(transform={"scale": [-1.0, 1.0]}))
    assert_problem(doc, "views[1].parts.head.transform", "flipped")
    mirrored = (np.array(two_view_doc()["parts"][1]["mesh"]["vertices"]) * [-1, 1]).tolist()
    doc = mutate(lambda d: d["views"][1]["parts"].update(ear={"vertices": mirrored}))
    assert_problem(doc, "views[1].parts.ear.vertices", "flipped in this view (det <= 0)")


def test_two_key_views_with_the_same_rotation():
    doc = mutate(lambda d: d["views"][1].update(rotation={"yaw": 0, "pitch": 0, "roll": 0}))
    assert_problem(doc, "views[1].rotation", "same rotation as view 'front'")


def test_matrix_that_is_not_a_rotation():
    doc = mutate(lambda d: d["views"][1].update(rotation={"matrix": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}))
    assert_problem(doc, "views[1].rotation.matrix", "not a rotation matrix")
    doc = mutate(lambda d: d["views"][1].update(rotation={"matrix": [[1, 0], [0, 1]]}))
    assert_problem(doc, "views[1].rotation.matrix", "3x3")


def test_rotation_with_two_kinds():
    doc = mutate(lambda d: d["views"][1].update(rotation={"preset": "right", "yaw": 3}))
    assert_problem(doc, "views[1].rotation", "exactly one of")


def test_duplicate_names():
    assert_problem(mutate(lambda d: d["parts"][1].update(name="head")), "parts[1].name", "duplicate part name")
    assert_problem(mutate(lambda d: d["views"][1].update(name="front")), "views[1].name", "duplicate view name")


def test_bad_color():
    assert_problem(mutate(lambda d: d["parts"][0].update(color="#12345")), "parts[0].color", "'#rrggbb'")
    assert_problem(mutate(lambda d: d["parts"][0].update(color=[1, 0, 0, 2])), "parts[0].color", "0..1")


def test_triangle_index_out_of_range():
    doc = mutate(lambda d: d["parts"][0]["mesh"]["triangles"].append([0, 1, 999]))
    assert_problem(doc, "parts[0].mesh.triangles[{}]".format(len(doc["parts"][0]["mesh"]["triangles"]) - 1), "out of range")


def test_vertices_and_transform_together():
    doc = mutate(lambda d: d["views"][1]["parts"]["ear"].update(vertices=d["parts"][1]["mesh"]["vertices"]))
    assert_problem(doc, "views[1].parts.ear", "either 'vertices' or 'transform'")


def test_base_view_must_be_the_mesh():
    doc = mutate(lambda d: d["views"][0]["parts"]["ear"].update(transform={"translate": [1, 0]}))
    assert_problem(doc, "views[0].parts.ear.transform", "base view's shape is the part's mesh")


def test_alpha_must_be_negative():
    assert_problem(mutate(lambda d: d.update(alpha=2)), "alpha", "negative")


def test_unknown_base_view():
    assert_problem(mutate(lambda d: d.update(base_view="side")), "base_view", "no view named 'side'")


def test_depth_given_in_some_views_only():
    doc = mutate(lambda d: d["views"][0]["parts"]["head"].update(depth=1.0))
    assert_problem(doc, "views[1].parts.head.depth", "every view must give it")


def test_hidden_must_be_boolean():
    assert_problem(mutate(lambda d: d["views"][1]["parts"]["ear"].update(hidden="yes")), "views[1].parts.ear.hidden", "true or false")


def test_views_and_poses_are_exclusive():
    found = problems_of(mutate(lambda d: d.update(poses=[])))
    assert "expected exactly one of 'views' or 'poses'" in found


def test_pose_times_must_increase():
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = 0.0
    assert_problem(doc, "poses[1].time", "must increase")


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
                 st.text(max_size=5), st.lists(st.integers(-1, 40), max_size=4), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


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
    assert_problem(doc, "parts[0].mesh.vertices[2]", "coordinate too large")
