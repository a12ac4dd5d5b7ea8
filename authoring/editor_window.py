"""editor_window: the ``toon25d edit`` window (pyglet), a thin shell over `EditorControls` and `EditCanvas`.

The window only turns events into `EditorControls` calls, draws its frame,
the HUD and the view panel, writes the trace (for tests), takes screenshots
and keeps the autosave copy fresh.
"""
import json
import os
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Optional

import numpy as np

from toon25d.core import matrix_to_euler
from toon25d.runtime.pyglet_window import create_window, run_app

from .edit_canvas import EditCanvas
from .edit_session import EditSession
from .editor_controls import HELP, SHORT_HELP, EditorControls

AUTOSAVE_SECONDS = 3.0
PANEL = (180, 92)  # the view panel: yaw across (-180..180), pitch up (-90..90)
PANEL_PAD = 8  # pixels between the panel's edge and yaw +-180 or pitch +-90: a dot there stays whole
LABEL_GAP = 4  # pixels kept between two key-view labels on the panel
# Under this many pixels wide the HUD and the help take their short forms (the full help's longest
# line is about 660 px at its font size; the HUD's third line about 560).
SMALL_WINDOW = 760
MARGIN = 10  # pixels between the overlay and the window's edges
HUD_COLOR = (30, 30, 40, 255)
HUD_BACKDROP = (246, 244, 240, 200)  # under the HUD's text: it stays legible over the character
ERROR_COLOR = (200, 30, 30, 255)


def open_editor(controls: EditorControls, size: Sequence[int] = (900, 800), title: str = "toon25d edit",
                trace: Optional[str] = None, screenshot_dir: str = ".", max_frames: Optional[int] = None,
                max_fps: float = 60.0, samples: int = 4,
                autosave: Optional[Callable[[EditSession], None]] = None) -> int:
    """Open the editor and run pyglet's event loop until the window closes.

    Parameters
    ----------
    controls : EditorControls
    size : (int, int)
    title : str
    trace : str, optional
        JSON-lines file of the editor's state (tests read it).
    screenshot_dir : str
    max_frames : int, optional
        Close after this many frames.
    max_fps : float
    samples : int
    autosave : callable, optional
        ``autosave(session)``: called a few seconds after edits (it writes a copy beside the file).

    Returns
    -------
    frames : int
    """
    window = EditorWindow(controls, size, title, trace, screenshot_dir, max_frames, samples, autosave)
    run_app(max_fps)
    return window.frames


class EditorWindow:
    def __init__(self, controls: EditorControls, size: Sequence[int], title: str, trace: Optional[str],
                 screenshot_dir: str, max_frames: Optional[int], samples: int,
                 autosave: Optional[Callable[[EditSession], None]]):
        import moderngl  # noqa: PLC0415  optional GL (toon25d[runtime]): the package imports without it
        import pyglet  # noqa: PLC0415  needs a display: the package imports without one

        self.pyglet = pyglet
        self.controls = controls
        self.window = window = create_window(size, title, samples)
        self.ctx = moderngl.create_context()
        self.canvas = EditCanvas(self.ctx)
        self.trace = open(trace, "a", encoding="utf-8") if trace else None
        self.screenshot_dir = screenshot_dir
        self.max_frames = max_frames
        self.autosave = autosave
        self.frames = 0
        self.fps = 0.0
        self._fps_clock = (time.perf_counter(), 0)
        self._mode = None
        self._skip_text = False
        self._quit_armed = False
        self._autosaved = 0
        self._last_edit_time = None
        self._last_trace = None
        self._overlay = None  # the overlay's boxes, for the trace
        self.screenshots = 0
        self.saves = 0
        self._build_overlay()
        w, h = window.get_framebuffer_size()
        controls.resize(w, h)
        g = self._guarded
        window.push_handlers(on_draw=g(self.on_draw), on_resize=self.on_resize, on_key_press=g(self.on_key_press),
                             on_text=g(self.on_text), on_mouse_press=g(self.on_mouse_press),
                             on_mouse_drag=g(self.on_mouse_drag), on_mouse_release=g(self.on_mouse_release),
                             on_close=self.on_close)
        pyglet.clock.schedule(g(self.tick))

    def _guarded(self, handler):
        """A handler that cannot take the window down: a bug is reported, the work autosaved at once."""
        def run(*args):
            try:
                return handler(*args)
            except Exception as e:  # noqa: BLE001  any bug in an edit must leave the artist's work safe
                traceback.print_exc()
                saved = ""
                if self.autosave is not None:
                    try:
                        self.autosave(self.controls.session)
                        self._autosaved = self.controls.session.revision
                        saved = " (your work is in the autosave copy)"
                    except Exception:  # noqa: BLE001  a failed autosave must not hide the error being reported
                        pass
                self.controls.error = f"internal error: {type(e).__name__}: {e}{saved}"
                return self.pyglet.event.EVENT_HANDLED
        return run

    # -- overlay ---------------------------------------------------------------------
    def _build_overlay(self):
        pyglet = self.pyglet
        self.batch = pyglet.graphics.Batch()
        bg, fg = pyglet.graphics.Group(0), pyglet.graphics.Group(1)
        self.groups = (bg, fg)
        # Multiline labels wrap at their width, which follows the window (`_update_overlay`).
        self.hud = pyglet.text.Label("", x=MARGIN, y=0, anchor_y="top", multiline=True, width=560, font_size=10,
                                     color=HUD_COLOR, batch=self.batch, group=fg)
        self.error = pyglet.text.Label("", x=MARGIN, y=0, anchor_y="top", multiline=True, width=700, font_size=10,
                                       color=ERROR_COLOR, batch=self.batch, group=fg)
        self.help = pyglet.text.Label(HELP, x=MARGIN, y=8, anchor_y="bottom", multiline=True, width=1000, font_size=8,
                                      color=(80, 80, 90, 255), batch=self.batch, group=fg)
        self.panel = pyglet.shapes.Rectangle(0, 0, *PANEL, color=(60, 64, 76, 200), batch=self.batch, group=bg)
        self.backdrop = pyglet.shapes.Rectangle(0, 0, 1, 1, color=HUD_BACKDROP, batch=self.batch, group=bg)
        self.cursor = pyglet.shapes.Circle(0, 0, 5, color=(235, 70, 60, 255), batch=self.batch, group=fg)
        self.dots, self.dot_labels, self._dot_names = [], [], None

    def _panel_origin(self):
        w, h = self.window.get_size()
        return w - PANEL[0] - MARGIN, h - PANEL[1] - MARGIN

    def _panel_xy(self, yaw, pitch):
        x0, y0 = self._panel_origin()
        return (x0 + PANEL_PAD + (yaw + 180.0) / 360.0 * (PANEL[0] - 2 * PANEL_PAD),
                y0 + PANEL_PAD + (pitch + 90.0) / 180.0 * (PANEL[1] - 2 * PANEL_PAD))

    def _update_overlay(self, status):
        c = self.controls
        w, h = self.window.get_size()
        pyglet = self.pyglet
        small = w < SMALL_WINDOW
        lines = hud_lines(status, c.session.name, self.fps, short=small, poses=len(c.session.poses))
        self.hud.text = "\n".join(lines)
        # Beside the view panel, never under it; the labels wrap there.
        self.hud.width = max(120, w - PANEL[0] - 3 * MARGIN)
        self.hud.y = h - 8
        self.backdrop.position = (MARGIN - 4, h - 8 - self.hud.content_height - 2)
        self.backdrop.width, self.backdrop.height = self.hud.content_width + 8, self.hud.content_height + 4
        self.error.text = status["error"]
        self.error.width = max(120, w - 2 * MARGIN)
        self.error.y = h - 8 - max(self.hud.content_height, PANEL[1] + MARGIN - 8) - 6
        help_text = SHORT_HELP if small else HELP
        if self.help.text != help_text:
            self.help.text = help_text
        self.help.width = max(120, w - 2 * MARGIN)
        x0, y0 = self._panel_origin()
        self.panel.position = (x0, y0)
        self.cursor.position = self._panel_xy(status["yaw"], status["pitch"])
        names = tuple(status["key_views"])
        if names != self._dot_names:
            for shape in self.dots + self.dot_labels:
                shape.delete()
            self.dots = [pyglet.shapes.Circle(0, 0, 4, color=(255, 255, 255, 255), batch=self.batch,
                                              group=self.groups[1]) for _ in names]
            self.dot_labels = [pyglet.text.Label(name, x=0, y=0, font_size=7, anchor_x="center", anchor_y="bottom",
                                                 color=(230, 230, 235, 255), batch=self.batch, group=self.groups[1])
                               for name in names]
            self._dot_names = names
        dots = [self._panel_xy(*matrix_to_euler(v.rotation)[:2]) for v in c.session.poses[c.pose].views]
        boxes = panel_label_boxes(dots, [(label.content_width, label.content_height) for label in self.dot_labels],
                                  (x0, y0, PANEL[0], PANEL[1]))
        for dot, label, xy, (bx, by, bw, _bh) in zip(self.dots, self.dot_labels, dots, boxes):
            dot.position = xy
            label.position = (bx + bw / 2, by, 0)
        self._overlay = {"window": [w, h], "panel": [x0, y0, PANEL[0], PANEL[1]],
                         "hud": [MARGIN, h - 8 - self.hud.content_height, self.hud.content_width,
                                 self.hud.content_height],
                         "help": [MARGIN, 8, self.help.content_width, self.help.content_height],
                         "labels": {name: [round(float(v), 2) for v in box] for name, box in zip(names, boxes)}}

    # -- events ------------------------------------------------------------------------
    def on_resize(self, width: int, height: int) -> bool:
        w, h = self.window.get_framebuffer_size()
        self.controls.resize(w, h)
        self.ctx.viewport = (0, 0, w, h)
        return self.pyglet.event.EVENT_HANDLED

    def _scale(self):
        w, h = self.window.get_size()
        fw, fh = self.window.get_framebuffer_size()
        return fw / max(w, 1), fh / max(h, 1)

    def on_mouse_press(self, x: int, y: int, button: int, modifiers: int) -> None:
        key = self.pyglet.window.key
        mouse = self.pyglet.window.mouse
        x0, y0 = self._panel_origin()
        if x0 <= x < x0 + PANEL[0] and y0 <= y < y0 + PANEL[1]:
            self._panel_click(x, y)
            self._mode = None
            return
        sx, sy = self._scale()
        self._mode = self.controls.press(x * sx, y * sy, "left" if button == mouse.LEFT else "other",
                                         ctrl=bool(modifiers & key.MOD_CTRL), shift=bool(modifiers & key.MOD_SHIFT))
        if self._mode in ("camera", "roll") and button == mouse.RIGHT and modifiers & key.MOD_SHIFT:
            self._mode = "roll"

    def _panel_click(self, x, y):
        c = self.controls
        best, where = None, None
        for j, v in enumerate(c.session.poses[c.pose].views):
            yaw, pitch, _ = matrix_to_euler(v.rotation)
            px, py = self._panel_xy(yaw, pitch)
            d = np.hypot(px - x, py - y)
            if d < 10 and (best is None or d < best):
                best, where = d, j
        ids = c.camera.character.poses[c.pose].key_views
        if where is not None and where < len(ids):
            c.camera.jump_to_key(ids[where])

    def on_mouse_drag(self, x: int, y: int, dx: int, dy: int, buttons: int, modifiers: int) -> None:
        c = self.controls
        if self._mode == "camera":
            c.camera.drag(dx, dy)
        elif self._mode == "roll":
            c.camera.drag(dx, dy, roll=True)
        elif self._mode == "edit":
            sx, sy = self._scale()
            c.drag(x * sx, y * sy, dx * sx, dy * sy)

    def on_mouse_release(self, x: int, y: int, button: int, modifiers: int) -> None:
        sx, sy = self._scale()
        self.controls.release(x * sx, y * sy)
        self._mode = None

    def on_key_press(self, symbol: int, modifiers: int) -> bool:
        key = self.pyglet.window.key
        name = key.symbol_string(symbol).lower()
        c = self.controls
        had_prompt = c.prompt is not None
        ctrl = bool(modifiers & (key.MOD_CTRL | key.MOD_COMMAND))
        c.key(name, ctrl=ctrl, shift=bool(modifiers & key.MOD_SHIFT))
        if not had_prompt and c.prompt is not None and not ctrl and len(name) == 1:
            self._skip_text = True  # a letter key that opened the prompt also arrives as text
        if "save" in c.message and not c.error:
            self.saves += 1
        if name != "escape":
            self._quit_armed = False
        return self.pyglet.event.EVENT_HANDLED  # Esc must not close the window behind pyglet's back

    def on_text(self, text: str) -> None:
        if self._skip_text:
            self._skip_text = False
            return
        self.controls.text(text)

    def on_close(self) -> bool:
        # The window's close button: like Esc, unsaved edits first ask (their copy is autosaved on close).
        c = self.controls
        if c.session.changes and not self._quit_armed:
            self._quit_armed = True
            c.error = "unsaved edits: ctrl+S saves them, close again to quit (an autosave copy is kept)"
            return self.pyglet.event.EVENT_HANDLED
        self._close_soon()
        return self.pyglet.event.EVENT_HANDLED

    def _close_soon(self):
        # Not from inside an event handler or on_draw: pyglet is iterating over its windows.
        self.pyglet.clock.schedule_once(lambda dt: self._close(), 0.0)

    def _close(self):
        if self.window is None:
            return
        if self.autosave is not None and self.controls.session.changes and \
                self.controls.session.revision != self._autosaved:
            # Quitting with unsaved edits: the copy beside the file is written now, not in a few seconds.
            try:
                self.autosave(self.controls.session)
            except OSError:
                pass
        if self.trace:
            self._write_trace(force=True)
            self.trace.close()
            self.trace = None
        window, self.window = self.window, None
        window.close()
        self.pyglet.app.exit()

    # -- the loop -----------------------------------------------------------------------
    def tick(self, dt: float) -> None:
        c = self.controls
        c.camera.tick(dt)
        for ev in c.events:
            if ev == "screenshot":
                self._screenshot_next = True
            elif ev == "quit":
                if c.session.changes and not self._quit_armed:
                    self._quit_armed = True
                    c.error = "unsaved edits: ctrl+S saves them, Esc again quits (an autosave copy is kept)"
                else:
                    self._close_soon()
                    return
        c.events.clear()
        if self.autosave is not None and c.session.changes and c.session.revision != self._autosaved:
            now = time.perf_counter()
            if self._last_edit_time is None:
                self._last_edit_time = now
            elif now - self._last_edit_time > AUTOSAVE_SECONDS:
                try:
                    self.autosave(c.session)
                    self._autosaved = c.session.revision
                except OSError as e:
                    c.error = f"autosave failed: {e}"
                self._last_edit_time = None

    def on_draw(self) -> None:
        w, h = self.window.get_framebuffer_size()
        self.ctx.viewport = (0, 0, w, h)
        self.canvas.draw(self.controls, (w, h))
        status = self.controls.status()
        self._update_overlay(status)
        if self.controls.camera.state.hud:
            self.batch.draw()
        elif status["error"] or status["prompt"] is not None:
            self.hud.draw()
            self.error.draw()
        self.frames += 1
        t0, n0 = self._fps_clock
        now = time.perf_counter()
        if now - t0 > 0.5:
            self.fps = (self.frames - n0) / (now - t0)
            self._fps_clock = (now, self.frames)
        if getattr(self, "_screenshot_next", False):
            self._screenshot_next = False
            self._screenshot()
        self._status = status
        self._write_trace()
        if self.max_frames is not None and self.frames >= self.max_frames:
            self._close_soon()

    def _screenshot(self):
        self.screenshots += 1
        path = os.path.join(self.screenshot_dir, f"toon25d-edit-{self.screenshots:03d}.png")
        self.pyglet.image.get_buffer_manager().get_color_buffer().save(path)
        self.controls.message = f"screenshot {path}"

    def _write_trace(self, force=False):
        if not self.trace:
            return
        status = dict(getattr(self, "_status", None) or self.controls.status())
        status.pop("calc_ms", None)
        text = json.dumps(status, sort_keys=True)
        if force or text != self._last_trace:
            status["frames"] = self.frames
            status["screenshots"] = self.screenshots
            # Where the overlay's pieces are (window pixels, x y width height from the lower left): tests
            # check that none is cut at the window's edges or covers another.
            status["overlay"] = self._overlay
            status["calc_ms"] = self.controls.calc_ms
            self.trace.write(json.dumps(status) + "\n")
            self.trace.flush()
            self._last_trace = text


def hud_lines(status: dict, name: str, fps: float, short: bool = False, poses: int = 1) -> list[str]:
    """The HUD's lines for a status (`EditorControls.status`).

    Parameters
    ----------
    status : dict
    name : str
        The model's.
    fps : float
    short : bool
        The small window's form (`SMALL_WINDOW`): no pose line for a model of one pose, only the
        weights above 0, shorter words.
    poses : int

    Returns
    -------
    lines : list of str
    """
    s = status
    calc = (f"{'auto' if s['auto_calc'] else 'F5'}{'' if s['exact'] else ' (needed)'}"
            + (f" {s['calc_ms']:.0f} ms" if s['calc_ms'] is not None else ""))
    angles = f"yaw {s['yaw']:.1f}  pitch {s['pitch']:.1f}  roll {s['roll']:.1f}"
    key_view = s["key_view"] or "(none: ctrl+K adds one here)"
    if short:
        pose = f"   pose {s['pose']}" if poses > 1 else ""
        # Weights print to 2 decimals: those that round to 0 say nothing.
        weights = "  ".join(f"{k} {v:.2f}" for k, v in s["weights"].items() if round(v, 2) != 0)
        lines = [f"{name}{pose}   {angles}   {fps:.0f} FPS",
                 f"key view: {key_view}   weights: {weights}",
                 f"tool: {s['tool']}   selected: {s['selected'] or '-'}   onion: {s['onion']}",
                 f"Calc: {calc}   unsaved edits: {s['unsaved']}"]
    else:
        weights = "  ".join(f"{k} {v:.2f}" for k, v in s["weights"].items())
        lines = [f"{name}   pose {s['pose']}   {angles}   {fps:.0f} FPS",
                 f"key view: {key_view}   weights: {weights}",
                 f"tool: {s['tool']}   selected: {s['selected'] or '-'}   onion: {s['onion']}   Calc: {calc}"
                 f"   unsaved edits: {s['unsaved']}"]
    if s["message"]:
        lines.append(s["message"])
    prompt = s["prompt"]
    if prompt is not None:
        if prompt.get("selected"):
            lines.append(f"{prompt['label']}: [{prompt['text']}]   (typing replaces it, Right keeps it; "
                         "Enter: ok, Esc: cancel)")
        else:
            lines.append(f"{prompt['label']}: {prompt['text']}_   (Enter: ok, Esc: cancel)")
    return lines


def panel_label_boxes(dots: Sequence[Sequence[float]], sizes: Sequence[Sequence[float]],
                      panel: Sequence[float]) -> list[tuple[float, float, float, float]]:
    """Where the view panel's key-view labels go: each over its dot, inside the panel, none on another.

    A label sits centred just above its dot, moved sideways to stay inside the panel; one that
    would overlap a label already placed (left to right) goes below its dot instead, then a row
    higher or lower, until it is clear (or the rows are used up: the last one tried).

    Parameters
    ----------
    dots : list of (x, y)
        The dots' centres (pixels).
    sizes : list of (width, height)
        The labels' text sizes (pixels).
    panel : (x, y, width, height)

    Returns
    -------
    boxes : list of (x, y, width, height)
        Each label's box (its lower-left corner and size), in the order of `dots`.
    """
    px, py, pw, ph = panel
    boxes = [None] * len(dots)
    placed = []
    for k in sorted(range(len(dots)), key=lambda k: (dots[k][0], dots[k][1])):
        (x, y), (w, h) = dots[k], sizes[k]
        left = min(max(x - w / 2, px + 2), px + pw - w - 2)
        rows = [y + 5, y - 5 - h, y + 5 + h, y - 5 - 2 * h, y + 5 + 2 * h]
        box = None
        for row in rows:
            bottom = min(max(row, py + 1), py + ph - h - 1)
            box = (left, bottom, w, h)
            if not any(_overlap(box, other) for other in placed):
                break
        placed.append(box)
        boxes[k] = box
    return boxes


def _overlap(a, b):
    """Whether two label boxes overlap, `LABEL_GAP` apart counting as overlapping."""
    return (a[0] < b[0] + b[2] + LABEL_GAP and b[0] < a[0] + a[2] + LABEL_GAP
            and a[1] < b[1] + b[3] and b[1] < a[1] + a[3])
