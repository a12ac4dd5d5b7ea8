"""The editor in a real window under Xvfb, driven by xdotool like an artist's session.

The editor runs as ``python -m toon25d edit`` in its own process; xdotool sends
real X events; the editor's ``--trace`` file reports its state (including where
each part's anchor is on screen, which the tests click). Screenshots of these
sessions illustrate docs/editor.md.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from xwindow import WindowProcess, need
from toon25d.core import parse_model, read_model

pytestmark = pytest.mark.needs_window

REPO = Path(__file__).resolve().parent.parent
SIZE = 640
DOCS = REPO / "docs" / "editor"


class Editor(WindowProcess):
    """`toon25d edit` in a subprocess, its window id and its trace."""

    what = "editor"

    def __init__(self, display, model, tmp_path, *args):
        need("xdotool")
        self.shots = tmp_path / "shots"
        self.shots.mkdir(exist_ok=True)
        trace = tmp_path / "trace.jsonl"
        super().__init__(display, [sys.executable, "-m", "toon25d", "edit", str(model), "--trace", str(trace),
                                   "--screenshot-dir", str(self.shots), "--size", f"{SIZE}x{SIZE}", "--max-fps", "30",
                                   *args], trace, tmp_path / "editor.log", "toon25d edit",
                         lambda s: s.get("frames", 0) >= 1)

    def state(self):
        return self.states()[-1]

    def type(self, text):
        self.xdo("type", "--window", self.window, "--delay", "30", text)

    def click(self, px, py):
        """Click at a trace pixel (y up)."""
        x, y = int(round(px)), int(round(SIZE - py))
        self.xdo("mousemove", "--window", self.window, str(x), str(y), "click", "1")

    def drag(self, p0, p1, steps=8):
        """Drag between trace pixels (y up)."""
        x0, y0 = int(round(p0[0])), int(round(SIZE - p0[1]))
        x1, y1 = int(round(p1[0])), int(round(SIZE - p1[1]))
        self.xdo("mousemove", "--window", self.window, str(x0), str(y0), "mousedown", "1")
        for k in range(1, steps + 1):
            self.xdo("mousemove", "--window", self.window, str(x0 + (x1 - x0) * k // steps),
                     str(y0 + (y1 - y0) * k // steps))
            time.sleep(0.03)
        self.xdo("mouseup", "1")

    def screenshot(self, name=None):
        n = self.state()["screenshots"]
        self.key("F12")
        try:
            self.wait_for(lambda s: s["screenshots"] > n, "a screenshot", timeout=20)
        except AssertionError:
            if self.proc.poll() is not None:
                raise
            # Seen once in CI: the session's first key reached the window before it took input (one
            # frame drawn, no screenshot in 90 s). A person presses again; so does the test, once.
            self.key("F12")
            self.wait_for(lambda s: s["screenshots"] > n, "a screenshot")
        time.sleep(0.3)
        shot = self.shots / f"toon25d-edit-{n + 1:03d}.png"
        if name is not None and os.environ.get("TOON25D_DOC_SHOTS"):
            DOCS.mkdir(parents=True, exist_ok=True)
            from PIL import Image
            Image.open(shot).convert("RGB").save(DOCS / name, optimize=True)
        return shot


def entries(doc):
    return {(v["name"], part): entry for v in doc["views"] for part, entry in v["parts"].items()}


def test_an_editing_session_adds_a_key_view_fixes_a_part_and_saves(display, tmp_path):
    src = REPO / "samples" / "mouse.toon.json"
    model = tmp_path / "mouse.toon.json"
    model.write_bytes(src.read_bytes())
    original = json.loads(src.read_text())
    ed = Editor(display, model, tmp_path)
    try:
        s = ed.wait_for(lambda s: s["key_view"] == "front", "the front view")
        ed.screenshot("editor-front.png")
        # Turn to yaw 45 by dragging empty space (0.5 degrees a pixel).
        ed.drag((40, 40), (130, 40))
        s = ed.wait_for(lambda s: abs(s["yaw"] - 45.0) < 1e-6, "yaw 45")
        assert s["key_view"] is None
        # Editing here needs a key view: ctrl+K adds one, named in a prompt.
        ed.key("ctrl+k")
        ed.wait_for(lambda s: s["prompt"] is not None, "the name prompt")
        for _ in range(8):
            ed.key("BackSpace")
        ed.type("three_quarter")
        ed.key("Return")
        s = ed.wait_for(lambda s: s["key_view"] == "three_quarter", "the new key view")
        assert "three_quarter" in s["key_views"]
        # Select an ear by clicking it (the first whose middle is not covered), drag one of its vertices.
        part = next(name for name in ("ear_r", "ear_l", "head") if s["parts"][name]["picks"])
        ed.click(*s["parts"][part]["pixel"])
        s = ed.wait_for(lambda s: s["selected"] == part and "selected_vertices" in s, f"{part} selected")
        verts = np.array(s["selected_vertices"])
        v0 = verts[0].tolist()
        out = (verts[0] - verts.mean(axis=0)) / np.linalg.norm(verts[0] - verts.mean(axis=0))
        goal = (v0[0] + 20 * out[0], v0[1] + 20 * out[1])  # outward: the outline grows, nothing flips
        ed.drag(v0, goal)
        s = ed.wait_for(lambda s: f"dragged vertex 0 of {part}" in s["message"], "the drag")
        dragged = s["selected_vertices"][0]
        assert np.hypot(dragged[0] - goal[0], dragged[1] - goal[1]) < 3  # follows the mouse, to a pixel or two
        ed.screenshot("editor-drag.png")
        ed.key("ctrl+z")
        s = ed.wait_for(lambda s: s["message"].startswith("undo"), "undo")
        assert np.allclose(s["selected_vertices"][0], v0, atol=0.01)
        ed.key("ctrl+y")
        s = ed.wait_for(lambda s: s["message"].startswith("redo"), "redo")
        assert np.allclose(s["selected_vertices"][0], dragged, atol=0.01)
        # A color typed in the prompt.
        ed.key("c")
        ed.wait_for(lambda s: s["prompt"] is not None, "the color prompt")
        for _ in range(10):
            ed.key("BackSpace")
        ed.type("#ff3366")
        ed.key("Return")
        ed.wait_for(lambda s: f"color of {part}" in s["message"], "the color")
        ed.key("o")
        ed.wait_for(lambda s: s["onion"] == "base", "onion skin")
        ed.screenshot("editor-onion.png")
        ed.key("ctrl+s")
        s = ed.wait_for(lambda s: s["message"].startswith("saved"), "the save")
        assert s["unsaved"] == 0 and s["error"] == ""
    finally:
        ed.close()
    saved = json.loads(model.read_text())
    parse_model(saved)  # it validates
    before, after = entries(original), entries(saved)
    assert set(after) - set(before) == {("three_quarter", p["name"]) for p in original["parts"]}
    # Everything that was there is exactly as it was; only the new view is new.
    assert {k: v for k, v in after.items() if k in before} == before
    assert saved["parts"] == original["parts"]
    assert after[("three_quarter", part)]["color"] == "#ff3366"
    assert all("color" in after[("three_quarter", p["name"])] for p in original["parts"])
    m = read_model(model)
    view = {v.name: v for v in m.key_views}["three_quarter"]
    assert view.yaw == pytest.approx(45.0)
    assert not (tmp_path / "mouse.autosave.toon.json").exists()


def test_an_invalid_edit_is_not_saved(display, tmp_path):
    src = REPO / "samples" / "chick.toon.json"
    model = tmp_path / "chick.toon.json"
    model.write_bytes(src.read_bytes())
    ed = Editor(display, model, tmp_path, "--view=90,0,0")
    try:
        s = ed.wait_for(lambda s: s["key_view"] == "right", "the right view")
        part = next(name for name, p in s["parts"].items() if p["picks"])
        ed.click(*s["parts"][part]["pixel"])
        s = ed.wait_for(lambda s: s["selected"] == part and "selected_vertices" in s, f"{part} selected")
        # Pull the vertex farthest from the middle right through it to the other side: triangles flip.
        verts = np.array(s["selected_vertices"])
        mid = verts.mean(axis=0)
        k = int(np.argmax(np.linalg.norm(verts - mid, axis=1)))
        ed.drag(verts[k], mid - 1.5 * (verts[k] - mid))
        s = ed.wait_for(lambda s: "dragged vertex" in s["message"], "the drag")
        assert "flipped" in s["message"]
        ed.key("ctrl+s")
        s = ed.wait_for(lambda s: s["error"].startswith("not saved"), "the refusal")
        assert f"views[right].parts.{part}" in s["error"]
        ed.screenshot("editor-refused.png")
    finally:
        ed.close()
    assert model.read_bytes() == src.read_bytes()
    # The unsaved work is in the autosave copy (written a few seconds after the edit) or still on screen.


def test_renaming_keeps_every_typed_letter_and_frames_closes_cleanly(display, tmp_path):
    model = tmp_path / "chick.toon.json"
    model.write_bytes((REPO / "samples" / "chick.toon.json").read_bytes())
    ed = Editor(display, model, tmp_path, "--view=90,0,0")
    try:
        ed.wait_for(lambda s: s["key_view"] == "right", "the right view")
        ed.key("F2")
        ed.wait_for(lambda s: s["prompt"] is not None and s["prompt"]["text"] == "right", "the rename prompt")
        for _ in range(5):
            ed.key("BackSpace")
        ed.type("profile")
        s = ed.wait_for(lambda s: s["prompt"] is not None and s["prompt"]["text"] == "profile", "the typed name")
        ed.key("Return")
        s = ed.wait_for(lambda s: s["key_view"] == "profile", "the renamed key view")
        assert s["key_views"] == ["front", "profile"]
    finally:
        ed.close()
    # --frames N draws N frames and exits 0 (no error from closing inside the draw).
    env = dict(os.environ, DISPLAY=display)
    done = subprocess.run([sys.executable, "-m", "toon25d", "edit", str(model), "--frames", "5", "--size", "320x320"],
                          env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "Traceback" not in done.stderr
