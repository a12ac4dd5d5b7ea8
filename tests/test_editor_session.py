"""The editor's operations without a window: edits, ARAP drags, key views, undo/redo, the saved document.

Tolerances: 1e-9 of the model height where an answer is exact up to rounding
(a rigid move, the solver at its own key view).
"""
import json
from pathlib import Path

import numpy as np
import pytest

from toon25d.authoring.edit_colors import parse_color
from toon25d.authoring.edit_session import EditError, EditSession
from toon25d.authoring.vertex_drag import drag_vertex_precompute
from toon25d.core import euler_to_matrix, parse_model, triangle_signed_areas

REPO = Path(__file__).resolve().parent.parent


def load(name):
    path = REPO / "samples" / f"{name}.toon.json"
    return json.loads(path.read_text()), str(path)


def session(name="mouse"):
    doc, path = load(name)
    return EditSession(doc, path), doc


def changed_entries(a, b):
    """(view, part) pairs whose JSON differs between two documents without poses."""
    out = set()
    for va, vb in zip(a["views"], b["views"]):
        for part in va["parts"]:
            if va["parts"][part] != vb["parts"].get(part):
                out.add((va["name"], part))
    return out


@pytest.mark.parametrize("name", ["ghost", "robot", "parade"])
def test_an_unedited_session_writes_the_document_it_read(name):
    s, doc = session(name)
    assert s.document() == doc


def test_moving_a_whole_part_is_rigid_and_touches_one_entry():
    s, doc = session()
    i, j = s.part_index("ear_l"), s.view_index(0, "right")
    before = s.entry(0, j, i).vertices.copy()
    center = s.anchor_of(0, j, i)
    s.transform_part(0, j, i, translate=(3.0, -2.0), rotate=30.0)
    after = s.entry(0, j, i).vertices
    a = np.radians(30.0)
    R = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    expected = center + np.array([3.0, -2.0]) + (before - center) @ R.T
    assert np.abs(after - expected).max() < 1e-9 * s.model().height
    # Distances between vertices are kept: no distortion.
    tri = s.parts[i].triangles
    assert np.allclose(triangle_signed_areas(after, tri), triangle_signed_areas(before, tri), rtol=1e-9)
    assert changed_entries(doc, s.document()) == {("right", "ear_l")}
    parse_model(s.document())


def test_dragging_a_vertex_holds_the_pins_and_follows_rigidly():
    s, _ = session()
    i, j = s.part_index("head"), s.view_index(0, "right")
    rest = s.entry(0, j, i).vertices.copy()
    pins = [0, 5, 10]
    drag = drag_vertex_precompute(s, 0, j, i, 20, pins=pins)
    target = rest[20] + [4.0, 3.0]
    got = drag.move(target)
    assert np.array_equal(got[pins], rest[pins]) and np.allclose(got[20], target)
    assert np.all(triangle_signed_areas(got, s.parts[i].triangles) > 0)
    drag.commit()
    assert np.array_equal(s.entry(0, j, i).vertices, got)
    # With no pin and the whole part within the radius, the drag moves the part rigidly.
    k = s.part_index("nose")
    nose = s.entry(0, j, k).vertices.copy()
    drag = drag_vertex_precompute(s, 0, j, k, 3, radius=10.0)
    got = drag.move(nose[3] + [2.0, -1.0])
    assert np.abs(got - (nose + [2.0, -1.0])).max() < 1e-9 * s.model().height


@pytest.mark.parametrize("name, view", [("mouse", (45.0, 0.0, 0.0)), ("parade", (30.0, 15.0, 0.0)),
                                        ("robot", (45.0, -20.0, 0.0)), ("ghost", (60.0, 10.0, 30.0))])
def test_adding_a_key_view_changes_nothing_the_solver_shows_there(name, view):
    s, _ = session(name)
    R = euler_to_matrix(*view)
    before = s.solver().evaluate(R[None], time=s.poses[0].time)
    j = s.add_key_view(0, *view, name="three_quarter")
    assert s.poses[0].views[j].name == "three_quarter"
    after = s.solver().evaluate(R[None], time=s.poses[0].time)
    h = s.model().height
    for a, b in zip(before.shapes, after.shapes):
        assert np.abs(a - b).max() < 1e-9 * h
    assert np.abs(before.anchors - after.anchors).max() < 1e-9 * h
    assert np.abs(before.colors - after.colors).max() < 1e-9
    # The weights there are one-hot on the new view (columns: every pose's key views in turn).
    assert after.weights[0, s.solver().key_names.index("three_quarter")] == pytest.approx(1.0)
    parse_model(s.document())
    with pytest.raises(EditError, match="already"):
        s.add_key_view(0, *view)


def test_undo_and_redo_over_a_hundred_steps():
    s, doc = session()
    i, j = s.part_index("tail"), s.view_index(0, "back")
    rng = np.random.default_rng(1)
    states = []
    for _ in range(120):
        s.transform_part(0, j, i, translate=rng.normal(0, 0.5, 2))
        states.append(s.entry(0, j, i).vertices.copy())
    for _ in range(120):
        assert s.undo() == "transform part"
    assert s.undo() is None
    assert s.document() == doc
    for _ in range(120):
        assert s.redo() == "transform part"
    assert s.redo() is None
    assert np.array_equal(s.entry(0, j, i).vertices, states[-1])
    # A new edit after undo drops the redo branch.
    s.undo()
    s.set_hidden(0, j, i, True)
    assert not s.can_redo


def test_key_views_delete_rename_and_their_undo():
    s, doc = session()
    j = s.view_index(0, "right")
    s.rename_key_view(0, j, "profile")
    assert [v.name for v in s.poses[0].views][j] == "profile"
    d = s.document()
    assert d["views"][j]["name"] == "profile" and d["views"][j]["parts"] == doc["views"][j]["parts"]
    s.delete_key_view(0, j)
    assert "profile" not in [v.name for v in s.poses[0].views]
    parse_model(s.document())
    with pytest.raises(EditError, match="base view"):
        s.delete_key_view(0, s.base_index)
    s.undo()
    s.undo()
    assert s.document() == doc
    with pytest.raises(EditError, match="taken"):
        s.rename_key_view(0, j, "front")


@pytest.mark.parametrize("name", ["a=b", "#sketch", "pose", "tab\there", "nul\x00"])
def test_a_key_view_name_the_reader_refuses_is_refused_in_the_editor(name):
    """The editor names views only as the source reader (and so a drawing's layer label) can carry them."""
    s, doc = session()
    with pytest.raises(EditError, match="rename key view: "):
        s.rename_key_view(0, s.view_index(0, "right"), name)
    with pytest.raises(EditError, match="add key view: "):
        s.add_key_view(0, 30.0, 0.0, 0.0, name=name)
    assert s.document() == doc  # nothing changed


def test_colors_opacity_hidden_and_depth_bias():
    s, doc = session()
    i, j = s.part_index("muzzle"), s.view_index(0, "right")
    s.set_color(0, j, i, parse_color("#ff000080"))
    s.set_hidden(0, j, i, True)
    s.set_depth_bias(i, 2.5)
    d = s.document()
    entry = d["views"][j]["parts"]["muzzle"]
    assert entry["color"] == "#ff000080" and entry["hidden"] is True
    assert d["parts"][i]["depth_bias"] == 2.5
    m = parse_model(d)
    assert m.key_views[j].hidden[i] and m.key_views[j].colors[i][3] == 0.0
    with pytest.raises(EditError, match="rrggbb"):
        parse_color("#12345")


def test_editing_the_base_view_keeps_every_other_view_as_it_was():
    s, doc = session("chick")
    i = s.part_index("beak")
    before = parse_model(doc)
    s.transform_part(0, s.base_index, i, translate=(1.0, 0.5))
    after = parse_model(s.document())
    # Other views' entries that were relative to the base shape are written out as vertices: unchanged drawings.
    for va, vb in zip(before.key_views[1:], after.key_views[1:]):
        for sa, sb in zip(va.shapes, vb.shapes):
            assert np.abs(sa - sb).max() < 1e-9 * before.height
    assert np.abs(after.parts[i].vertices - before.parts[i].vertices - [1.0, 0.5]).max() < 1e-9 * before.height


def test_an_invalid_edit_is_found_before_saving():
    s, _ = session()
    i, j = s.part_index("ear_l"), s.view_index(0, "right")
    v = s.entry(0, j, i).vertices.copy()
    v[:, 0] *= -1.0  # mirrored: every triangle flips
    s.set_vertices(0, j, i, v)
    problems = s.validate()
    assert problems and any("views[right].parts.ear_l" in str(p) for p in problems)


def test_poses_are_edited_one_at_a_time():
    s, doc = session("robot")
    assert len(s.poses) == 2
    j = s.view_index(1, "right")
    i = s.part_index(s.parts[0].name)
    s.transform_part(1, j, i, translate=(2.0, 0.0))
    d = s.document()
    assert d["poses"][0] == doc["poses"][0]
    assert d["poses"][1]["views"][j]["parts"][s.parts[0].name] != doc["poses"][1]["views"][j]["parts"][s.parts[0].name]
    parse_model(d)


def test_saving_is_validated_atomic_and_clears_the_autosave(tmp_path):
    from toon25d.cli.cmd_edit import make_autosave, make_save, open_session, save_paths

    src = REPO / "samples" / "chick.toon.json"
    path = tmp_path / "chick.toon.json"
    path.write_bytes(src.read_bytes())
    target, autosave_path = save_paths(str(path))
    assert target == str(path) and autosave_path == str(tmp_path / "chick.autosave.toon.json")
    s = open_session(str(path))
    save, autosave = make_save(target, autosave_path, False), make_autosave(autosave_path)
    i, j = s.part_index("beak"), s.view_index(0, "right")
    v = s.entry(0, j, i).vertices.copy()
    v[:, 0] *= -1.0
    s.set_vertices(0, j, i, v)
    autosave(s)  # unsaved work kept beside the file, even invalid
    assert json.loads(Path(autosave_path).read_text())["views"][j]["parts"]["beak"]["vertices"] == v.tolist()
    with pytest.raises(ValueError, match=r"views\[right\]\.parts\.beak"):
        save(s)
    assert path.read_bytes() == src.read_bytes()
    s.undo()
    s.transform_part(0, j, i, translate=(1.0, 0.0))
    assert save(s) == f"saved {path}"
    assert not Path(autosave_path).exists()
    assert parse_model(json.loads(path.read_text())).key_views[j].shapes[i][0][0] == pytest.approx(
        s.entry(0, j, i).vertices[0][0])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["chick.toon.json"]  # no temporary left behind
    # A drawing opens too, and is saved beside it as a model.
    drawing = REPO / "samples" / "drawings" / "pebble.svg"
    assert open_session(str(drawing)).name == "pebble"
    assert save_paths(str(drawing))[0].endswith("pebble.toon.json")
