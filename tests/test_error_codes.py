"""Every problem the model checker reports and every error the loader raises carries a documented code.

Code that reacts to a problem (the editor reopening a flipped drawing, the preview command's
advice) tests `Problem.code` or `LoadError.code`, never the message; these tests pin the codes.
"""
import copy
import json
import random

import numpy as np
import pytest

from factory import two_view_doc, walk_doc_for_validation
from sample_files import pack_glb, sample_glb, sample_path, split_glb
from toon25d.authoring.edit_session import EditSession
from toon25d.core import FLIPPED_DRAWING, PROBLEM_CODES, ModelError, read_model, validate_model
from toon25d.runtime import LoadError, load_bytes, load_character
from toon25d.runtime.errors import LOAD_CODES


def codes_of(doc):
    """Every problem's code, each checked to be a documented one given on purpose (not the default)."""
    problems = validate_model(doc)
    for p in problems:
        assert p.code in PROBLEM_CODES and p.code != "invalid", p
    return [p.code for p in problems]


def changed(fn, doc=None):
    doc = two_view_doc() if doc is None else doc
    fn(doc)
    return doc


def _set(path, value):
    """A function setting `doc[path[0]][path[1]]... = value`."""
    def fn(doc):
        node = doc
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
    return fn


def _ear_mirrored(doc):
    """The ear of the right view drawn turned over (x mirrored about its centre)."""
    entry = doc["views"][1]["parts"]["ear"]
    v = np.array(doc["parts"][1]["mesh"]["vertices"])
    c = v.mean(axis=0)
    entry.pop("transform")
    entry["vertices"] = ((v - c) * [-1.0, 1.0] + c).tolist()


def _ear_one_flipped(doc):
    """One vertex of the ear in the right view dragged across the ear: a few triangles turn over."""
    entry = doc["views"][1]["parts"]["ear"]
    v = np.array(doc["parts"][1]["mesh"]["vertices"])
    entry.pop("transform")
    v[-1] = 2 * v.mean(axis=0) - v[-1]  # a rim vertex through the centre: its triangles turn over
    entry["vertices"] = v.tolist()


# (what is broken, the change, the code it must give at least once)
CASES = [
    ("unknown top-level field", lambda d: d.update(colour="red"), "unknown-key"),
    ("missing mesh", lambda d: d["parts"][0].pop("mesh"), "missing-key"),
    ("other format", lambda d: d.update(format="svg"), "not-a-model"),
    ("version 2", lambda d: d.update(version=2), "unsupported-version"),
    ("name a number", _set(["name"], 3), "wrong-type"),
    ("name with a line break", _set(["name"], "a\nb"), "bad-name"),
    ("positive alpha", _set(["alpha"], 2.0), "out-of-range"),
    ("views and poses", lambda d: d.update(poses=[]), "conflicting-keys"),
    ("loop without poses", _set(["loop"], True), "unused-key"),
    ("duplicate part", lambda d: d["parts"][1].update(name="head"), "duplicate-name"),
    ("bad color", lambda d: d["parts"][0].update(color="#12345"), "bad-color"),
    ("NaN vertex", lambda d: d["parts"][0]["mesh"]["vertices"][3].__setitem__(0, float("nan")), "out-of-range"),
    ("repeated vertex", lambda d: d["parts"][0]["mesh"]["triangles"][0].__setitem__(1, d["parts"][0]["mesh"]
                                                                                  ["triangles"][0][0]),
     "repeated-vertex"),
    ("duplicate triangle", lambda d: d["parts"][0]["mesh"]["triangles"].append(
        list(d["parts"][0]["mesh"]["triangles"][0])), "duplicate-triangle"),
    ("unused vertex", lambda d: d["parts"][0]["mesh"]["vertices"].append([9.0, 9.0]), "unused-vertex"),
    ("clockwise mesh", lambda d: d["parts"][0]["mesh"].update(
        triangles=[[a, c, b] for a, b, c in d["parts"][0]["mesh"]["triangles"]]), "clockwise-mesh"),
    ("unknown preset", lambda d: d["views"][1].update(rotation={"preset": "side"}), "unknown-name"),
    ("not a rotation", lambda d: d["views"][1].update(rotation={"matrix": [[2, 0, 0], [0, 1, 0], [0, 0, 1]]}),
     "not-a-rotation"),
    ("same rotation", lambda d: d["views"][1].update(rotation={"preset": "front"}), "same-rotation"),
    ("missing part entry", lambda d: d["views"][1]["parts"].pop("ear"), "missing-part"),
    ("unknown part entry", lambda d: d["views"][1]["parts"].update(tail={}), "unknown-key"),
    ("no such base view", _set(["base_view"], "back"), "unknown-name"),
    ("vertices and transform", lambda d: d["views"][1]["parts"]["ear"].update(
        vertices=d["parts"][1]["mesh"]["vertices"]), "conflicting-keys"),
    ("wrong vertex count", lambda d: d["views"][1]["parts"]["ear"].update(
        vertices=d["parts"][1]["mesh"]["vertices"][:-1]) or d["views"][1]["parts"]["ear"].pop("transform"),
     "wrong-count"),
    ("zero scale", lambda d: d["views"][1]["parts"]["head"].update(transform={"scale": 0}), "zero-scale"),
    ("base view shape", lambda d: d["views"][0]["parts"]["head"].update(transform={"scale": 2}), "base-view-shape"),
    ("depth in one view", lambda d: d["views"][0]["parts"]["head"].update(depth=1.0), "inconsistent-depth"),
    ("mirrored drawing", _ear_mirrored, "mirrored-drawing"),
    ("flipped triangles", _ear_one_flipped, "flipped-triangle"),
    ("far from the origin", lambda d: d["views"][1]["parts"]["ear"].update(anchor=[1e8, 0.0]), "far-from-origin"),
]


@pytest.mark.parametrize("change, code", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_each_kind_of_problem_has_its_code(change, code):
    assert code in codes_of(changed(change))


def test_pose_problems_have_their_codes():
    doc = walk_doc_for_validation()
    doc["poses"][1]["time"] = 0.0
    assert "time-order" in codes_of(doc)
    doc = walk_doc_for_validation()
    doc["duration"] = 0.5
    assert "duration-too-short" in codes_of(doc)
    doc = walk_doc_for_validation()
    doc["poses"][0]["time"], doc["poses"][1]["time"] = 1000.0, 1000.00000001  # equal in 9 digits
    assert "times-too-close" in codes_of(doc)


def test_every_documented_flip_code_is_a_problem_code():
    assert FLIPPED_DRAWING <= set(PROBLEM_CODES)
    assert all(code == code.lower() and " " not in code for code in PROBLEM_CODES)


def test_more_problems_than_shown_are_summed_up_with_a_code():
    doc = two_view_doc()
    for v in doc["parts"][0]["mesh"]["vertices"][:20]:
        v[0] = "x"
    assert "more-problems" in codes_of(doc)


_VALUES = [None, True, -1, 0, 2.5, 1e300, float("nan"), "", "x", "#zzzzzz", [], [1], [1, 2, 3], {}, {"a": 1}]


def _corrupt(doc, rng):
    """One random change somewhere in `doc`: a value replaced, a key removed or added, a list shortened."""
    node, parent, key = doc, None, None
    for _ in range(rng.randrange(1, 9)):
        if isinstance(node, dict) and node:
            parent, key = node, rng.choice(sorted(node, key=str))
        elif isinstance(node, list) and node:
            parent, key = node, rng.randrange(len(node))
        else:
            break
        node = parent[key]
    if parent is None:
        return
    action = rng.randrange(4)
    if action == 0 and isinstance(parent, dict):
        del parent[key]
    elif action == 1 and isinstance(parent, dict):
        parent[f"extra_{rng.randrange(10)}"] = rng.choice(_VALUES)
    elif action == 2 and isinstance(node, list) and node:
        del node[rng.randrange(len(node)):]
    else:
        parent[key] = copy.deepcopy(rng.choice(_VALUES))


@pytest.mark.parametrize("seed", range(4))
def test_random_corruptions_of_a_sample_give_documented_codes(seed):
    with open(sample_path("ghost")) as f:
        original = json.load(f)
    rng = random.Random(seed)
    seen = set()
    for _ in range(60):
        doc = copy.deepcopy(original)
        for _ in range(rng.randrange(1, 4)):
            _corrupt(doc, rng)
        seen.update(codes_of(doc))
    assert seen  # the corruptions were found


def test_file_problems_have_codes(tmp_path):
    cases = {
        "folder": (tmp_path, "unreadable-file"),
        "missing": (tmp_path / "none.toon.json", "unreadable-file"),
        "not json": (tmp_path / "a.toon.json", "invalid-json"),
        "NaN": (tmp_path / "b.toon.json", "invalid-json"),
        "deep": (tmp_path / "c.toon.json", "invalid-json"),
        "latin-1": (tmp_path / "d.toon.json", "invalid-json"),
    }
    (tmp_path / "a.toon.json").write_text("{")
    (tmp_path / "b.toon.json").write_text('{"version": NaN}')
    (tmp_path / "c.toon.json").write_text("[" * 100 + "]" * 100)
    (tmp_path / "d.toon.json").write_bytes(b'{"name": "\xe9"}')
    for what, (path, code) in cases.items():
        with pytest.raises(ModelError) as e:
            read_model(path)
        assert [p.code for p in e.value.problems] == [code], what


def test_recover_reopens_drawings_by_their_codes():
    doc = changed(_ear_mirrored)
    assert "mirrored-drawing" in codes_of(doc)
    session, flipped = EditSession.recover(doc)
    assert flipped == ["views[right].parts.ear.vertices"]
    drawn = doc["views"][1]["parts"]["ear"]["vertices"]
    assert np.array_equal(session.entry(0, 1, session.part_index("ear")).vertices, drawn)  # as it was drawn
    assert session.validate()  # still refused until fixed
    # Another problem besides: refused, as the session refuses any invalid document.
    doc["name"] = 3
    with pytest.raises(ModelError):
        EditSession.recover(doc)


# ---- the loader ---------------------------------------------------------------------------------

def _load_code(data, **kw):
    with pytest.raises(LoadError) as e:
        load_bytes(data, **kw)
    assert e.value.code in LOAD_CODES, e.value
    return e.value.code


def _ghost():
    with open(sample_glb("ghost"), "rb") as f:
        return f.read()


def _edited(fn):
    doc, bin_chunk = split_glb(_ghost())
    fn(doc)
    return pack_glb(doc, bin_chunk)


def _ext(doc):
    return doc["extensions"]["TOON25D_view_grid"]


def test_load_errors_have_codes(tmp_path):
    data = _ghost()
    assert _load_code(data[:8]) == "bad-container"
    assert _load_code(b"PNG!" + data[4:]) == "bad-container"
    assert _load_code(_edited(lambda d: d["extensions"].pop("TOON25D_view_grid"))) == "not-toon25d"
    assert _load_code(_edited(lambda d: d["asset"].update(version="3.0"))) == "unsupported"
    assert _load_code(_edited(lambda d: _ext(d).pop("cellCount"))) == "missing-field"
    assert _load_code(_edited(lambda d: _ext(d).update(cellCount="many"))) == "wrong-type"
    assert _load_code(_edited(lambda d: _ext(d).update(cellCount=_ext(d)["cellCount"] + 1))) == "inconsistent"
    assert _load_code(_edited(lambda d: _ext(d)["axes"]["pitch"].update(count=2**21))) == "over-limit"
    assert _load_code(_edited(lambda d: d["buffers"][0].update(uri="side.bin"))) == "external-needs-folder"
    assert _load_code(_edited(lambda d: d["buffers"][0].update(uri="https://example.com/a.bin"))) == "refused-uri"
    with pytest.raises(LoadError) as e:
        load_character(tmp_path)
    assert e.value.code == "unreadable-file"
    # The file's name, added on the way out, keeps the code.
    path = tmp_path / "bad.glb"
    path.write_bytes(_edited(lambda d: d["buffers"][0].update(uri="/etc/passwd")))
    with pytest.raises(LoadError) as e:
        load_character(path)
    assert e.value.code == "refused-uri" and e.value.source == str(path)
