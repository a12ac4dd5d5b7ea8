"""The editor keeps what issue 20 added to the model: vertex colors, line art, depth offsets, line widths,
mirrored entries, through load, edit, undo and save; a fill's outline follows an edit of the fill.

Drawings are imported once per module (frog is 17 fills, 17 outlines and a line part, a gradient belly,
a mirrored foot; gradient_belly has two gradient fills; strokes has outlines and line parts).
Tolerances: 1e-9 of a part's size where two answers are the same computation up to rounding.
"""
import copy
import difflib
import json
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

from test_artist_messages import SPIN, spun_brow_drawing
from toon25d.authoring import import_drawing
from toon25d.authoring.edit_session import EditError, EditSession
from toon25d.cli.cmd_edit import open_session
from toon25d.core import euler_to_matrix, parse_model, triangle_signed_areas, validate_model
from toon25d.core.document_json import document_json
from toon25d.cli.errors import UserError

REPO = Path(__file__).resolve().parent.parent
DRAWINGS = {
    "frog": REPO / "samples" / "drawings" / "frog.svg",
    "gradient_belly": REPO / "tests" / "data" / "gradient_belly.svg",
    "strokes": REPO / "tests" / "data" / "drawn" / "strokes.svg",
}


@pytest.fixture(scope="module")
def documents():
    """Each drawing's imported source document (imported once: frog takes seconds)."""
    return {name: import_drawing(str(path)).document for name, path in DRAWINGS.items()}


def views_of(doc):
    return doc["views"] if "views" in doc else [v for pose in doc["poses"] for v in pose["views"]]


def changed_lines(a, b):
    """The lines of `document_json(b)` that differ from `document_json(a)` (added or replaced)."""
    diff = difflib.ndiff(document_json(a).splitlines(), document_json(b).splitlines())
    return [line[2:] for line in diff if line.startswith("+ ")]


def same_arrays(a, b):
    if a is None or b is None:
        return a is None and b is None
    return np.asarray(a).shape == np.asarray(b).shape and np.array_equal(a, b, equal_nan=True)


def assert_same_model(got, want, color_tol=0.0):
    """Every field of two core models equal: parts (vertex colors, line art) and views (line widths...);
    the views' colors within `color_tol`."""
    assert [p.name for p in got.parts] == [p.name for p in want.parts]
    for p, q in zip(got.parts, want.parts):
        for f in ("color", "vertices", "triangles", "vertex_colors"):
            assert same_arrays(getattr(p, f), getattr(q, f)), (p.name, f)
        assert p.depth_bias == q.depth_bias and p.line == q.line, p.name
    for pose, ref in zip(got.poses, want.poses):
        for v, w in zip(pose.views, ref.views):
            for f in fields(v):
                a, b = getattr(v, f.name), getattr(w, f.name)
                if f.name == "shapes":
                    assert all(same_arrays(x, y) for x, y in zip(a, b)), v.name
                elif f.name == "colors":
                    assert np.abs(a - b).max() <= color_tol, v.name
                elif isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
                    assert same_arrays(a, b), (v.name, f.name)
                else:
                    assert a == b, (v.name, f.name)


# -- load and save unchanged ---------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_a_drawing_opened_and_saved_unchanged_gives_the_same_document(documents, name):
    doc = documents[name]
    s = EditSession(copy.deepcopy(doc))
    assert document_json(s.document()) == document_json(doc)
    # The session's own model is the reader's: vertex colors, line art, line widths, depth offsets.
    assert_same_model(s.model(), parse_model(doc))


def test_what_the_documents_hold(documents):
    """The drawings exercise every field this file checks (else the tests above prove little)."""
    frog = documents["frog"]
    assert any("colors" in p["mesh"] for p in frog["parts"])
    assert any("of" in p.get("line", {}) for p in frog["parts"])
    assert any("samples" in p.get("line", {}) for p in frog["parts"])
    entries = [e for v in views_of(frog) for e in v["parts"].values()]
    assert any(e.get("mirrored") for e in entries) and any("depth_offset" in e for e in entries)
    assert sum("colors" in p["mesh"] for p in documents["gradient_belly"]["parts"]) == 2
    assert sum("line" in p for p in documents["strokes"]["parts"]) >= 2


@pytest.mark.parametrize("name", sorted(DRAWINGS))
def test_every_entry_written_from_the_arrays_is_the_entry_read(documents, name):
    """Each entry rewritten (an edit that puts the same vertices back) writes back what it read: its
    keys in their order, its mirrored mark, depth offset, hidden flag, anchor and color."""
    doc = documents[name]
    s = EditSession(copy.deepcopy(doc))
    for p, pose in enumerate(s.poses):
        for j, _ in enumerate(pose.views):
            for i in range(len(s.parts)):
                s.set_vertices(p, j, i, s.entry(p, j, i).vertices.copy())
    assert all(e.source is None for pose in s.poses for v in pose.views for e in v.entries)
    assert document_json(s.document()) == document_json(doc)


def test_a_line_width_is_kept_through_an_edit(documents):
    doc = copy.deepcopy(documents["frog"])
    right = next(v for v in doc["views"] if v["name"] == "right")
    right["parts"]["smile"]["line_width"] = 4.5
    s = EditSession(copy.deepcopy(doc))
    j, i = s.view_index(0, "right"), s.part_index("smile")
    assert s.model().key_views[j].line_widths[i] == 4.5
    moved = s.entry(0, j, i).vertices + [0.5, 0.0]
    s.set_vertices(0, j, i, moved)
    out = s.document()
    saved = next(v for v in out["views"] if v["name"] == "right")["parts"]["smile"]
    assert saved["line_width"] == 4.5 and saved.get("depth_offset") == right["parts"]["smile"].get("depth_offset")
    assert list(saved) == list(right["parts"]["smile"])  # the keys in the order read
    assert parse_model(out).key_views[j].line_widths[i] == 4.5


# -- one edit changes one thing --------------------------------------------------------------------

@pytest.mark.parametrize("name, view, part", [
    ("frog", "right", "foot_r_outline"),  # mirrored (every triangle clockwise), edited on its own
    ("frog", "right", "smile"),  # a line part with a depth offset
    ("gradient_belly", "right", "belly"),  # a gradient fill with a depth offset
    ("strokes", "right", "brow_r"),  # a line part with butt caps
    ("strokes", "left", "arm_r_outline"),  # an outline edited on its own, in one view
])
def test_moving_one_vertex_changes_only_that_vertex(documents, name, view, part):
    doc = documents[name]
    s = EditSession(copy.deepcopy(doc))
    j, i = s.view_index(0, view), s.part_index(part)
    assert not s.outlines_of(i)  # a fill with an outline: the outline follows (tests below)
    before = s.entry(0, j, i).vertices.copy()
    # A vertex nudged by a thousandth of the part's size: nothing flips, and the number changes.
    k = int(np.argmax(before[:, 0]))
    moved = before.copy()
    moved[k] += 1e-3 * np.ptp(before, axis=0).max()
    s.set_vertices(0, j, i, moved)
    assert s.flipped() == []
    s.solver()  # Calc runs: a mirrored drawing is not a flipped one
    out = s.document()
    lines = changed_lines(doc, out)
    assert len(lines) == 1 and json.loads(lines[0].strip().rstrip(",")) == moved[k].tolist(), lines
    assert validate_model(out) == []
    assert_same_model(parse_model(out), s.model())
    s.undo()
    assert document_json(s.document()) == document_json(doc)
    s.redo()
    assert document_json(s.document()) == document_json(out)


def test_a_mirrored_drawing_that_is_turned_back_is_flipped(documents):
    s = EditSession(copy.deepcopy(documents["frog"]))
    j, i = s.view_index(0, "right"), s.part_index("foot_r")
    e = s.entry(0, j, i)
    assert e.mirrored and len(s.flipped_triangles(0, j, i)) == 0
    # Mirrored back (x -> -x about the anchor): every triangle counter-clockwise, which a mirrored entry is not.
    c = s.anchor_of(0, j, i)
    s.set_vertices(0, j, i, (e.vertices - c) * [-1.0, 1.0] + c)
    assert len(s.flipped_triangles(0, j, i)) == len(s.parts[i].triangles)
    assert [(v, p) for _, v, p, _ in s.flipped()] == [(j, i)]
    with pytest.raises(Exception, match="not turned over like the rest of this mirrored drawing"):
        s.solver()
    assert s.validate()  # the reader refuses it too


def test_a_gradient_fill_keeps_its_colors_when_its_base_shape_is_edited(documents):
    doc = documents["gradient_belly"]
    s = EditSession(copy.deepcopy(doc))
    b, i = s.base_index, s.part_index("belly")
    s.transform_part(0, b, i, translate=(1.0, 2.0))
    out = s.document()
    part = out["parts"][i]
    assert part["mesh"]["colors"] == doc["parts"][i]["mesh"]["colors"]
    assert part["mesh"]["vertices"] != doc["parts"][i]["mesh"]["vertices"]
    assert list(part["mesh"]) == list(doc["parts"][i]["mesh"])
    assert same_arrays(parse_model(out).parts[i].vertex_colors, s.model().parts[i].vertex_colors)
    # A depth bias edit keeps the part's JSON (its colors) and writes only the bias.
    s.set_depth_bias(i, 0.25)
    assert s.document()["parts"][i] == dict(part, depth_bias=0.25)
    s.undo()
    s.undo()
    assert document_json(s.document()) == document_json(doc)


# -- the outline follows its fill -------------------------------------------------------------------

def outline_straddles_fill(session, pose, view, fill, outline):
    """Whether every boundary vertex of the fill lies between its two strip vertices (left k, right k),
    on the segment joining them: what `line_vertices` builds (offsets along one bisector, either way).

    Returns the largest distance of a boundary vertex from its segment, over the part's size.
    """
    from toon25d.authoring.boundary_loops import boundary_loops

    fv = session.entry(pose, view, fill).vertices
    ov = session.entry(pose, view, outline).vertices
    worst, base = 0.0, 0
    for loop in boundary_loops(session.parts[fill].triangles):
        m = len(loop)
        left, right = ov[base:base + m], ov[base + m:base + 2 * m]
        p = fv[loop]
        seg = right - left
        t = np.clip(np.einsum("ij,ij->i", p - left, seg) / np.einsum("ij,ij->i", seg, seg), 0.0, 1.0)
        worst = max(worst, float(np.linalg.norm(left + t[:, None] * seg - p, axis=1).max()))
        base += 2 * m
    return worst / float(np.ptp(fv, axis=0).max())


@pytest.mark.parametrize("view", ["right", "front"])
def test_an_outline_follows_a_drag_of_its_fill(documents, view):
    doc = documents["frog"]
    s = EditSession(copy.deepcopy(doc))
    j, i = s.view_index(0, view), s.part_index("arm_r")
    (o,) = s.outlines_of(i)
    assert s.parts[o].name == "arm_r_outline"
    e = s.entry(0, j, i)
    # Pull the rightmost vertex out by a tenth of the part (a drag's result).
    moved = e.vertices.copy()
    k = int(np.argmax(moved[:, 0]))
    moved[k] += [0.1 * np.ptp(moved, axis=0).max(), 0.0]
    before = {key: copy.deepcopy(val) for key, val in enumerate(views_of(doc))}
    s.set_vertices(0, j, i, moved)
    assert s.flipped() == []
    # The outline still runs round the fill's new boundary there (1e-9: rounding of the offsets).
    assert outline_straddles_fill(s, 0, j, i, o) < 1e-9
    out = s.document()
    changed = {(v["name"], name) for v, w in zip(views_of(out), before.values())
               for name in v["parts"] if v["parts"][name] != w["parts"].get(name)}
    if view == "front":  # the base view: the meshes change, and the entries that are relative to them
        assert out["parts"][o]["mesh"]["vertices"] != doc["parts"][o]["mesh"]["vertices"]
        assert out["parts"][i]["mesh"]["vertices"] != doc["parts"][i]["mesh"]["vertices"]
        assert changed <= {(v["name"], n) for v in views_of(doc) for n in ("arm_r", "arm_r_outline")}
        assert ("front", "arm_r_outline") in changed  # its anchor is the fill's, which moved
    else:
        assert changed == {("right", "arm_r"), ("right", "arm_r_outline")}
        assert out["parts"] == doc["parts"]
        # Its anchor is the fill's: one 3D anchor for both.
        saved = next(v for v in out["views"] if v["name"] == "right")["parts"]
        assert np.abs(np.array(saved["arm_r_outline"]["anchor"]) - s.anchor_of(0, j, i)).max() < 1e-9 * 100
    assert validate_model(out) == []
    # Fill and outline come back in one undo step.
    s.undo()
    assert document_json(s.document()) == document_json(doc)


def test_an_outline_follows_a_turned_over_fill(documents):
    """frog's foot_r is mirrored in 'right': its outline is turned over with it (every triangle clockwise)."""
    s = EditSession(copy.deepcopy(documents["frog"]))
    j, i = s.view_index(0, "right"), s.part_index("foot_r")
    (o,) = s.outlines_of(i)
    s.transform_part(0, j, i, translate=(2.0, -1.0), rotate=10.0)
    assert outline_straddles_fill(s, 0, j, i, o) < 1e-9  # rounding of the offsets
    assert np.all(triangle_signed_areas(s.entry(0, j, o).vertices, s.parts[o].triangles) < 0)
    assert s.entry(0, j, o).mirrored and s.entry(0, j, i).mirrored
    assert s.flipped() == [] and validate_model(s.document()) == []


def test_an_outline_edited_on_its_own_base_mesh_is_left_alone(documents):
    """An outline whose base mesh no longer comes from its fill (the artist reshaped it) does not follow."""
    s = EditSession(copy.deepcopy(documents["frog"]))
    b, j, i = s.base_index, s.view_index(0, "right"), s.part_index("arm_r")
    (o,) = s.outlines_of(i)
    s.transform_part(0, b, o, scale=1.2)
    kept = s.entry(0, j, o)
    s.transform_part(0, j, i, translate=(1.0, 0.0))
    assert s.entry(0, j, o) is kept


# -- key views the editor adds ----------------------------------------------------------------------

def test_an_added_key_view_where_a_part_is_turned_over_marks_it_mirrored(documents):
    doc = copy.deepcopy(documents["frog"])
    s = EditSession(doc)
    i = s.part_index("foot_r")
    j = s.add_key_view(0, 60.0, 0.0, 0.0, name="three_quarter")
    new = s.entry(0, j, i)
    assert np.all(triangle_signed_areas(new.vertices, s.parts[i].triangles) < 0) and new.mirrored
    mirrored = {s.parts[k].name for k, e in enumerate(s.poses[0].views[j].entries) if e.mirrored}
    assert mirrored == {"foot_r", "foot_r_outline"}
    # Depth offsets blend with the view weights: parts that give them keep one (here the belly's).
    assert s.entry(0, j, s.part_index("belly")).depth_offset is not None
    out = s.document()
    assert validate_model(out) == []
    added = next(v for v in out["views"] if v["name"] == "three_quarter")["parts"]
    assert added["foot_r"]["mirrored"] is True and "mirrored" not in added["foot_l"]
    # Outlines round their fills' new drawings (rounding of the offsets).
    for fill in ("body", "foot_r", "belly"):
        f = s.part_index(fill)
        assert outline_straddles_fill(s, 0, j, f, s.outlines_of(f)[0]) < 1e-9
    s.solver()  # Calc runs with the new view
    # The solver's colors are saved as hex where within 1e-12 of 8 bits (`edit_colors.json_color`).
    assert_same_model(parse_model(out), s.model(), color_tol=1e-12)


@pytest.mark.parametrize("yaw, pitch", [(40.0, 10.0), (135.0, 20.0)])
def test_an_added_key_view_keeps_the_depths_the_solver_shows_there(documents, yaw, pitch):
    """The new view's depth offsets are the blend of the others' there, so nothing jumps in depth
    (without them the belly's depths move by 6% to 17% of the height and the stacking changes)."""
    s = EditSession(copy.deepcopy(documents["gradient_belly"]))
    R = euler_to_matrix(yaw, pitch, 0.0)
    depths = s.solver().evaluate(R[None]).depths[0]
    s.add_key_view(0, yaw, pitch, 0.0)
    again = s.solver().evaluate(R[None]).depths[0]
    # 1e-4 of the height: the 3D anchors are estimated again with one more view (least squares).
    assert np.abs(again - depths).max() < 1e-4 * s.model().height


def test_a_key_view_is_not_added_where_a_part_is_edge_on(documents):
    """frog's foot_r is mirrored in 'right' and not in 'front': a little past yaw 45 it is edge-on, some
    triangles turned and the rest not (measured: between 45.365 and 45.415), which no key drawing can be
    (as drawn, or mirrored)."""
    s = EditSession(copy.deepcopy(documents["frog"]))
    with pytest.raises(EditError, match=r"'foot_r' \(\d+ of \d+ triangles turned\).* turns? over here"):
        s.add_key_view(0, 45.375, 0.0, 0.0)
    assert len(s.poses[0].views) == len(documents["frog"]["views"]) and not s.can_undo


# -- recovering unfinished work ---------------------------------------------------------------------

def test_recover_opens_a_mirrored_drawing_left_half_turned(documents):
    doc = copy.deepcopy(documents["frog"])
    right = next(v for v in doc["views"] if v["name"] == "right")
    entry = right["parts"]["foot_r"]
    v = np.array(entry["vertices"])
    c = v.mean(axis=0)
    entry["vertices"] = ((v - c) * [-1.0, 1.0] + c).tolist()  # every triangle counter-clockwise now
    s, flipped = EditSession.recover(doc)
    assert flipped == ["views[right].parts.foot_r.vertices"]
    j, i = s.view_index(0, "right"), s.part_index("foot_r")
    assert s.entry(0, j, i).mirrored
    saved = next(v for v in s.document()["views"] if v["name"] == "right")["parts"]["foot_r"]
    assert saved["mirrored"] is True and list(saved) == list(entry)


# -- toon25d edit prints a drawing's warnings ------------------------------------------------------

def test_edit_prints_the_warnings_of_a_drawing(tmp_path, capsys):
    drawing = tmp_path / "brow.svg"
    drawing.write_bytes(spun_brow_drawing())
    open_session(str(drawing))
    err = capsys.readouterr().err
    assert err.count(SPIN) == 1 and f"toon25d edit: {drawing}: warning: view 'right' > part 'brow'" in err


def test_edit_prints_the_warnings_of_a_drawing_it_cannot_import(tmp_path, capsys):
    drawing = tmp_path / "broken.svg"
    drawing.write_bytes(spun_brow_drawing(broken=True))
    with pytest.raises(UserError, match="hole"):
        open_session(str(drawing))
    err = capsys.readouterr().err
    assert err.count(SPIN) == 1 and f"toon25d edit: {drawing}: warning: view 'right' > part 'brow'" in err
