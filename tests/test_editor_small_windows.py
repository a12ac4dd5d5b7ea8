"""The editor's prompts, vertex tool and overlay: typing replaces a prompt's value, the vertex tool shows
and grabs the outline only, and in small windows (640x480) as in large ones (1024x768) the HUD, the
view panel's labels and the help are all inside the window and none covers another.

The first tests need no window (EditorControls and the layout functions); the last runs the editor in
a real window under Xvfb, as tests/test_editor_window.py does, and reads where the overlay's pieces
are from its trace. With TOON25D_DOC_SHOTS set it saves its pictures under docs/editor/.
"""
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from xwindow import WindowProcess, need
from toon25d.authoring.boundary_loops import boundary_loops
from toon25d.authoring.edit_session import EditSession
from toon25d.authoring.editor_controls import PICK_PIXELS, EditorControls
from toon25d.authoring.editor_window import LABEL_GAP, SMALL_WINDOW, hud_lines, panel_label_boxes

REPO = Path(__file__).resolve().parent.parent
DOCS = REPO / "docs" / "editor"


def controls(name="mouse", start=(0.0, 0.0, 0.0)):
    doc = json.loads((REPO / "samples" / f"{name}.toon.json").read_text())
    return EditorControls(EditSession(doc, name), size=(600, 600), start=start)


# -- prompts -------------------------------------------------------------------------------------

def test_a_prompt_opens_with_its_value_selected_and_typing_replaces_it():
    c = controls(start=(90.0, 0.0, 0.0))
    c.key("f2")
    assert c.prompt.text == "right" and c.prompt.selected
    for ch in "side":
        c.text(ch)
    assert c.prompt.text == "side" and not c.prompt.selected
    c.key("backspace")
    assert c.prompt.text == "sid"  # once typed into, Backspace deletes one character
    c.key("return")
    assert c.status()["key_view"] == "sid"


@pytest.mark.parametrize("keys, typed, result", [
    (["backspace"], "", ""),  # a selected value: Backspace clears it
    (["delete"], "x", "x"),
    (["right"], "_2", "right_2"),  # Right (or End, Home, Left) keeps it, to add to
    (["end", "backspace"], "", "righ"),
    ([], "", "right"),  # Enter at once keeps it
])
def test_the_keys_that_clear_or_keep_a_prompts_value(keys, typed, result):
    c = controls(start=(90.0, 0.0, 0.0))
    c.key("f2")
    for name in keys:
        c.key(name)
    for ch in typed:
        c.text(ch)
    assert c.prompt.text == result
    assert c.status()["prompt"] == {"label": "rename key view", "text": result, "selected": not keys and not typed}


def test_the_color_prompt_takes_a_new_color_typed_over_the_old():
    c = controls()
    c.selected = c.session.part_index("head")
    c.key("c")
    assert c.prompt.selected and c.prompt.text.startswith("#")
    for ch in "#ff3366":
        c.text(ch)
    c.key("return")
    assert c.error == "" and "color of head: #ff3366" in c.message


# -- the vertex tool -----------------------------------------------------------------------------

@pytest.mark.parametrize("part", ["head", "body", "ear_l"])
def test_the_vertex_tool_shows_and_grabs_the_outline_only(part):
    c = controls()
    i = c.session.part_index(part)
    c.selected = i
    triangles = c.session.parts[i].triangles
    outline = np.unique(np.concatenate(boundary_loops(triangles)))
    handles = c.handles(i)
    assert handles.tolist() == outline.tolist() and len(handles) < triangles.max() + 1
    status = c.status()
    assert status["selected_handles"] == outline.tolist()
    pixels = np.array(status["selected_vertices"])
    # A click on an outline vertex grabs it; one on an interior vertex far from the outline grabs none.
    for k in outline[:: max(1, len(outline) // 6)]:
        assert c.vertex_at(i, *pixels[k]) == k
    interior = np.setdiff1d(np.arange(len(pixels)), outline)
    gap = np.array([np.linalg.norm(pixels[outline] - p, axis=1).min() for p in pixels[interior]])
    far = interior[gap > PICK_PIXELS]
    assert len(far), "no interior vertex farther than a pick from the outline"
    for k in far:
        assert c.vertex_at(i, *pixels[k]) is None
    # The mouse head: 145 vertices, 38 on its outline.
    if part == "head":
        assert (len(pixels), len(outline)) == (145, 38)


# -- the overlay's layout -------------------------------------------------------------------------

def overlaps(a, b, gap=0.0):
    return a[0] < b[0] + b[2] + gap and b[0] < a[0] + a[2] + gap and a[1] < b[1] + b[3] and b[1] < a[1] + a[3]


def inside(box, outer):
    return (box[0] >= outer[0] - 1e-9 and box[1] >= outer[1] - 1e-9 and box[0] + box[2] <= outer[0] + outer[2] + 1e-9
            and box[1] + box[3] <= outer[1] + outer[3] + 1e-9)


def test_panel_labels_of_the_four_side_views_are_apart_and_inside():
    """front, right, back, left (and top) on a 180 x 92 panel: the labels used to run together and the
    one at yaw 180 was cut at the edge."""
    panel = (100.0, 50.0, 180.0, 92.0)
    x = lambda yaw: panel[0] + 8 + (yaw + 180) / 360 * (panel[2] - 16)  # noqa: E731  (the window's mapping)
    y = lambda pitch: panel[1] + 8 + (pitch + 90) / 180 * (panel[3] - 16)  # noqa: E731
    dots = [(x(0), y(0)), (x(90), y(0)), (x(180), y(0)), (x(-90), y(0)), (x(0), y(90))]
    sizes = [(24, 9), (24, 9), (22, 9), (16, 9), (14, 9)]  # 7-point text: front, right, back, left, top
    boxes = panel_label_boxes(dots, sizes, panel)
    for k, box in enumerate(boxes):
        assert inside(box, panel), (k, box)
        for other in boxes[:k]:
            assert not overlaps(box, other, LABEL_GAP), (box, other)


@pytest.mark.parametrize("seed", range(5))
def test_panel_labels_never_overlap_where_there_is_room(seed):
    """Random key views (at least a label's width apart in yaw, or on other rows): every label inside the
    panel, on none of the others."""
    rng = np.random.default_rng(seed)
    panel = (0.0, 0.0, 180.0, 92.0)
    n = int(rng.integers(2, 7))
    xs = 8 + np.sort(rng.choice(np.arange(0, 165, 28), size=n, replace=False)) + rng.uniform(0, 4, n)
    dots = [(float(x), float(rng.uniform(8, 84))) for x in xs]
    sizes = [(float(rng.uniform(12, 26)), 9.0) for _ in range(n)]
    boxes = panel_label_boxes(dots, sizes, panel)
    for k, box in enumerate(boxes):
        assert inside(box, panel)
        assert box[2:] == sizes[k]
        for other in boxes[:k]:
            assert not overlaps(box, other, LABEL_GAP), (box, other)


def test_the_short_hud_keeps_what_an_edit_needs():
    c = controls()
    c.selected = c.session.part_index("head")
    status = c.status()
    long, short = hud_lines(status, "mouse", 30.0), hud_lines(status, "mouse", 30.0, short=True, poses=1)
    assert max(map(len, short)) < max(map(len, long))
    text = "\n".join(short)
    for piece in ("yaw 0.0", "key view: front", "weights: front 1.00", "tool: vertex", "selected: head",
                  "Calc: auto", "unsaved edits: 0"):
        assert piece in text, piece
    assert "right 0.00" not in text and "pose" not in short[0]  # no zero weights, no pose line for one pose


# -- in a real window -----------------------------------------------------------------------------

class Editor(WindowProcess):
    """`toon25d edit` in a subprocess at a window size, read through its trace."""

    what = "editor"

    def __init__(self, display, model, tmp_path, size):
        need("xdotool")
        self.shots = tmp_path / "shots"
        self.shots.mkdir(exist_ok=True)
        trace = tmp_path / f"trace-{size[0]}x{size[1]}.jsonl"
        super().__init__(display, [sys.executable, "-m", "toon25d", "edit", str(model), "--trace", str(trace),
                                   "--screenshot-dir", str(self.shots), "--size", f"{size[0]}x{size[1]}",
                                   "--max-fps", "30"], trace, tmp_path / "editor.log", "toon25d edit",
                         lambda s: s.get("frames", 0) >= 1 and s.get("overlay"))

    def screenshot(self, name):
        n = self.states()[-1]["screenshots"]
        self.key("F12")
        self.wait_for(lambda s: s["screenshots"] > n, "a screenshot")
        time.sleep(0.3)
        shot = self.shots / f"toon25d-edit-{n + 1:03d}.png"
        if os.environ.get("TOON25D_DOC_SHOTS"):
            from PIL import Image
            DOCS.mkdir(parents=True, exist_ok=True)
            Image.open(shot).convert("RGB").save(DOCS / name, optimize=True)
        return shot


def check_overlay(overlay, size):
    """Everything inside the window; the HUD beside the panel; labels inside the panel and apart."""
    w, h = size
    window = (0, 0, w, h)
    assert overlay["window"] == [w, h]
    for piece in ("panel", "hud", "help"):
        assert inside(overlay[piece], window), (piece, overlay[piece])
    assert not overlaps(overlay["hud"], overlay["panel"]), overlay
    assert not overlaps(overlay["hud"], overlay["help"]) and not overlaps(overlay["help"], overlay["panel"])
    labels = list(overlay["labels"].values())
    for k, box in enumerate(labels):
        assert inside(box, overlay["panel"]), (box, overlay["panel"])
        for other in labels[:k]:
            assert not overlaps(box, other), (box, other)


@pytest.mark.needs_window
@pytest.mark.parametrize("size", [(640, 480), (1024, 768)], ids=["640x480", "1024x768"])
def test_the_overlay_fits_small_and_large_windows(display, tmp_path, size):
    model = tmp_path / "mouse.toon.json"
    model.write_bytes((REPO / "samples" / "mouse.toon.json").read_bytes())
    ed = Editor(display, model, tmp_path, size)
    try:
        s = ed.wait_for(lambda s: s["key_view"] == "front" and s.get("overlay"), "the front view")
        check_overlay(s["overlay"], size)
        assert (s["overlay"]["help"][2] < 600) == (size[0] < SMALL_WINDOW)  # the short help in a small window
        ed.key("bracketright")
        s = ed.wait_for(lambda s: s["selected"] is not None, "a selected part")
        # A prompt opens with its value selected; typing replaces it.
        ed.key("c")
        s = ed.wait_for(lambda s: s["prompt"] is not None, "the color prompt")
        old = s["prompt"]["text"]
        assert s["prompt"]["selected"] and old.startswith("#")
        check_overlay(s["overlay"], size)
        name = f"editor-{size[0]}x{size[1]}.png"
        ed.screenshot(name)  # F12 works in a prompt too: a picture of it
        ed.xdo("type", "--window", ed.window, "--delay", "40", "#ff3366")
        s = ed.wait_for(lambda s: s["prompt"] is not None and s["prompt"]["text"] == "#ff3366", "the typed color")
        ed.key("Return")
        s = ed.wait_for(lambda s: "color of" in s["message"], "the color")
        assert s["error"] == "" and "#ff3366" in s["message"]
    finally:
        ed.close()
