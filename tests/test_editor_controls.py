"""The editor's behaviour without a window: keys, prompts, selection, Calc, key views and their undo."""
import json
from pathlib import Path

import numpy as np
import pytest

from toon25d.authoring.edit_session import EditError, EditSession
from toon25d.authoring.editor_controls import EditorControls

REPO = Path(__file__).resolve().parent.parent


def controls(name="mouse", start=(0.0, 0.0, 0.0)):
    doc = json.loads((REPO / "samples" / f"{name}.toon.json").read_text())
    return EditorControls(EditSession(doc, name), size=(600, 600), start=start)


def type_into(c, text):
    for ch in text:
        c.text(ch)


def test_brackets_walk_the_parts_from_the_first():
    c = controls()
    c.key("bracketright")
    assert c.selected == 0
    c.key("bracketright")
    assert c.selected == 1
    c.selected = None
    c.key("bracketleft")
    assert c.selected == len(c.session.parts) - 1


def test_edits_away_from_a_key_view_ask_for_one_and_ctrl_k_adds_it():
    c = controls(start=(45.0, 0.0, 0.0))
    assert c.frame().key_view is None
    c.key("bracketright")
    c.key("x")  # hide: needs a key view
    assert "not at a key view" in c.error
    c.key("k", ctrl=True)
    assert c.prompt is not None and c.prompt.text == "key4"
    for _ in range(4):
        c.key("backspace")
    type_into(c, "three_quarter")
    c.key("return")
    assert c.frame().key_view is not None and c.status()["key_view"] == "three_quarter"
    # Undo takes it away, and the camera's key views follow: K visits only the four drawn ones.
    c.key("z", ctrl=True)
    seen = set()
    for _ in range(6):
        c.key("k")
        seen.add(c.status()["key_view"])
    assert seen == {"front", "right", "left", "back"}


def test_a_key_view_name_with_a_space_is_refused():
    c = controls(start=(30.0, 0.0, 0.0))
    with pytest.raises(EditError, match="space"):
        c.session.add_key_view(0, 30.0, 0.0, 0.0, name="my view")


def test_automatic_calc_off_marks_the_frame_stale_until_f5():
    c = controls(start=(60.0, 0.0, 0.0))
    c.frame()  # what the window drew
    c.key("f5", shift=True)
    assert not c.auto_calc
    c.camera.set_view(90.0, 0.0, 0.0)
    c.selected = c.session.part_index("tail")
    c.session.transform_part(0, c.key_view, c.selected, translate=(5.0, 0.0))
    c._edited("moved")
    c.camera.set_view(60.0, 0.0, 0.0)
    assert c.frame().exact is False and c.status()["exact"] is False
    c.key("f5")
    assert c.frame().exact is True


def test_player_only_keys_do_nothing_in_the_editor():
    c = controls()
    before = (c.camera.state.time, c.camera.state.turntable)
    for key in ("space", "t", "s"):
        assert c.key(key) is False
    assert (c.camera.state.time, c.camera.state.turntable) == before
    assert c.key("h") and c.camera.state.hud is False


def test_a_flipped_drawing_is_reported_not_solved_and_can_be_reopened(tmp_path):
    c = controls(start=(90.0, 0.0, 0.0))
    ses = c.session
    j, i = c.key_view, ses.part_index("ear_l")
    v = ses.entry(0, j, i).vertices.copy()
    v[:, 0] *= -1.0
    ses.set_vertices(0, j, i, v)
    c._edited("flipped")
    c.camera.set_view(60.0, 0.0, 0.0)
    f = c.frame()
    assert "flipped" in c.error and f.exact is False and f.key_view is None
    # The unsaved (invalid) document opens again for fixing: its flipped drawing as it was.
    doc = ses.document()
    reopened, flipped = EditSession.recover(doc, "autosave")
    assert flipped == ["views[right].parts.ear_l.vertices"]
    assert np.array_equal(reopened.entry(0, j, i).vertices, v)
    assert reopened.validate()  # still refused until fixed
    reopened.set_vertices(0, j, i, v * [-1.0, 1.0])
    assert reopened.validate() == []
