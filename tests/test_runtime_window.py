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

from test_runtime_exports import sample_glb
from toon25d.runtime import load_character
from toon25d.runtime.view_controls import DRAG_DEGREES_PER_PIXEL

TIMEOUT = 90  # seconds for the window to come up on a loaded 2-core machine


def need(tool):
    path = shutil.which(tool)
    assert path, f"{tool} is not installed: run tools/setup.sh --test (it installs Xvfb and xdotool)"
    return path


@pytest.fixture(scope="module")
def display():
    xvfb = need("Xvfb")
    need("xdotool")
    for n in range(90, 140):
        if not os.path.exists(f"/tmp/.X{n}-lock") and not os.path.exists(f"/tmp/.X11-unix/X{n}"):
            break
    proc = subprocess.Popen([xvfb, f":{n}", "-screen", "0", "1024x768x24", "-nolisten", "tcp"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    deadline = time.time() + 30
    while not os.path.exists(f"/tmp/.X11-unix/X{n}"):
        assert proc.poll() is None, f"Xvfb :{n} exited: {proc.stderr.read().decode()[-500:]}"
        assert time.time() < deadline, "Xvfb did not start in 30 s"
        time.sleep(0.1)
    yield f":{n}"
    proc.terminate()
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        proc.kill()


class Viewer:
    """`toon25d view` in a subprocess, its window id, and its trace."""

    def __init__(self, display, glb, tmp_path, *args):
        self.env = dict(os.environ, DISPLAY=display)
        self.trace = tmp_path / "trace.jsonl"
        self.shots = tmp_path / "shots"
        self.shots.mkdir()
        self.log = open(tmp_path / "viewer.log", "w")
        self.proc = subprocess.Popen([sys.executable, "-m", "toon25d", "view", str(glb), "--trace", str(self.trace),
                                      "--screenshot-dir", str(self.shots), "--size", "480x480", "--max-fps", "30",
                                      *args], env=self.env, stdout=self.log, stderr=subprocess.STDOUT)
        self.wait_for(lambda s: s.get("frame", 0) >= 1, "the first frame")
        found = self.xdo("search", "--sync", "--onlyvisible", "--name", "toon25d view").split()
        assert found, "no viewer window"
        self.window = found[-1]

    def xdo(self, *args):
        done = subprocess.run(["xdotool", *args], env=self.env, capture_output=True, text=True, timeout=30)
        return done.stdout

    def states(self):
        if not self.trace.exists():
            return []
        return [json.loads(line) for line in self.trace.read_text().splitlines() if line.strip()]

    def wait_for(self, pred, what, timeout=TIMEOUT):
        deadline = time.time() + timeout
        while time.time() < deadline:
            states = self.states()
            if states and pred(states[-1]):
                return states[-1]
            if self.proc.poll() is not None:
                break
            time.sleep(0.1)
        self.log.flush()
        log = open(self.log.name).read()[-2000:]
        last = self.states()[-1:] or None
        raise AssertionError(f"viewer: no {what} (exit {self.proc.poll()}); last state {last}; log:\n{log}")

    def key(self, name):
        self.xdo("key", "--window", self.window, name)

    def drag(self, x0, y0, x1, y1, button=1, steps=6):
        self.xdo("mousemove", "--window", self.window, str(x0), str(y0), "mousedown", str(button))
        for k in range(1, steps + 1):
            self.xdo("mousemove", "--window", self.window, str(x0 + (x1 - x0) * k // steps),
                     str(y0 + (y1 - y0) * k // steps))
        self.xdo("mouseup", str(button))

    def close(self):
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait(10)
        self.log.close()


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
            v.wait_for(lambda s: (yaw is None or close(s["yaw"], yaw)) and abs(s["pitch"] - pitch) < 1e-6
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
