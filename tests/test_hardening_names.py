"""Issue 23 hardening: names that do not survive `export-svg`, and meshes with a triangle twice.

Found by the adversarial run:

- a mesh holding the same triangle twice (in any vertex order) was accepted, `validate` passed it;
- names that the drawing `toon25d export-svg` writes could not carry back: a view named
  ``right copy``, ``#right``, ``a=b`` or ``pose`` wrote a layer label that imports as something
  else (or not at all); control characters, NUL and U+FFFE wrote XML that is not well-formed; a
  lone surrogate crashed with UnicodeEncodeError; newlines, surrounding spaces and U+2028/U+2029
  changed the names; names that map to one id (``a/b`` and ``a_b``) gave duplicate ids.

Now the reader refuses every name the drawing cannot carry, at ``parts[2].name`` (and ``name``,
``views[1].name``, ``poses[0].name``) with what to use instead, and export-svg makes its ids unique;
every allowed name, non-ASCII included, comes back from export-svg and import exactly.
"""
import copy
import json
import random
import subprocess
import sys

import numpy as np
import pytest

from factory import part_doc, two_view_doc, walk_doc_for_validation
from toon25d.authoring import import_drawing
from toon25d.authoring.export_svg import export_svg
from toon25d.core import ModelError, parse_model, read_model, validate_model

TOON25D = [sys.executable, "-m", "toon25d"]


def cli(*args, timeout=60):
    return subprocess.run(TOON25D + [str(a) for a in args], capture_output=True, text=True, timeout=timeout)


def write(tmp_path, doc, name="m.toon.json"):
    path = tmp_path / name
    path.write_text(json.dumps(doc))
    return path


def renamed_part(doc, index, name):
    """`doc` with part `index` renamed to `name` (in every view's entries too)."""
    doc = copy.deepcopy(doc)
    old = doc["parts"][index]["name"]
    doc["parts"][index]["name"] = name
    views = [v for p in doc.get("poses", []) for v in p["views"]] + doc.get("views", [])
    for view in views:
        view["parts"][name] = view["parts"].pop(old)
    return doc


def ids_of(svg):
    from lxml import etree

    root = etree.fromstring(svg)
    return [e.get("id") for e in root.iter() if isinstance(e.tag, str) and e.get("id") is not None]


def names_of(model):
    """Every name of a model: its own, its parts', and per pose (name, its views' names)."""
    return (model.name, [p.name for p in model.parts],
            [(pose.name if model.posed else None, [v.name for v in pose.views]) for pose in model.poses])


# -- duplicate triangles --------------------------------------------------------------------------

def _with_extra_triangles(doc, part, triangles):
    doc = copy.deepcopy(doc)
    doc["parts"][part]["mesh"]["triangles"].extend(triangles)
    return doc


def test_the_same_triangle_twice_is_refused_in_any_order():
    """Was: accepted (a silent accept: validate passed it, the mesh held that area twice)."""
    doc = two_view_doc()
    tris = doc["parts"][1]["mesh"]["triangles"]
    n = len(tris)
    a, b, c = tris[2]
    bad = _with_extra_triangles(doc, 1, [[a, b, c], [b, c, a], [c, b, a]])
    problems = [str(p) for p in validate_model(bad)]
    assert problems[:3] == [f"parts[ear].mesh.triangles[{n + k}]: the same triangle as triangles[2] ({t} and "
                            f"{[a, b, c]}): give each triangle once"
                            for k, t in enumerate([[a, b, c], [b, c, a], [c, b, a]])], problems
    # The turned-over copy is also clockwise, which the base orientation check would say; it is not
    # reached, the duplicate is what to fix.
    assert len(problems) == 3, problems


def test_validate_names_the_duplicate_triangle(tmp_path):
    """The issue's example: parts[3].mesh.triangles[7], the same as triangles[2]."""
    doc = two_view_doc()
    for k in range(2):
        doc["parts"].append(part_doc(f"p{k}", (4.0 + 3 * k, 0.0)))
        for view in doc["views"]:
            view["parts"][f"p{k}"] = {}
    doc["parts"][3]["name"] = "3"  # all digits: paths write its index
    for view in doc["views"]:
        view["parts"]["3"] = view["parts"].pop("p1")
    tris = doc["parts"][3]["mesh"]["triangles"]
    tris[7] = [tris[2][1], tris[2][2], tris[2][0]]
    path = write(tmp_path, doc)
    res = cli("validate", path)
    assert res.returncode == 1 and "Traceback" not in res.stderr
    assert res.stdout.splitlines() == [f"{path}: parts[3].mesh.triangles[7]: the same triangle as triangles[2] "
                                       f"({tris[7]} and {tris[2]}): give each triangle once"], res.stdout
    res = cli("export", path, "-o", tmp_path / "m.glb")
    assert res.returncode == 1 and not (tmp_path / "m.glb").exists()


def test_many_duplicates_are_summed_up():
    doc = two_view_doc()
    tris = doc["parts"][0]["mesh"]["triangles"]
    problems = validate_model(_with_extra_triangles(doc, 0, copy.deepcopy(tris)))
    assert len(problems) == 6 and problems[-1].message == f"and {len(tris) - 5} more problems in this list"


# -- names the drawing cannot carry ---------------------------------------------------------------

# (what is named, the name, what the message says): each is refused where it is read.
REFUSED = {
    "view with a space": ("view", "right copy", "holds a space (U+0020): a view's name is one word of its drawing "
                                                "layer's label ('NAME yaw=Y pitch=P roll=R'); use '_' or '-' "
                                                "instead, e.g. 'right_copy'"),
    "view with a no-break space": ("view", "right\u00a0copy", "holds U+00A0 (no-break space)"),
    "view starting with #": ("view", "#right", "starts with '#': a drawing layer labelled '#...' is a note that "
                                               "toon25d import skips; remove the '#', e.g. 'right'"),
    "view with =": ("view", "yaw=90", "holds '=': in a drawing layer's label"),
    "view named pose": ("view", "pose", "'pose' cannot name a view in 'views': a drawing layer labelled 'pose ...' "
                                        "is a pose group"),
    "pose with a space": ("pose", "step two", "a pose's name is one word of its drawing layer's label "
                                              "('pose NAME t=T'); use '_' or '-' instead, e.g. 'step_two'"),
    "part with a newline": ("part", "ear\nleft", "'ear\\nleft' holds a line break (U+000A) at character 4: a name "
                                                 "is one line of printable text; remove it"),
    "part with a tab": ("part", "ear\tleft", "holds a tab (U+0009) at character 4"),
    "part with a carriage return": ("part", "ear\r", "holds a carriage return (U+000D)"),
    "part with NUL": ("part", "e\x00ar", "holds NUL (U+0000) at character 2"),
    "part with a control character": ("part", "ear\x1b[31m", "holds the control character U+001B"),
    "part with a C1 control": ("part", "ear\x85", "holds a next-line break (U+0085)"),
    "part with U+FFFE": ("part", "ear\ufffe", "holds U+FFFE at character 4, a noncharacter that XML (the drawing "
                                              "toon25d export-svg writes) cannot hold: remove it"),
    "part with U+FFFF": ("part", "\uffffear", "holds U+FFFF at character 1"),
    "part with a lone surrogate": ("part", "ear\ud800", "holds a lone surrogate (U+D800) at character 4, which is "
                                                        "not text (UTF-8 cannot encode it): remove it"),
    "part with U+2028": ("part", "ear\u2028left", "holds a line separator (U+2028)"),
    "part with U+2029": ("part", "ear\u2029", "holds a paragraph separator (U+2029)"),
    "part with a leading space": ("part", " ear", "starts with a space (U+0020): a name has no space at either end "
                                                  "(a drawing's labels are trimmed: toon25d export-svg, then import, "
                                                  "would drop it); remove it"),
    "part with a trailing space": ("part", "ear ", "ends with a space (U+0020)"),
    "part of spaces": ("part", "   ", "starts with a space"),
    "part ending in an ideographic space": ("part", "ear\u3000", "ends with U+3000 (ideographic space)"),
    "model with a newline": ("model", "two\nview", "holds a line break (U+000A)"),
    "model with a lone surrogate": ("model", "\udcffmodel", "holds a lone surrogate (U+DCFF)"),
    "model with a trailing space": ("model", "twoview ", "ends with a space"),
}
# The refused names a drawing would still carry back: refused so that every name prints on one
# line (a message, Inkscape's one-line label box) and no name has a space at either end.
KEPT_BY_THE_DRAWING = {"part with a newline", "part with a tab", "part with U+2028", "model with a newline",
                       "model with a trailing space"}


def _named(kind, name):
    """A valid model with one name replaced, and the path of that name."""
    if kind == "model":
        return dict(two_view_doc(), name=name), "name"
    if kind == "part":
        return renamed_part(two_view_doc(), 1, name), "parts[1].name"
    if kind == "view":
        doc = two_view_doc()
        doc["views"][1]["name"] = name
        return doc, "views[1].name"
    doc = walk_doc_for_validation()
    doc["poses"][1]["name"] = name
    return doc, "poses[1].name"


@pytest.mark.parametrize("case", list(REFUSED))
def test_a_name_the_drawing_cannot_carry_is_refused_where_it_is_read(case):
    """Was: accepted (and export-svg wrote a drawing that is not XML, imports other names, or crashed)."""
    kind, name, message = REFUSED[case]
    doc, where = _named(kind, name)
    problems = validate_model(doc)
    assert [p.path for p in problems] == [where], [str(p) for p in problems]
    assert message in problems[0].message, problems[0].message
    assert repr(name) in problems[0].message
    assert "\n" not in str(problems[0]) and str(problems[0]).isprintable()


@pytest.mark.parametrize("case", ["view with a space", "part with NUL", "part with a lone surrogate"])
def test_export_svg_refuses_the_name_in_one_line_and_writes_nothing(tmp_path, case):
    """Was: a drawing written (not well-formed, or importing other names), or a UnicodeEncodeError traceback."""
    kind, name, message = REFUSED[case]
    doc, where = _named(kind, name)
    path = write(tmp_path, doc)
    res = cli("export-svg", path, "-o", tmp_path / "x.svg")
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    lines = res.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"toon25d export-svg: {path}: {where}: ") and message in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["m.toon.json"]


def test_a_view_named_pose_inside_a_pose_is_allowed_and_comes_back():
    """Inside a pose group a layer labelled 'pose ...' is a view, so only `views` refuses the name."""
    doc = walk_doc_for_validation()
    for pose in doc["poses"]:
        pose["views"][1]["name"] = "pose"
    model = parse_model(doc)
    assert names_of(import_drawing(export_svg(model)).model) == names_of(model)


def test_a_line_break_in_a_key_prints_on_one_line(tmp_path):
    """Was: an unknown key holding a newline printed its problem over two lines, and a lone surrogate in
    one crashed `validate` (UnicodeEncodeError writing stdout)."""
    doc = two_view_doc()
    doc["views"][1]["parts"]["ear\nx"] = {}
    doc["views"][1]["parts"]["ear\udc80"] = {}
    path = write(tmp_path, doc)
    res = cli("validate", path)
    assert res.returncode == 1 and "Traceback" not in res.stderr, res.stderr
    assert res.stdout.splitlines() == [
        f"{path}: views[right].parts.ear\\nx: unknown part name; did you mean 'ear'? (expected one of: ear, head)",
        f"{path}: views[right].parts.ear\\udc80: unknown part name; did you mean 'ear'? (expected one of: ear, head)",
    ], res.stdout


def test_the_reader_refuses_before_any_file_is_written(tmp_path):
    """`read_model` (every command's reader) raises the located problem."""
    path = write(tmp_path, _named("part", "ear\x00")[0])
    with pytest.raises(ModelError) as caught:
        read_model(path)
    assert [p.path for p in caught.value.problems] == ["parts[1].name"]


def test_export_svg_refuses_a_model_built_without_the_reader():
    """A `Model` made in code (not through `parse_model`) with such a name: a ValueError, no bad XML."""
    import dataclasses

    model = parse_model(two_view_doc())
    parts = [dataclasses.replace(model.parts[0], name="head\x00")] + model.parts[1:]
    with pytest.raises(ValueError, match=r"parts\[0\]\.name: 'head\\x00' holds NUL"):
        export_svg(dataclasses.replace(model, parts=parts))


# -- ids and round trips --------------------------------------------------------------------------

def test_names_that_map_to_one_id_get_unique_ids():
    """Was: duplicate ids (view-front-a_b twice; view 'front-a' part 'b' and view 'front' part 'a-b';
    pose 'pose' view 'x' and pose 'x')."""
    doc = renamed_part(renamed_part(two_view_doc(), 0, "a/b"), 1, "a_b")
    model = parse_model(doc)
    svg = export_svg(model)
    ids = ids_of(svg)
    assert len(ids) == len(set(ids)), ids
    assert "view-front-a_b" in ids and "view-front-a_b-2" in ids
    assert names_of(import_drawing(svg).model) == names_of(model)

    doc = renamed_part(two_view_doc(), 0, "a-b")
    doc = renamed_part(doc, 1, "b")
    doc["views"][1]["name"] = "front-a"
    model = parse_model(doc)
    ids = ids_of(export_svg(model))
    assert len(ids) == len(set(ids)), ids

    doc = walk_doc_for_validation()
    doc["poses"][0]["name"], doc["poses"][1]["name"] = "pose", "front"
    doc["poses"][0]["views"][0]["name"] = "front"  # pose 'pose' view 'front': pose-front, pose 'front''s id
    doc["base_view"] = "front"
    model = parse_model(doc)
    svg = export_svg(model)
    ids = ids_of(svg)
    assert len(ids) == len(set(ids)), ids
    assert names_of(import_drawing(svg).model) == names_of(model)
    assert export_svg(model) == svg  # deterministic


def test_good_models_keep_their_ids():
    """No collision, no change: the ids are what they were (the sample round trips keep their bytes)."""
    ids = ids_of(export_svg(parse_model(two_view_doc())))
    assert sorted(ids) == ["view-front", "view-front-ear", "view-front-head", "view-right", "view-right-ear",
                           "view-right-head"]


# Pieces of allowed names: ASCII punctuation XML must escape, non-ASCII letters, marks, an astral
# character, a noncharacter XML still holds, and (inside part and model names only) spaces.
_PIECES = ["a", "Z", "7", "-", "_", ".", "'", '"', "<", ">", "&", "/", "\\", "!", "?", "(", ")", "[", "]", "{",
           "}", ":", ";", ",", "+", "*", "%", "$", "@", "~", "^", "|", "`", "=", "#",
           "café", "ü", "ß", "Ωμέγα", "猫", "日本語", "한국", "עברית", "e\u0301", "🐱", "\u200d", "\ufdd0", "ǅ"]
_INNER_SPACES = [" ", "\u00a0", "\u3000"]


def _random_name(rng, kind, taken):
    while True:
        pieces = [rng.choice(_PIECES) for _ in range(rng.randint(1, 5))]
        if kind in ("part", "model") and len(pieces) > 1 and rng.random() < 0.5:
            pieces.insert(rng.randint(1, len(pieces) - 1), rng.choice(_INNER_SPACES))
        name = "".join(pieces)
        if kind == "view":
            name = name.replace("=", "+").lstrip("#") or "v"
        if name not in taken and name != "pose":
            taken.add(name)
            return name


def _seeded_doc(seed, posed):
    rng = random.Random(seed)
    parts = set()
    part_names = [_random_name(rng, "part", parts) for _ in range(3)]
    doc = {"format": "toon25d/model", "version": 1, "name": _random_name(rng, "model", set()),
           "parts": [part_doc(n, (3.0 * k, 0.0), segments=6, rings=1) for k, n in enumerate(part_names)]}

    def views(taken):
        return [{"name": _random_name(rng, "view", taken), "rotation": {"yaw": 40 * k},
                 "parts": {n: {} for n in part_names}} for k in range(3)]

    if posed:
        poses = set()
        doc["poses"] = [{"name": _random_name(rng, "pose", poses), "time": 0.5 * k, "views": views(set())}
                        for k in range(2)]
        # The later pose's views have the first pose's names (every pose has the same views).
        for view, first in zip(doc["poses"][1]["views"], doc["poses"][0]["views"]):
            view["name"] = first["name"]
    else:
        doc["views"] = views(set())
    return doc


@pytest.mark.parametrize("seed", range(6))
def test_allowed_names_come_back_from_export_svg_exactly(seed):
    """Seeded names of every allowed kind: export-svg writes well-formed XML with unique ids, and
    import gives back exactly the same names (and the same geometry)."""
    doc = _seeded_doc(seed, posed=seed % 2 == 1)
    assert validate_model(doc) == []
    model = parse_model(doc)
    svg = export_svg(model)
    ids = ids_of(svg)  # lxml parses it: well-formed
    assert len(ids) == len(set(ids)), ids
    back = import_drawing(svg).model
    assert names_of(back) == names_of(model)
    for a, b in zip(model.parts, back.parts):
        assert np.array_equal(a.triangles, b.triangles) and np.abs(a.vertices - b.vertices).max() < 1e-9


def test_the_refused_names_the_drawing_really_loses():
    """The other side of the rules: with them switched off (names read and written as they are),
    every refused name but `KEPT_BY_THE_DRAWING` gives a drawing that is not XML, does not import,
    or imports other names, or crashes the writer; those few are refused to keep names on one line."""
    import importlib

    from toon25d.authoring import DrawingError

    # The modules (their packages export functions of the same names).
    reader = importlib.import_module("toon25d.core.read_model")
    names = importlib.import_module("toon25d.core.model_names")
    views = importlib.import_module("toon25d.core.view_checks")
    writer = importlib.import_module("toon25d.authoring.export_svg")
    lost = set()
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(reader._Checker, "name", lambda self, value, path, kind, top_level=True: self.string(value, path))
        patch.setattr(names, "name_problem", lambda name, kind, top_level=True: None)
        patch.setattr(views, "name_problem", lambda name, kind, top_level=True: None)
        patch.setattr(writer, "name_problem", lambda name, kind, top_level=True: None)
        for case, (kind, name, _) in REFUSED.items():
            model = parse_model(_named(kind, name)[0])
            try:
                back = import_drawing(export_svg(model)).model
            except (UnicodeEncodeError, DrawingError):
                lost.add(case)
                continue
            if names_of(back) != names_of(model):
                lost.add(case)
    assert set(REFUSED) - lost == KEPT_BY_THE_DRAWING
