"""A real viewer window under Xvfb: it opens, draws, turns when dragged, jumps on the view keys.

Xvfb and xdotool come from ``tools/setup.sh --test``; if they are missing the tests fail with
that message (they are not skipped). The viewer runs as ``python -m toon25d view`` in its own
process; xdotool sends real X events (mouse drags, key presses) to its window, which pyglet's
event loop receives like a user's; the viewer's ``--trace`` file reports its view state.
"""
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

from sample_files import sample_glb
from xwindow import TIMEOUT, WindowProcess
from toon25d.runtime import load_character
from toon25d.runtime.view_controls import DRAG_DEGREES_PER_PIXEL

pytestmark = pytest.mark.needs_window


class Viewer(WindowProcess):
    """`toon25d view` in a subprocess, its window id, and its trace."""

    what = "viewer"

    def __init__(self, display, glb, tmp_path, *args):
        self.shots = tmp_path / "shots"
        self.shots.mkdir()
        trace = tmp_path / "trace.jsonl"
        super().__init__(display, [sys.executable, "-m", "toon25d", "view", str(glb), "--trace", str(trace),
                                   "--screenshot-dir", str(self.shots), "--size", "480x480", "--max-fps", "30", *args],
                         trace, tmp_path / "viewer.log", "toon25d view", lambda s: s.get("frame", 0) >= 1)

    def drag(self, x0, y0, x1, y1, button=1, steps=6):
        self.xdo("mousemove", "--window", self.window, str(x0), str(y0), "mousedown", str(button))
        for k in range(1, steps + 1):
            self.xdo("mousemove", "--window", self.window, str(x0 + (x1 - x0) * k // steps),
                     str(y0 + (y1 - y0) * k // steps))
        self.xdo("mouseup", str(button))


def close(a, b, tol=1e-6):
    return abs((a - b + 180) % 360 - 180) <= tol


def test_window_draws_turns_and_jumps(display, tmp_path):
    glb = sample_glb("robot")
    ch = load_character(glb)
    v = Viewer(display, glb, tmp_path, "--view=30,0,0")
    try:
        s = v.wait_for(lambda s: s["frame"] >= 1, "frame")
        assert s["size"] == [480, 480] and (s["yaw"], s["pitch"]) == (30, 0)
        v.wait_for(lambda s: s["frame"] >= 20 and s["fps"] > 0, "20 frames")  # it keeps drawing

        # Drag 80 px right and 40 px up, away from the buttons and the view panel.
        v.drag(100, 240, 180, 200)
        k = DRAG_DEGREES_PER_PIXEL
        s = v.wait_for(lambda s: close(s["yaw"], 30 + 80 * k, 0.6) and abs(s["pitch"] + 40 * k) < 0.6, "turn")
        # Shift-drag rolls (and right-drag too).
        v.xdo("keydown", "shift")
        v.drag(100, 240, 140, 240)
        v.xdo("keyup", "shift")
        s = v.wait_for(lambda s: abs(s["roll"] + 40 * k) < 0.6, "roll")

        # The six named views.
        for key, (yaw, pitch) in (("2", (90, 0)), ("3", (-90, 0)), ("4", (180, 0)), ("1", (0, 0)), ("5", (None, 90)),
                                  ("6", (None, -90))):
            v.key(key)
            # wait_for calls the predicate at once, in this iteration: binding yaw and pitch is the same.
            v.wait_for(lambda s, yaw=yaw, pitch=pitch: (yaw is None or close(s["yaw"], yaw)) and abs(s["pitch"] - pitch) < 1e-6
                       and s["roll"] == 0, f"named view {key}")
        # The key views, in order.
        names = [kv.name for kv in ch.key_views if kv.pose == 0]
        v.key("1")
        v.key("k")
        s = v.wait_for(lambda s: s["key"] == names[0], "first key view")
        v.key("k")
        s = v.wait_for(lambda s: s["key"] == names[1], "second key view")
        kv = ch.key_views[[k.name for k in ch.key_views].index(names[1])]
        assert close(s["yaw"], kv.yaw) and abs(s["pitch"] - kv.pitch) < 1e-6 and s["nearest"] == names[1]

        # Toggles: limited, turntable, play.
        v.key("l")
        v.wait_for(lambda s: s["mode"] == "limited", "limited mode")
        v.key("t")
        s0 = v.wait_for(lambda s: s["turntable"], "turntable on")
        v.wait_for(lambda s: not close(s["yaw"], s0["yaw"], 5), "the turntable turning")
        v.key("t")
        v.key("space")
        v.wait_for(lambda s: s["playing"] and s["time"] > 0.05, "poses playing")
        v.key("r")
        v.wait_for(lambda s: (s["yaw"], s["pitch"], s["mode"], s["playing"]) == (30, 0, "smooth", False), "reset")

        # A screenshot of what is drawn: the character over the background.
        v.key("s")
        s = v.wait_for(lambda s: "screenshot" in s, "screenshot")
        img = np.asarray(Image.open(s["screenshot"]).convert("RGB")).astype(int)
        assert img.shape == (480, 480, 3)
        bg = img[2, 2]
        assert (np.abs(img - bg).max(axis=-1) > 30).mean() > 0.05  # the robot covers a good part of it

        v.key("Escape")
        assert v.proc.wait(TIMEOUT) == 0
    finally:
        v.close()


def test_view_panel_clicks_jump_to_key_views(display, tmp_path):
    """The paper's view panel: a click on a key view's dot jumps there; a click elsewhere sets the view."""
    glb = sample_glb("chick")
    ch = load_character(glb)
    v = Viewer(display, glb, tmp_path)
    try:
        # Panel: 240 x 120 px, 10 px from the right edge, 60 px from the bottom; yaw across, pitch up.
        def at(yaw, pitch):
            return int(480 - 10 - 240 + (yaw + 180) / 360 * 240), int(480 - (60 + (pitch + 90) / 180 * 120))
        right = next(kv for kv in ch.key_views if kv.name == "right")
        x, y = at(right.yaw, right.pitch)
        v.xdo("mousemove", "--window", v.window, str(x), str(y), "click", "1")
        v.wait_for(lambda s: s["key"] == "right" and close(s["yaw"], 90), "the right key view")
        x, y = at(-120.0, 45.0)
        v.xdo("mousemove", "--window", v.window, str(x), str(y), "click", "1")
        v.wait_for(lambda s: close(s["yaw"], -120, 2.0) and abs(s["pitch"] - 45) < 2.0, "a view from the panel")
        v.key("Escape")
        assert v.proc.wait(TIMEOUT) == 0
    finally:
        v.close()


def test_view_of_a_source_model_and_no_display(tmp_path):
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples", "chick.toon.json")
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    done = subprocess.run([sys.executable, "-m", "toon25d", "view", src, "--frames", "2"], env=env,
                          capture_output=True, text=True, timeout=TIMEOUT)
    assert done.returncode == 1, done.stderr
    assert "Traceback" not in done.stderr and "cannot open a window" in done.stderr


def test_view_of_a_source_model_opens(display, tmp_path):
    """FILE may be a *.toon.json: the CLI exports it to a temporary .glb first."""
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples", "chick.toon.json")
    trace = tmp_path / "t.jsonl"
    done = subprocess.run([sys.executable, "-m", "toon25d", "view", src, "--frames", "3", "--trace", str(trace)],
                          env=dict(os.environ, DISPLAY=display), capture_output=True, text=True, timeout=TIMEOUT * 2)
    assert done.returncode == 0, done.stderr
    assert json.loads(trace.read_text().splitlines()[0])["frame"] == 1


# ---- live reload: toon25d view FILE --watch --------------------------------------------------------

SAMPLES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "samples")
GREEN = (0, 192, 0)


def chick_doc(**colors):
    """The chick sample as a JSON document, with some parts' colors changed."""
    with open(os.path.join(SAMPLES, "chick.toon.json"), encoding="utf-8") as f:
        doc = json.load(f)
    for part in doc["parts"]:
        part["color"] = colors.get(part["name"], part["color"])
    return doc


_saves = [0]


def save(path, text):
    """Write a file as an editor would, with a modification time no earlier save had."""
    path.write_text(text if isinstance(text, str) else json.dumps(text))
    _saves[0] += 1
    t = time.time_ns() + _saves[0] * 10_000_000
    os.utime(path, ns=(t, t))


def wait_line(v, pred, what, since=0, timeout=TIMEOUT):
    """The first trace line after line `since` that satisfies pred (not only the last one)."""
    deadline = time.time() + timeout
    while time.time() < deadline:
        for s in v.states()[since:]:
            if pred(s):
                return s
        if v.proc.poll() is not None:
            break
        time.sleep(0.1)
    v.log.flush()
    raise AssertionError(f"viewer: no {what} (exit {v.proc.poll()}); last state {v.states()[-1:]}; log:\n"
                         f"{open(v.log.name).read()[-2000:]}")


def screenshot_green(v):
    """Press S; the fraction of the saved screenshot's pixels that are GREEN."""
    n = len(v.states())
    v.key("s")
    s = wait_line(v, lambda s: "screenshot" in s, "screenshot", since=n)
    img = np.asarray(Image.open(s["screenshot"]).convert("RGB")).astype(int)
    return float((np.abs(img - GREEN).max(axis=-1) < 40).mean())


def test_watch_reloads_a_source_model_on_save(display, tmp_path):
    """--watch: a good save reloads (the view kept), a bad one keeps the last good model and shows the error."""
    src = tmp_path / "chick.toon.json"
    save(src, chick_doc())
    v = Viewer(display, src, tmp_path, "--watch")
    try:
        s = v.wait_for(lambda s: s["frame"] >= 1, "frame")
        assert (s["model"], s["parts"], s["reloads"], s["error"]) == ("chick", 9, 0, None)
        assert screenshot_green(v) < 0.001
        v.key("2")
        v.key("l")
        v.wait_for(lambda s: close(s["yaw"], 90) and s["mode"] == "limited", "the right view, limited")

        # (1) A changed color: reloaded, the view and mode kept, the new color on screen.
        save(src, chick_doc(body="#00c000"))
        s = v.wait_for(lambda s: s["reloads"] == 1, "a reload")
        assert s["error"] is None and s["parts"] == 9
        assert close(s["yaw"], 90) and s["pitch"] == 0 and s["roll"] == 0 and s["mode"] == "limited"
        assert screenshot_green(v) > 0.05

        # (2) Invalid JSON, then an invalid model: the error is shown, the last good model stays.
        save(src, '{"format": "toon25d/model", "parts": [')
        s = v.wait_for(lambda s: s["error"] is not None, "the JSON error")
        assert s["error"].startswith("chick.toon.json: ") and "invalid JSON" in s["error"] and s["reloads"] == 1
        frame = s["frame"]
        v.wait_for(lambda s: s["frame"] >= frame + 10, "frames after the error")  # it keeps drawing
        assert v.proc.poll() is None
        assert screenshot_green(v) > 0.05  # still the green chick
        save(src, chick_doc(body="#zz", beak="#yy"))
        s = v.wait_for(lambda s: s["error"] and "'#zz'" in s["error"], "the model error")
        assert "'#yy'" in s["error"] and s["reloads"] == 1 and s["model"] == "chick"
        v.key("shift+s")  # the window as shown, the error included (kept in tmp_path for a look)
        wait_line(v, lambda s: "screenshot" in s and s["error"], "a screenshot of the error")

        # (3) A good save again: the error is cleared, the original colors back, the view still kept.
        save(src, chick_doc())
        s = v.wait_for(lambda s: s["reloads"] == 2 and s["error"] is None, "the second reload")
        assert close(s["yaw"], 90) and s["mode"] == "limited"
        assert screenshot_green(v) < 0.001

        v.key("Escape")
        assert v.proc.wait(TIMEOUT) == 0
        log = open(v.log.name).read()
        assert log.count(f"reloaded {src} (9 parts)") == 2, log
        lines = log.splitlines()
        assert any(line.startswith(f"{src}: ") and "invalid JSON" in line for line in lines), log
        assert any(line.startswith(f"{src}: parts[") and "'#yy'" in line for line in lines), log
        assert "Traceback" not in log
    finally:
        v.close()


def test_watch_reloads_a_glb_replaced_by_rename(display, tmp_path):
    """--watch on a .glb: a new file renamed over it (as Inkscape and many editors save) is loaded."""
    glb = tmp_path / "model.glb"
    shutil.copy(sample_glb("chick"), glb)
    v = Viewer(display, glb, tmp_path, "--watch", "--view=30,10,0")
    try:
        v.wait_for(lambda s: s["model"] == "chick", "the chick")
        part = tmp_path / "model.glb.part"
        shutil.copy(sample_glb("robot"), part)
        os.replace(part, glb)
        s = v.wait_for(lambda s: s["reloads"] == 1, "a reload")
        assert (s["model"], s["parts"], s["error"]) == ("robot", load_character(sample_glb("robot")).part_count, None)
        assert close(s["yaw"], 30) and abs(s["pitch"] - 10) < 1e-6
        save(glb, "not a glb")
        s = v.wait_for(lambda s: s["error"] is not None, "the load error")
        assert s["error"].startswith("model.glb: ") and s["model"] == "robot"
        v.key("Escape")
        assert v.proc.wait(TIMEOUT) == 0
    finally:
        v.close()


def test_source_watcher_polls_debounces_and_reports(tmp_path):
    """The CLI's reload object without a window: stat polling, the 0.2 s debounce, errors as messages."""
    import io

    from toon25d.source_watcher import SourceWatcher
    from toon25d.open_character import open_character as load_file
    from toon25d.errors import InputError
    from toon25d.runtime import Character

    path = tmp_path / "chick.toon.json"
    save(path, chick_doc())
    now = [100.0]
    calls = []

    def load(p):
        calls.append(p)
        return load_file(p)

    def later(dt):
        now[0] += dt
        return w.poll()

    log = io.StringIO()
    w = SourceWatcher(str(path), load=load, clock=lambda: now[0], background=False, log=log)
    assert w.load_now().part_count == 9 and len(calls) == 1
    assert w.poll() is None and later(5.0) is None and len(calls) == 1  # nothing saved, nothing read

    # A save in two steps 0.1 s apart: only the finished file is read, once it held still for 0.2 s.
    good = json.dumps(chick_doc(body="#00c000"))
    save(path, good[:200])
    assert later(0.0) is None and later(0.1) is None
    save(path, good)
    assert later(0.1) is None and later(0.1) is None and len(calls) == 1
    character = later(0.15)
    assert isinstance(character, Character) and len(calls) == 2
    assert later(1.0) is None and len(calls) == 2
    assert log.getvalue().splitlines() == [f"reloaded {path} (9 parts)"]

    # Errors come back as messages (the file's name, then each problem), once per save.
    save(path, "{")
    assert later(0.0) is None
    message = later(0.3)
    assert message.startswith("chick.toon.json: ") and "invalid JSON" in message and "\n" not in message
    assert later(1.0) is None and len(calls) == 3
    save(path, chick_doc(body="#zz", beak="#yy"))
    later(0.0)
    message = later(0.3)
    lines = message.splitlines()  # every problem, each located (the wording is the validator's)
    assert len(lines) == 2 and all(line.startswith("chick.toon.json: parts[") for line in lines)
    assert "color" in lines[0] and "'#zz'" in lines[0] and "'#yy'" in lines[1]
    assert log.getvalue().splitlines()[-2:] == [f"{path}: {line.split(': ', 1)[1]}" for line in message.splitlines()]

    # A missing file (between an editor's delete and its rename) is an error only if it stays missing.
    path.unlink()
    assert later(0.0) is None and later(0.1) is None
    save(path, good)
    assert later(0.1) is None and isinstance(later(0.3), Character)
    path.unlink()
    later(0.0)
    assert later(0.3) == "chick.toon.json: no such file"

    # Saved again during a load: that result is dropped, the newer save is read.
    def load_and_save_again(p):
        if len(calls) == 0:
            save(path, good + " ")
        calls.append(p)
        return load_file(p)

    calls.clear()
    w.load = load_and_save_again
    save(path, good)
    later(0.0)
    assert later(0.3) is None and len(calls) == 1
    later(0.0)
    assert isinstance(later(0.3), Character) and len(calls) == 2

    # A bug in a loader does not escape (the window must stay up).
    def broken(p):
        raise KeyError("oops")

    w.load = broken
    save(path, good)
    later(0.0)
    assert later(0.3) == "chick.toon.json: unexpected KeyError while loading: 'oops'"

    # The first load raises: the viewer does not open on a bad file.
    with pytest.raises(InputError, match="invalid JSON"):
        save(path, "{")
        SourceWatcher(str(path)).load_now()


def test_source_watcher_loads_in_the_background(tmp_path):
    """With background=True (the window's case) poll never exports: a thread does, a later poll hands it over."""
    import io

    from toon25d.source_watcher import SourceWatcher
    from toon25d.runtime import Character

    path = tmp_path / "chick.toon.json"
    save(path, chick_doc())
    w = SourceWatcher(str(path), stable=0.05, log=io.StringIO())
    w.load_now()
    save(path, chick_doc(body="#00c000"))
    deadline, busy, result = time.time() + TIMEOUT, False, None
    while result is None and time.time() < deadline:
        result = w.poll()
        busy = busy or w._job is not None
        time.sleep(0.02)
    assert isinstance(result, Character) and busy and w._job is None
