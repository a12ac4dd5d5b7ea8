"""viewer_window: the interactive viewer (pyglet window, moderngl drawing), after the paper's view panel.

The window only translates events into `ViewControls` calls and draws: the
character through the shared `Renderer` (as offscreen), then a HUD (yaw, pitch,
roll, time, mode, nearest key view, view weights, FPS), a row of buttons for
the six named views and the toggles, and a view panel: yaw across, pitch up,
the key views as white dots (click one to jump to it; drag in the panel to set
the view directly), the current view as a red dot.

``--trace FILE`` writes one JSON line per change of the view state (and every
second), which is how the tests watch a real window under Xvfb.

Live reload (``toon25d view FILE --watch``): the window takes a ``reload``
object and calls its ``poll()`` four times a second; it returns None (nothing
new), a new `Character` (shown in place of the old one, the view kept) or an
error message (shown in red under the HUD, the last good character kept on
screen). The window knows nothing about files or models: the command line
builds the object (`toon25d.source_watcher.SourceWatcher`, which loads in a
process of its own and stops a load that a newer save makes stale).
"""
from __future__ import annotations

import json
import math
import os
import time
from typing import Optional, Sequence

from PIL import Image

from .atomic_files import WriteError, save_png
from .character import Character
from .frame_update import Player
from .gl_context import RenderError
from .offscreen import Offscreen
from .pyglet_window import create_window, run_app
from .renderer import Renderer
from .view_camera import ViewCamera
from .view_controls import HELP, NAMED_ORDER, ViewControls

BACKGROUND = (0.965, 0.957, 0.937)
PANEL = (240, 120)  # view panel size, pixels
HUD_COLOR = (40, 40, 48, 255)
ERROR_COLOR = (200, 24, 24, 255)
RELOAD_INTERVAL = 0.25  # seconds between two reload.poll() calls
ERROR_LINES = 2  # lines of a reload error shown in the window (all of them go to the terminal)


class _Button:
    def __init__(self, x, y, w, h, text, action, batch, group_bg, group_fg):
        import pyglet  # noqa: PLC0415  pyglet needs a display: the package imports without one

        self.x, self.y, self.w, self.h, self.action = x, y, w, h, action
        self.rect = pyglet.shapes.Rectangle(x, y, w, h, color=(255, 255, 255, 210), batch=batch, group=group_bg)
        self.label = pyglet.text.Label(text, x=x + w // 2, y=y + h // 2, anchor_x="center", anchor_y="center",
                                       font_size=9, color=HUD_COLOR, batch=batch, group=group_fg)

    def hit(self, x, y):
        return self.x <= x < self.x + self.w and self.y <= y < self.y + self.h

    def set_active(self, on):
        self.rect.color = (255, 214, 120, 230) if on else (255, 255, 255, 210)

    def move(self, x, y):
        self.x, self.y = x, y
        self.rect.position = (x, y)
        self.label.position = (x + self.w // 2, y + self.h // 2, 0)


def open_window(character: Character, size: Sequence[int] = (800, 800), start: Sequence[float] = (0.0, 0.0, 0.0),
                mode: str = "smooth", time: float = 0.0, trace: Optional[str] = None, screenshot_dir: str = ".",
                max_frames: Optional[int] = None, max_fps: float = 60.0, samples: int = 4,
                reload: Optional[object] = None) -> int:
    """Open the viewer and run pyglet's event loop until the window closes.

    Parameters
    ----------
    character : Character
    size : (int, int)
    start : (yaw, pitch, roll)
    mode : {"smooth", "limited"}
    time : float
    trace : str, optional
        JSON-lines file of view states.
    screenshot_dir : str
        Where the screenshot key saves PNGs.
    max_frames : int, optional
        Close after this many frames.
    max_fps : float
        Redraw rate cap (0: as fast as possible).
    samples : int
        Multisampling of the window, where the display offers it.
    reload : object, optional
        Live reload: an object with ``poll() -> None | Character | str``, called
        every `RELOAD_INTERVAL` seconds from pyglet's clock (so it must not block:
        do slow work elsewhere and hand the result over on a later call). A
        `Character` replaces the one on screen, keeping the view, mode, time and
        toggles; a string is an error, shown in the window until the next
        character. An optional ``close()`` is called when the window closes.

    Returns
    -------
    frames : int
        Frames drawn.
    """
    window = ViewerWindow(character, size, start, mode, time, trace, screenshot_dir, max_frames, samples, reload)
    run_app(max_fps)
    return window.frames


class ViewerWindow:
    """A pyglet window showing one character (see `open_window`)."""

    def __init__(self, character: Character, size: Sequence[int], start: Sequence[float], mode: str, time0: float,
                 trace: Optional[str], screenshot_dir: str, max_frames: Optional[int], samples: int,
                 reload: Optional[object] = None) -> None:
        import moderngl  # noqa: PLC0415  optional GL (toon25d[runtime]): the package imports without it
        import pyglet  # noqa: PLC0415  pyglet needs a display: the package imports without one

        self.pyglet = pyglet
        self.moderngl = moderngl
        self.character = character
        self.controls = ViewControls(character, start, mode, time0)
        self.player = Player(character)
        window = create_window(size, f"toon25d view: {character.name}", samples, depth_size=24,
                               no_context="the display offers no OpenGL 3.3 core context (try render for headless images)")
        self.window = window
        self.samples = samples
        self.ctx = moderngl.create_context()
        self.renderer = Renderer(self.ctx, character)
        self.trace = open(trace, "a", encoding="utf-8") if trace else None
        self.screenshot_dir = screenshot_dir
        self.max_frames = max_frames
        self.frames = 0
        self.fps = 0.0
        self._fps_clock = (time.perf_counter(), 0)
        self._last_trace = None
        self._last_trace_time = 0.0
        self._drag_mode = None
        self._hud_text = None
        self.reload = reload
        self.reloads = 0
        self.error = None
        self._build_overlay()
        self._resize(*window.get_framebuffer_size())
        window.push_handlers(on_draw=self.on_draw, on_resize=self.on_resize, on_key_press=self.on_key_press,
                             on_mouse_press=self.on_mouse_press, on_mouse_drag=self.on_mouse_drag,
                             on_mouse_release=self.on_mouse_release, on_close=self.on_close)
        pyglet.clock.schedule(self.tick)
        if reload is not None:
            pyglet.clock.schedule_interval(self._poll_reload, RELOAD_INTERVAL)

    # ---- overlay ------------------------------------------------------------
    def _build_overlay(self):
        pyglet = self.pyglet
        self.batch = pyglet.graphics.Batch()
        bg, fg, top = pyglet.graphics.Group(0), pyglet.graphics.Group(1), pyglet.graphics.Group(2)
        self.groups = (bg, fg, top)
        self.hud = pyglet.text.Label("", x=10, y=0, anchor_y="top", multiline=True, width=520, font_size=10,
                                     color=HUD_COLOR, batch=self.batch, group=fg)
        self.help = pyglet.text.Label(HELP, x=10, y=8, anchor_y="bottom", multiline=True, width=900, font_size=8,
                                      color=(80, 80, 90, 255), batch=self.batch, group=fg)
        self.buttons = []
        for name in NAMED_ORDER:
            self.buttons.append(_Button(0, 0, 52, 22, name, f"view:{name}", self.batch, bg, fg))
        for text, action in (("limited", "mode"), ("play", "play"), ("turntable", "turntable"), ("reset", "reset"),
                             ("screenshot", "screenshot")):
            self.buttons.append(_Button(0, 0, 72, 22, text, action, self.batch, bg, fg))
        self.panel = pyglet.shapes.Rectangle(0, 0, *PANEL, color=(60, 64, 76, 200), batch=self.batch, group=bg)
        self.panel_axes = [pyglet.shapes.Line(0, 0, 1, 1, color=(110, 114, 126, 255), batch=self.batch, group=fg)
                           for _ in range(2)]
        self.key_dots, self.key_labels = [], []
        self._build_key_dots()
        self.cursor = pyglet.shapes.Circle(0, 0, 5, color=(235, 70, 60, 255), batch=self.batch, group=top)
        # A reload error: its own batch, drawn even with the HUD hidden.
        self.error_batch = pyglet.graphics.Batch()
        self.error_box = pyglet.shapes.Rectangle(0, 0, 1, 1, color=(255, 255, 255, 225), batch=self.error_batch,
                                                 group=bg)
        self.error_label = pyglet.text.Label("", x=10, y=0, anchor_y="top", multiline=True, width=400, font_size=10,
                                             color=ERROR_COLOR, batch=self.error_batch, group=fg)

    def _build_key_dots(self):
        """The view panel's dots and names, one per key view of the character (again after a reload)."""
        pyglet = self.pyglet
        for shape in self.key_dots + self.key_labels:
            shape.delete()
        fg = self.groups[1]
        self.key_dots = [pyglet.shapes.Circle(0, 0, 4, color=(255, 255, 255, 255), batch=self.batch, group=fg)
                         for _ in self.character.key_views]
        self.key_labels = [pyglet.text.Label(kv.name, x=0, y=0, font_size=7, color=(230, 230, 235, 255),
                                             batch=self.batch, group=fg) for kv in self.character.key_views]
        self._panel_pose = None  # the next HUD update shows the dots of the pose on screen

    def _resize(self, fw, fh):
        self.fb_size = (max(1, fw), max(1, fh))
        self.camera = ViewCamera(self.character, self.fb_size)
        w, h = self.window.width, self.window.height
        self.hud.y = h - 8
        x = w - 10
        for b in reversed(self.buttons[:6]):
            x -= b.w + 4
            b.move(x, h - 30)
        x = w - 10
        for b in reversed(self.buttons[6:]):
            x -= b.w + 4
            b.move(x, h - 56)
        self.panel_origin = (w - PANEL[0] - 10, 60)
        px, py = self.panel_origin
        self.panel.position = (px, py)
        self.panel_axes[0].position = (px, py + PANEL[1] / 2)
        self.panel_axes[0].x2, self.panel_axes[0].y2 = px + PANEL[0], py + PANEL[1] / 2
        self.panel_axes[1].position = (px + PANEL[0] / 2, py)
        self.panel_axes[1].x2, self.panel_axes[1].y2 = px + PANEL[0] / 2, py + PANEL[1]
        for dot, label, kv in zip(self.key_dots, self.key_labels, self.character.key_views):
            dx, dy = self._panel_xy(kv.yaw, kv.pitch)
            dot.position = (dx, dy)
            label.position = (dx + 6, dy + 2, 0)
        self.error_label.width = max(100, w - 24)

    def _panel_xy(self, yaw, pitch):
        px, py = self.panel_origin
        yaw = (yaw + 180.0) % 360.0 - 180.0
        return px + (yaw + 180.0) / 360.0 * PANEL[0], py + (pitch + 90.0) / 180.0 * PANEL[1]

    def _in_panel(self, x, y):
        px, py = self.panel_origin
        return px <= x < px + PANEL[0] and py <= y < py + PANEL[1]

    def _panel_view(self, x, y):
        px, py = self.panel_origin
        yaw = (x - px) / PANEL[0] * 360.0 - 180.0
        pitch = (y - py) / PANEL[1] * 180.0 - 90.0
        return max(-180.0, min(180.0, yaw)), max(-90.0, min(90.0, pitch))

    # ---- events -------------------------------------------------------------
    def on_resize(self, width: int, height: int) -> None:
        self._resize(*self.window.get_framebuffer_size())  # pyglet's own handler still sets the 2D projection

    def on_key_press(self, symbol: int, modifiers: int) -> Optional[bool]:
        key = self.pyglet.window.key
        name = key.symbol_string(symbol).lower()
        if self.controls.key(name, shift=bool(modifiers & key.MOD_SHIFT)):
            self._handle_events()
            return self.pyglet.event.EVENT_HANDLED
        return None

    def on_mouse_press(self, x: int, y: int, button: int, modifiers: int) -> None:
        mouse = self.pyglet.window.mouse
        self._drag_mode = None
        for b in self.buttons:
            if b.hit(x, y):
                self.controls.act(b.action)
                self._handle_events()
                return
        if self._in_panel(x, y):
            for j, dot in enumerate(self.key_dots):
                if math.hypot(dot.x - x, dot.y - y) <= 7:
                    self.controls.jump_to_key(j)
                    return
            self._drag_mode = "panel"
            s = self.controls.state
            self.controls.set_view(*self._panel_view(x, y), s.roll)
            return
        roll = button == mouse.RIGHT or bool(modifiers & self.pyglet.window.key.MOD_SHIFT)
        self._drag_mode = "roll" if roll else "turn"

    def on_mouse_drag(self, x: int, y: int, dx: int, dy: int, buttons: int, modifiers: int) -> None:
        if self._drag_mode == "panel":
            s = self.controls.state
            self.controls.set_view(*self._panel_view(x, y), s.roll)
        elif self._drag_mode is not None:
            roll = self._drag_mode == "roll" or bool(modifiers & self.pyglet.window.key.MOD_SHIFT)
            self.controls.drag(dx, dy, roll=roll)

    def on_mouse_release(self, x: int, y: int, button: int, modifiers: int) -> None:
        self._drag_mode = None

    def on_close(self) -> None:
        self.close()

    def _close_soon(self):
        # Not from inside an event handler or on_draw: pyglet is iterating over its windows.
        self.pyglet.clock.schedule_once(lambda dt: self.close(), 0.0)

    def close(self) -> None:
        if self.window is None:
            return
        if self.trace:
            self.trace.close()
            self.trace = None
        self.pyglet.clock.unschedule(self.tick)
        if self.reload is not None:
            self.pyglet.clock.unschedule(self._poll_reload)
            close = getattr(self.reload, "close", None)
            if close is not None:
                close()
        window, self.window = self.window, None
        window.close()

    def tick(self, dt: float) -> None:
        self.controls.tick(min(dt, 0.25))

    # ---- live reload --------------------------------------------------------
    def _poll_reload(self, dt):
        if self.window is None:
            return
        result = self.reload.poll()
        if result is None:
            return
        if isinstance(result, str):
            self.set_error(result)
            return
        try:
            self.set_character(result)
        except RenderError as e:  # e.g. more parts than a uniform block holds: keep the old one
            self.set_error(f"{result.name}: {e}")
            return
        self.reloads += 1
        self.set_error(None)

    def set_character(self, character: Character) -> None:
        """Show another character in place of the current one, keeping the view state.

        The new renderer is made first (if that fails, the old one stays, and the
        error propagates); then the old one's GL objects are released.
        """
        renderer = Renderer(self.ctx, character)
        old, self.renderer = self.renderer, renderer
        old.release()
        self.character = character
        self.player = Player(character)
        self.controls.set_character(character)
        self._build_key_dots()
        self._hud_text = None
        self._resize(*self.window.get_framebuffer_size())
        self.window.set_caption(f"toon25d view: {character.name}")

    def set_error(self, message: Optional[str]) -> None:
        """Show a reload error (its first `ERROR_LINES` lines) under the HUD, or clear it (None)."""
        self.error = message
        if message is None:
            self.error_label.text = ""
            return
        lines = [line for line in message.splitlines() if line.strip()] or ["(no message)"]
        shown = lines[:ERROR_LINES]
        if len(lines) > ERROR_LINES:
            shown.append(f"... and {len(lines) - ERROR_LINES} more (see the terminal)")
        self.error_label.text = "\n".join(["Not reloaded; showing the last good model:"] + shown)

    def _draw_error(self):
        label = self.error_label
        hud = self.hud
        top = hud.y - hud.content_height - 10 if self.controls.state.hud else self.window.height - 8
        w, h = label.content_width, label.content_height
        if (top, w, h) != getattr(self, "_error_place", None):
            self._error_place = (top, w, h)
            label.y = top
            self.error_box.position = (label.x - 5, top - h - 4)
            self.error_box.width, self.error_box.height = w + 10, h + 8
        self.error_batch.draw()

    def _handle_events(self):
        for ev in self.controls.pop_events():
            if ev == "quit":
                self._close_soon()
            elif ev == "screenshot":
                self._want_screenshot = self._want_screenshot or True
            elif ev == "screenshot_hud":
                self._want_screenshot = "hud"

    # ---- drawing ------------------------------------------------------------
    _want_screenshot = False

    def on_draw(self) -> None:
        if self.window is None:
            return
        s = self.controls.state
        frame = self.player.update(s.yaw, s.pitch, s.roll, s.time, s.mode)
        screen = self.ctx.screen
        screen.use()
        screen.viewport = (0, 0, *self.fb_size)
        screen.clear(*BACKGROUND, 1.0, depth=1.0)
        self.renderer.draw(frame, self.camera.mvp_bytes(frame.root_roll))
        shot = None
        if self._want_screenshot is True:
            shot = self._screenshot(frame)
            self._want_screenshot = False
        self._draw_overlay(frame)
        if self._want_screenshot == "hud":
            shot = self._window_screenshot()
            self._want_screenshot = False
        self.frames += 1
        self._count_fps()
        self._write_trace(frame, shot)
        if self.max_frames and self.frames == self.max_frames:
            self._close_soon()

    def _draw_overlay(self, frame):
        mgl = self.moderngl
        self.ctx.disable(mgl.DEPTH_TEST)
        self.ctx.enable(mgl.BLEND)
        self.ctx.blend_func = mgl.SRC_ALPHA, mgl.ONE_MINUS_SRC_ALPHA
        if self.controls.state.hud:
            self._update_hud(frame)
            self.batch.draw()
        if self.error is not None:
            self._draw_error()

    def _count_fps(self):
        t0, n0 = self._fps_clock
        now = time.perf_counter()
        if now - t0 >= 0.5:
            self.fps = (self.frames - n0) / (now - t0)
            self._fps_clock = (now, self.frames)

    def _update_hud(self, frame):
        s = self.controls.state
        weights = sorted(self.player.view_weights(frame), key=lambda nw: -nw[1])
        nearest = weights[0][0] if weights else "-"
        top = "  ".join(f"{n} {w:.2f}" for n, w in weights[:5] if w >= 0.005)
        ch = self.character
        pose = ""
        if len(ch.poses) > 1:
            pose = f"   t {s.time:.2f} s ({' + '.join(ch.poses[p].name for p, u in frame.poses if u > 0)})"
            pose += "  playing" if s.playing else "  paused"
        text = (f"{ch.name}: {ch.part_count} parts, {ch.triangle_count} triangles   {s.mode}"
                f"{'   turntable' if s.turntable else ''}\n"
                f"yaw {s.yaw:7.1f}   pitch {s.pitch:6.1f}   roll {s.roll:7.1f}{pose}\n"
                f"nearest key view: {nearest}\n"
                f"view weights: {top}\n"
                f"{self.fps:.0f} FPS")
        if text != self._hud_text:
            self.hud.text = text
            self._hud_text = text
        self.buttons[6].set_active(s.mode == "limited")
        self.buttons[7].set_active(s.playing)
        self.buttons[8].set_active(s.turntable)
        self.cursor.position = self._panel_xy(s.yaw, s.pitch)
        pose = self.controls.current_pose()
        if pose != getattr(self, "_panel_pose", None):  # show the key views of the pose on screen
            self._panel_pose = pose
            for dot, label, kv in zip(self.key_dots, self.key_labels, ch.key_views):
                dot.visible = label.visible = kv.pose == pose

    def _screenshot(self, frame):
        """The character alone (no HUD), drawn again offscreen at the window's size: what
        `toon25d render` would draw."""
        off = Offscreen(self.character, self.fb_size, self.samples, renderer=self.renderer)
        try:
            off.set_camera(self.camera)
            image = off.image(frame, (*BACKGROUND, 1.0))
        finally:
            off.release()
            self.ctx.screen.use()
        return self._save(image)

    def _window_screenshot(self):
        """The window's back buffer as drawn (character and HUD), read through pyglet."""
        data = self.pyglet.image.get_buffer_manager().get_color_buffer().get_image_data()
        raw = data.get_data("RGB", data.width * 3)
        image = Image.frombytes("RGB", (data.width, data.height), raw).transpose(Image.Transpose.FLIP_TOP_BOTTOM)
        return self._save(image)

    def _save(self, image):
        s = self.controls.state
        stem = f"toon25d-{self.character.name}-{s.yaw:.0f}_{s.pitch:.0f}_{s.roll:.0f}"
        path = os.path.join(self.screenshot_dir, stem + ".png")
        k = 1
        while os.path.exists(path):
            path = os.path.join(self.screenshot_dir, f"{stem}-{k}.png")
            k += 1
        try:
            save_png(image, path)
        except WriteError as e:
            print(f"toon25d view: screenshot: {e}")
            return None
        print(f"toon25d view: saved {path}")
        return path

    def _write_trace(self, frame, shot):
        if not self.trace:
            return
        s = self.controls.state
        record = {"yaw": round(s.yaw, 4), "pitch": round(s.pitch, 4), "roll": round(s.roll, 4),
                  "time": round(s.time, 4), "mode": s.mode, "playing": s.playing, "turntable": s.turntable,
                  "hud": s.hud, "key": None if s.key_index is None else self.character.key_views[s.key_index].name,
                  "nearest": self.player.nearest_key_view(frame),
                  "model": self.character.name, "parts": self.character.part_count, "reloads": self.reloads,
                  "error": self.error}
        now = time.perf_counter()
        same = self._last_trace is not None and all(record[k] == self._last_trace[k] for k in record if k != "time")
        if same and shot is None and now - self._last_trace_time < (0.5 if record["time"] != self._last_trace["time"] else 1.0):
            return
        self._last_trace, self._last_trace_time = record, now
        line = dict(record, frame=self.frames, fps=round(self.fps, 1), size=list(self.fb_size))
        if shot:
            line["screenshot"] = shot
        self.trace.write(json.dumps(line) + "\n")
        self.trace.flush()
