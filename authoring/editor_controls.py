"""editor_controls: what the editor's mouse and keys do (pure Python and numpy, no window).

The window (`editor_window`) turns pyglet events into calls here and draws
`frame()`; everything an artist can do is testable without a display.

State: an `EditSession`, the camera (the player's `ViewControls`, so turning,
named views and key-view jumps behave exactly as in ``toon25d view``), the
pose being edited, the selected part, the tool, pins, the onion skin, the
automatic Calc switch and a one-line text prompt (colors, names, numbers).

Design notes
------------
* Editing happens in key views only. At any other camera an edit asks for
  a key view first (Ctrl+K adds one there, drawn as the solver shows it).
* At a key view the frame is the key drawings themselves (what the solver
  returns there exactly), so a drag redraws without solving; elsewhere the
  frame is the exact solver's output, recomputed after each edit when
  automatic Calc is on (F5 otherwise).
* The screen maps model units with one fixed frame (the box around every key
  drawing), so turning never rescales the character.
"""
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Optional

import numpy as np
from numpy.typing import ArrayLike

from toon25d.core import euler_to_matrix, matrix_to_euler
from toon25d.core.hex_color import format_hex_color
from toon25d.runtime.view_controls import KEYMAP, ViewControls

from .boundary_loops import boundary_loops
from .edit_colors import parse_color
from .edit_error import EditError
from .edit_session import EditSession
from .vertex_drag import drag_vertex_precompute

TOOLS = {"v": "vertex", "g": "move", "r": "rotate", "f": "scale", "n": "anchor"}
ONION = ("off", "base", "nearest")
# The player's keys the editor keeps: the camera's (named views, key views, steps, reset, HUD).
CAMERA_ACTIONS = {"view", "key", "yaw", "pitch", "roll", "reset", "hud"}
# The editor's own keys (pyglet symbol names, lower case) -> (modifiers, action). The modifiers are
# "ctrl" (only with Ctrl held), "plain" (only without it) or "any"; the action is the method
# ``EditorControls._on_<action>(key, shift)``, which reads Shift itself (Ctrl+Shift+Z redoes,
# Shift+F5 switches automatic Calc). Any other key, or one held otherwise, goes to the camera
# (the player's `KEYMAP`, its `CAMERA_ACTIONS` only) unless Ctrl is held. `HELP` lists them all.
EDITOR_KEYS = {
    "z": ("ctrl", "undo"), "y": ("ctrl", "redo"), "s": ("ctrl", "save"), "k": ("ctrl", "add_key_view"),
    "f5": ("any", "calc"),
    **{key: ("plain", "tool") for key in TOOLS},
    "bracketleft": ("any", "step_part"), "bracketright": ("any", "step_part"),
    "o": ("any", "onion"), "pageup": ("any", "step_pose"), "pagedown": ("any", "step_pose"),
    "f2": ("any", "rename_key_view"), "delete": ("any", "delete_key_view"),
    "c": ("plain", "color"), "x": ("plain", "hide"), "b": ("plain", "depth_bias"),
    "f12": ("any", "screenshot"), "escape": ("any", "escape"),
}
PICK_PIXELS = 9  # how near (pixels) a click must be to a vertex to grab it
ROTATE_DEGREES_PER_PIXEL = 0.5
SCALE_PER_PIXEL = 0.005

HELP = """camera: drag empty space or right-drag: turn   shift-drag: roll   1-6: named views   K / shift-K: key views
arrows, Q / E: turn or roll by 10 degrees   Home: back to the start   click a dot on the view panel: that key view
click: select a part   [ ]: previous / next part   V vertex  G move  R rotate  F scale  N anchor (drag the selected part)
ctrl-click: pin a vertex   C: color   X: hide / show here   B: depth bias   O: onion skin   PgUp/PgDn: pose
ctrl+K: add key view here   F2: rename it   Delete: delete it   F5: Calc   shift+F5: automatic Calc
ctrl+Z / ctrl+Y: undo / redo   ctrl+S: save   F12: screenshot   H: HUD   Esc: cancel / quit"""
# The help of a small window (the editor window's SMALL_WINDOW): the same keys, fewer words.
SHORT_HELP = """drag: turn   shift-drag: roll   1-6: views   K: key views   click: select   [ ]: parts
V G R F N: vertex move rotate scale anchor   ctrl-click: pin   C color   X hide   B bias   O onion
ctrl+K: add view   F2: rename   Del: delete   F5: Calc   ctrl+Z/Y   ctrl+S: save   H: HUD   Esc: quit"""


class _CameraCharacter:
    """What `ViewControls` reads of a character, taken from the session (names, angles, poses)."""

    class _Axis:
        step = 10.0

    class _Grid:
        pass

    def __init__(self, session):
        self.grid = self._Grid()
        self.grid.yaw = self._Axis()
        self.loop, self.duration = session.loop, session.duration
        self.key_views, self.poses = [], []
        for p, pose in enumerate(session.poses):
            ids = []
            for v in pose.views:
                yaw, pitch, roll = matrix_to_euler(v.rotation)
                ids.append(len(self.key_views))
                self.key_views.append(_Key(v.name, p, yaw, pitch, roll))
            self.poses.append(_PoseRef(pose.time, ids))


@dataclass
class _Key:
    name: str
    pose: int
    yaw: float
    pitch: float
    roll: float


@dataclass
class _PoseRef:
    time: float
    key_views: list


@dataclass
class PlacedParts:
    """What the editor shows at the current camera: every part placed, colored and stacked there.

    Attributes
    ----------
    shapes : list of (n_i, 2) arrays
        Every part's placed vertices (model units).
    colors : (P, 4) array
        sRGB straight alpha (alpha 0 where hidden).
    depths : (P,) array
    order : (P,) int array
        Back to front.
    weights : (K,) array
        View weights of the pose's key views.
    key_view : int or None
        The key view the camera is at.
    exact : bool
        False when automatic Calc is off and the frame predates an edit.
    """

    shapes: list
    colors: np.ndarray
    depths: np.ndarray
    order: np.ndarray
    weights: np.ndarray
    key_view: Optional[int] = None
    exact: bool = True


@dataclass
class Prompt:
    """The one-line text prompt (a name, a color, a number).

    It opens with the current value selected, as a text field in any program does: the first
    typed character replaces the whole value, Backspace or Delete clears it, and Right, End or
    Home keep it to edit at its end.
    """

    label: str
    text: str
    action: str
    selected: bool = True

    def type(self, text: str) -> None:
        """Typed characters: they replace a selected value, else go at the end."""
        if self.selected and text:
            self.text, self.selected = "", False
        self.text += text

    def key(self, name: str) -> bool:
        """Backspace, Delete and the keys that keep the value; returns whether the key was one of them."""
        if name in ("backspace", "delete"):
            self.text = "" if self.selected else self.text[:-1]
        elif name not in ("right", "left", "end", "home"):
            return False
        self.selected = False
        return True


@dataclass
class ScreenMap:
    """Model units <-> window pixels (x right, y up, as pyglet reports them)."""

    center: np.ndarray
    half: float
    size: tuple

    @property
    def scale(self) -> float:
        return min(self.size) / (2.0 * self.half)

    def to_pixels(self, points: ArrayLike) -> np.ndarray:
        p = np.asarray(points, dtype=float)
        return (p - self.center) * self.scale + np.array(self.size, dtype=float) / 2.0

    def to_model(self, px: float, py: float) -> np.ndarray:
        return (np.array([px, py], dtype=float) - np.array(self.size, dtype=float) / 2.0) / self.scale + self.center


class EditorControls:
    """The editor's behaviour over an `EditSession`.

    Parameters
    ----------
    session : EditSession
    size : (int, int)
        Window size in pixels.
    start : (yaw, pitch, roll)
    save : callable, optional
        ``save(session) -> message``; raises ValueError (its message shown) when
        refused. Default: nothing is saved.
    """

    def __init__(self, session: EditSession, size: Sequence[int] = (800, 800), start: Sequence[float] = (0.0, 0.0, 0.0),
                 save: Optional[Callable[[EditSession], str]] = None):
        self.session = session
        self.camera = ViewControls(_CameraCharacter(session), start)
        self.pose = 0
        self.camera.state.time = session.poses[0].time
        self.selected = None
        self.tool = "vertex"
        self.pins = {}  # (pose, view, part) -> set of vertices
        self.onion = "off"
        self.auto_calc = True
        self.prompt = None
        self.message = ""
        self.error = ""
        self.save_fn = save
        self.events = []
        self._frame = None
        self._frame_key = None
        self._stale = False
        self._drag = None
        self.calc_ms = None
        self.screen = ScreenMap(*self._framing(), tuple(size))
        self._loops = {}
        self._handles = {}  # part -> its outline vertices (`handles`)
        self._depth_cache = (None, None)

    # -- framing and frames -----------------------------------------------------------

    def _framing(self):
        pts = np.vstack([e.vertices for pose in self.session.poses for v in pose.views for e in v.entries])
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        return (lo + hi) / 2.0, float(max(hi - lo)) / 2.0 * 1.35

    def resize(self, w: int, h: int) -> None:
        self.screen = ScreenMap(self.screen.center, self.screen.half, (int(w), int(h)))

    @property
    def rotation(self) -> np.ndarray:
        s = self.camera.state
        return euler_to_matrix(s.yaw, s.pitch, s.roll)

    @property
    def key_view(self) -> Optional[int]:
        """The key view of the pose being edited that the camera is at, or None."""
        return self.session.key_view_at(self.pose, self.rotation)

    def frame(self) -> PlacedParts:
        """The current `PlacedParts` (cached until the camera, the pose or the model changes)."""
        s = self.camera.state
        key = (round(s.yaw, 9), round(s.pitch, 9), round(s.roll, 9), self.pose, self.session.changes,
               self._drag_token())
        if self._frame is not None and key == self._frame_key:
            return self._frame
        j = self.key_view
        try:
            if j is not None:
                frame = self._key_frame(j)
            elif self.auto_calc or self._frame is None or not self._stale:
                frame = self._solved_frame()
            else:
                frame = None
        except EditError as e:
            # A flipped drawing: the solver cannot run. Key views still show their drawings.
            self.error = str(e)
            frame = self._key_frame(j, solve=False) if j is not None else None
            if frame is None:
                if self._frame is not None:
                    frame = self._frame
                else:
                    # Nothing solved yet: the nearest key drawing, marked as what it is (no key view here).
                    frame = self._key_frame(self._nearest_key(), solve=False)
                    frame.key_view = None
                frame.exact = False
        if frame is None:
            frame = self._frame
            frame.exact = False
            self._frame_key = key
            return frame
        self._frame, self._frame_key = frame, key
        return frame

    def _drag_token(self):
        """Something that changes whenever a drag in progress moves (for the frame cache)."""
        d = self._drag
        if d is None:
            return None
        if isinstance(d, tuple):
            return d[1].get("now") if d[0] == "part" else None
        return id(d.vertices)

    def _nearest_key(self):
        views = self.session.poses[self.pose].views
        R = self.rotation
        return min(range(len(views)), key=lambda k: float(np.linalg.norm(views[k].rotation - R)))

    def _key_frame(self, j, solve=True):
        ses = self.session
        view = ses.poses[self.pose].views[j]
        shapes = list(e.vertices for e in view.entries)
        preview = self.drag_preview()
        if preview is None and self.part_tool_preview() is not None:
            preview = (self._drag[1]["key"][2], self.part_tool_preview())
        if preview is not None:
            shapes[preview[0]] = preview[1]
        colors = np.array([ses.color_of(self.pose, j, i) for i in range(len(ses.parts))])
        colors[[e.hidden for e in view.entries], 3] = 0.0
        # The key view's depths come from the solver (one-hot there): the order the player draws.
        if solve and (self.auto_calc or not self._stale):
            cache = (self.session.revision, self.pose, j)  # (the solve is timed in _solve)
            if self._depth_cache[0] != cache:
                self._depth_cache = (cache, self._solve().depths[0])
            depths = self._depth_cache[1]
        else:
            # No solver: the last depths seen, or the parts' order.
            last = self._depth_cache[1]
            depths = last if last is not None else np.arange(len(ses.parts), dtype=float)
        weights = np.zeros(len(ses.poses[self.pose].views))
        weights[j] = 1.0
        return PlacedParts(shapes, colors, depths, np.argsort(depths, kind="stable"), weights, key_view=j)

    def _solve(self):
        t = time.perf_counter()
        solver = self.session.solver()
        sol = solver.evaluate(self.rotation[None], time=self.session.poses[self.pose].time)
        self.calc_ms = 1000.0 * (time.perf_counter() - t)
        return sol

    def _solved_frame(self):
        sol = self._solve()
        self._stale = False
        offset = sum(len(p.views) for p in self.session.poses[:self.pose])
        weights = sol.weights[0, offset:offset + len(self.session.poses[self.pose].views)]
        return PlacedParts([s[0] for s in sol.shapes], sol.colors[0], sol.depths[0],
                           np.argsort(sol.depths[0], kind="stable"), weights, key_view=None)

    def calc(self) -> None:
        """Re-solve now (F5)."""
        self._frame = None
        self._stale = False
        try:
            self.session.solver()
        except EditError as e:
            self.error = str(e)
            return
        self.frame()
        self.message = f"Calc: {self.calc_ms:.0f} ms" if self.calc_ms is not None else "Calc"

    def _edited(self, what):
        self.message = what
        self.error = ""
        # Key views may have come or gone (an add, a delete, or the undo of one): the camera's list follows.
        self.camera.character = _CameraCharacter(self.session)
        if self.camera.state.key_index is not None and self.camera.state.key_index >= len(
                self.camera.character.key_views):
            self.camera.state.key_index = None
        self._stale = True
        self._handles.clear()
        self._loops.clear()  # (the last frame stays: with automatic Calc off it is what shows until F5)

    # -- picking ----------------------------------------------------------------------

    def part_at(self, px: float, py: float) -> Optional[int]:
        """The topmost visible part under a pixel, or None."""
        f = self.frame()
        q = self.screen.to_model(px, py)
        for i in f.order[::-1]:
            if f.colors[i, 3] <= 0:
                continue
            tri = self.session.parts[i].triangles
            v = f.shapes[i]
            a, b, c = v[tri[:, 0]], v[tri[:, 1]], v[tri[:, 2]]
            d1 = _cross(b - a, q - a)
            d2 = _cross(c - b, q - b)
            d3 = _cross(a - c, q - c)
            if np.any((d1 >= 0) & (d2 >= 0) & (d3 >= 0)):
                return int(i)
        return None

    def vertex_at(self, part: int, px: float, py: float) -> Optional[int]:
        """The part's outline vertex (`handles`) nearest a pixel, within `PICK_PIXELS`, or None."""
        handles = self.handles(part)
        v = self.screen.to_pixels(self.frame().shapes[part][handles])
        d = np.linalg.norm(v - [px, py], axis=1)
        k = int(np.argmin(d))
        return int(handles[k]) if d[k] <= PICK_PIXELS else None

    def handles(self, part: int) -> np.ndarray:
        """The vertices the vertex tool shows and grabs: the part's outline (boundary) vertices, sorted.

        A drag moves the grabbed vertex and lets the part follow as rigidly as possible
        (`drag_vertex_precompute`): the interior vertices are the solve's to place, and a dot on
        each of them (a hundred on a belly) would hide the outline being edited.

        Returns
        -------
        (m,) int array
        """
        if part not in self._handles:
            self._handles[part] = np.unique(np.concatenate(self.loops(part)))
        return self._handles[part]

    def loops(self, part: int) -> list[np.ndarray]:
        """Boundary loops of a part (cached)."""
        if part not in self._loops:
            self._loops[part] = boundary_loops(self.session.parts[part].triangles)
        return self._loops[part]

    def onion_shapes(self) -> Optional[tuple[str, list[np.ndarray]]]:
        """The outlines under the edited view: the base view's, or the nearest other key view's drawings."""
        if self.onion == "off":
            return None
        ses = self.session
        views = ses.poses[self.pose].views
        if self.onion == "base":
            j = ses.base_index if self.pose == 0 else 0
        else:
            here = self.key_view
            others = [k for k in range(len(views)) if k != here]
            if not others:
                return None
            R = self.rotation
            j = min(others, key=lambda k: float(np.linalg.norm(views[k].rotation - R)))
        return views[j].name, [e.vertices for e in views[j].entries]

    # -- mouse -------------------------------------------------------------------------

    def press(self, px: float, py: float, button: str = "left", ctrl: bool = False, shift: bool = False) -> Optional[str]:
        """A mouse press; returns what it started: "edit", "camera", "roll" or None."""
        if self.prompt is not None:
            return None
        if button != "left":
            self._drag = ("camera", None)
            return "roll" if shift else "camera"
        if shift:
            self._drag = ("camera", None)
            return "roll"
        hit = self.part_at(px, py)
        if self.selected is not None and self.tool == "vertex":
            k = self.vertex_at(self.selected, px, py)
            if k is not None:
                return self._start_vertex(k, ctrl)
        if hit is None:
            self._drag = ("camera", None)
            return "camera"
        if hit != self.selected:
            self.selected = hit
            self.message = f"selected {self.session.parts[hit].name}"
            self._drag = ("select", None)
            return None
        if self.tool == "vertex":
            self._drag = ("select", None)
            return None
        return self._start_part_tool(px, py)

    def _need_key_view(self):
        j = self.key_view
        if j is None:
            self.error = "not at a key view: ctrl+K adds one here (or K jumps to one)"
        return j

    def _start_vertex(self, k, ctrl):
        j = self._need_key_view()
        if j is None:
            self._drag = None
            return None
        key = (self.pose, j, self.selected)
        if ctrl:
            pins = self.pins.setdefault(key, set())
            pins.symmetric_difference_update({k})
            self.message = f"{'pinned' if k in pins else 'unpinned'} vertex {k}"
            self._drag = None
            return None
        self._drag = drag_vertex_precompute(self.session, *key, k, pins=self.pins.get(key))
        return "edit"

    def _start_part_tool(self, px, py):
        j = self._need_key_view()
        if j is None:
            self._drag = None
            return None
        self._drag = ("part", {"key": (self.pose, j, self.selected), "start": (px, py), "tool": self.tool,
                               "vertices": self.session.entry(self.pose, j, self.selected).vertices})
        return "edit"

    def drag(self, px: float, py: float, dx: float, dy: float) -> None:
        """The mouse moved with a button held (after `press`)."""
        d = self._drag
        if d is None:
            return
        if isinstance(d, tuple) and d[0] == "camera":
            return  # the window turns the camera itself (it knows whether it is a roll)
        if isinstance(d, tuple) and d[0] == "select":
            return
        if isinstance(d, tuple) and d[0] == "part":
            info = d[1]
            sx, sy = info["start"]
            info["now"] = (px, py)
            self._frame = None
            return
        d.move(self.screen.to_model(px, py))
        self._frame = None

    def part_tool_preview(self) -> Optional[np.ndarray]:
        """The selected part's vertices while a move/rotate/scale/anchor drag is on, else None."""
        d = self._drag
        if not (isinstance(d, tuple) and d[0] == "part" and "now" in d[1]):
            return None
        return self._part_tool_result(d[1])[0]

    def _part_tool_result(self, info):
        p, j, i = info["key"]
        sx, sy = info["start"]
        px, py = info["now"]
        ses = self.session
        v = info["vertices"]
        center = ses.anchor_of(p, j, i)
        move = (np.array([px, py]) - [sx, sy]) / self.screen.scale
        tool = info["tool"]
        if tool == "move":
            return v + move, dict(translate=tuple(move))
        if tool == "rotate":
            angle = ROTATE_DEGREES_PER_PIXEL * (px - sx)
            a = math.radians(angle)
            R = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
            return center + (v - center) @ R.T, dict(rotate=angle)
        if tool == "scale":
            s = max(0.05, 1.0 + SCALE_PER_PIXEL * (px - sx))
            return center + s * (v - center), dict(scale=s)
        return v, dict(anchor=tuple(center + move))

    def release(self, px: float, py: float) -> None:
        """The button came up: a finished edit becomes one undo step."""
        d, self._drag = self._drag, None
        if d is None or isinstance(d, tuple) and d[0] in ("camera", "select"):
            return
        if isinstance(d, tuple) and d[0] == "part":
            info = d[1]
            if "now" not in info:
                return
            _, args = self._part_tool_result(info)
            p, j, i = info["key"]
            if "anchor" in args:
                self.session.set_anchor(p, j, i, args["anchor"])
                self._edited(f"anchor of {self.session.parts[i].name}")
            else:
                self.session.transform_part(p, j, i, **args)
                self._edited(f"{info['tool']} {self.session.parts[i].name}")
            return
        d.commit()
        if d.vertices is not None:
            flips = len(self.session.flipped_triangles(*d.key, d.vertices))
            self._edited(f"dragged vertex {d.vertex} of {self.session.parts[d.key[2]].name}"
                         + (f" ({flips} triangles flipped: saving will refuse it)" if flips else ""))

    def drag_preview(self) -> Optional[tuple[int, np.ndarray]]:
        """(part, vertices) of a vertex drag in progress, or None."""
        d = self._drag
        if d is None or isinstance(d, tuple) or d.vertices is None:
            return None
        return d.key[2], d.vertices

    # -- keys ----------------------------------------------------------------------------

    def key(self, name: str, ctrl: bool = False, shift: bool = False) -> bool:
        """A key press by pyglet symbol name (lower case); returns whether it did something."""
        name = name.lower()
        if self.prompt is not None:
            return self._prompt_key(name)
        try:
            return self._key(name, ctrl, shift)
        except EditError as e:
            self.error = str(e)
            return True

    def _key(self, name, ctrl, shift):
        """The editor's own key (`EDITOR_KEYS`) where it is one, else the camera's."""
        binding = EDITOR_KEYS.get(name)
        if binding is not None and binding[0] in ("any", "ctrl" if ctrl else "plain"):
            return getattr(self, f"_on_{binding[1]}")(name, shift)
        if ctrl:
            return False
        action = (KEYMAP.get(f"shift+{name}") if shift else None) or KEYMAP.get(name) or ""
        if action.split(":")[0] not in CAMERA_ACTIONS:
            return False  # the player's play, turntable and screenshot keys mean nothing here
        before = (self.camera.state.yaw, self.camera.state.pitch, self.camera.state.roll)
        handled = self.camera.key(name, shift=shift)
        if handled and self.camera.state.key_index is not None:
            kv = self.camera.character.key_views[self.camera.state.key_index]
            if kv.pose != self.pose:
                self.pose = kv.pose
        if handled and before != (self.camera.state.yaw, self.camera.state.pitch, self.camera.state.roll):
            self.error = ""
        return handled

    # The actions of `EDITOR_KEYS`: each takes the key's name and whether Shift is held, and returns True.

    def _on_undo(self, name, shift):
        # (With Shift a redo; with nothing to redo it still says "nothing to undo".)
        what = self.session.redo() if shift else self.session.undo()
        self._edited(f"{'redo' if shift else 'undo'}: {what}" if what else "nothing to undo")
        return True

    def _on_redo(self, name, shift):
        what = self.session.redo()
        self._edited(f"redo: {what}" if what else "nothing to redo")
        return True

    def _on_save(self, name, shift):
        self.save()
        return True

    def _on_add_key_view(self, name, shift):
        s = self.camera.state
        default = _free_name(self.session, self.pose)
        self.prompt = Prompt(f"new key view at yaw {s.yaw:g} pitch {s.pitch:g} roll {s.roll:g}, name", default,
                             "add_key")
        return True

    def _on_calc(self, name, shift):
        if shift:
            self.auto_calc = not self.auto_calc
            self.message = f"automatic Calc {'on' if self.auto_calc else 'off'}"
            if self.auto_calc:
                self.calc()
        else:
            self.calc()
        return True

    def _on_tool(self, name, shift):
        self.tool = TOOLS[name]
        self.message = f"tool: {self.tool}"
        return True

    def _on_step_part(self, name, shift):
        ses = self.session
        n = len(ses.parts)
        step = 1 if name == "bracketright" else -1
        if self.selected is None:
            self.selected = 0 if step > 0 else n - 1
        else:
            self.selected = (self.selected + step) % n
        self.message = f"selected {ses.parts[self.selected].name}"
        return True

    def _on_onion(self, name, shift):
        self.onion = ONION[(ONION.index(self.onion) + 1) % len(ONION)]
        self.message = f"onion skin: {self.onion}"
        return True

    def _on_step_pose(self, name, shift):
        ses = self.session
        if len(ses.poses) > 1:
            self.pose = (self.pose + (1 if name == "pagedown" else -1)) % len(ses.poses)
            self.camera.state.time = ses.poses[self.pose].time
            self._frame = None
            self.message = f"pose {ses.poses[self.pose].name}"
        return True

    def _on_rename_key_view(self, name, shift):
        j = self._need_key_view()
        if j is not None:
            self.prompt = Prompt("rename key view", self.session.poses[self.pose].views[j].name, "rename")
        return True

    def _on_delete_key_view(self, name, shift):
        ses = self.session
        j = self._need_key_view()
        if j is not None:
            gone = ses.poses[self.pose].views[j].name
            ses.delete_key_view(self.pose, j)
            self.camera.character = _CameraCharacter(ses)
            self._edited(f"deleted key view {gone}")
        return True

    def _selected_at_key_view(self):
        """(key view, part) for an edit of the selected part here, or None with the error said."""
        if self.selected is None:
            self.error = "select a part first (click it, or [ and ])"
            return None
        j = self._need_key_view()
        return None if j is None else (j, self.selected)

    def _on_hide(self, name, shift):
        ses = self.session
        at = self._selected_at_key_view()
        if at is not None:
            j, i = at
            hidden = not ses.entry(self.pose, j, i).hidden
            ses.set_hidden(self.pose, j, i, hidden)
            self._edited(f"{'hid' if hidden else 'showed'} {ses.parts[i].name} in {ses.poses[self.pose].views[j].name}")
        return True

    def _on_color(self, name, shift):
        ses = self.session
        at = self._selected_at_key_view()
        if at is not None:
            j, i = at
            c = ses.color_of(self.pose, j, i)
            self.prompt = Prompt(f"color of {ses.parts[i].name} (#rrggbb or #rrggbbaa)",
                                 format_hex_color(c, alpha=True), "color")
        return True

    def _on_depth_bias(self, name, shift):
        ses = self.session
        at = self._selected_at_key_view()
        if at is not None:
            i = at[1]
            self.prompt = Prompt(f"depth bias of {ses.parts[i].name}", f"{ses.parts[i].depth_bias:g}", "bias")
        return True

    def _on_screenshot(self, name, shift):
        self.events.append("screenshot")
        return True

    def _on_escape(self, name, shift):
        if self.selected is not None:
            self.selected = None
            return True
        self.events.append("quit")
        return True

    def text(self, text: str) -> bool:
        """Typed characters (for the prompt): they replace the value it opened with (`Prompt`)."""
        if self.prompt is not None:
            self.prompt.type("".join(ch for ch in text if ch.isprintable()))
            return True
        return False

    def _prompt_key(self, name):
        p = self.prompt
        if name == "escape":
            self.prompt = None
            self.message = "cancelled"
        elif p.key(name):
            pass
        elif name == "f12":
            self.events.append("screenshot")  # a picture of the prompt too
        elif name in ("return", "enter", "num_enter"):
            self.prompt = None
            try:
                self._finish_prompt(p)
            except (EditError, ValueError) as e:
                self.error = str(e)
        return True

    def _finish_prompt(self, p):
        ses = self.session
        if p.action == "add_key":
            s = self.camera.state
            j = ses.add_key_view(self.pose, s.yaw, s.pitch, s.roll, name=p.text.strip())
            self.camera.character = _CameraCharacter(ses)
            self._edited(f"added key view {ses.poses[self.pose].views[j].name}")
            return
        j = self.key_view
        if j is None:
            raise EditError("not at a key view any more")
        if p.action == "rename":
            ses.rename_key_view(self.pose, j, p.text.strip())
            self.camera.character = _CameraCharacter(ses)
            self._edited(f"renamed key view to {p.text.strip()}")
        elif p.action == "color":
            ses.set_color(self.pose, j, self.selected, parse_color(p.text))
            self._edited(f"color of {ses.parts[self.selected].name}: {p.text.strip()}")
        elif p.action == "bias":
            try:
                value = float(p.text)
            except ValueError:
                raise EditError(f"depth bias: {p.text!r} is not a number") from None
            ses.set_depth_bias(self.selected, value)
            self._edited(f"depth bias of {ses.parts[self.selected].name}: {value:g}")

    # -- saving ----------------------------------------------------------------------------

    def save(self) -> bool:
        """Ctrl+S: validate and write through `save_fn`; a refusal shows its located error."""
        if self.save_fn is None:
            self.error = "saving is off"
            return False
        try:
            self.message = self.save_fn(self.session)
            self.error = ""
            self.session.changes = 0
            return True
        except ValueError as e:
            self.error = f"not saved: {e}"
            return False

    # -- what the HUD and the trace show ---------------------------------------------------------

    def status(self) -> dict:
        """A dict of the state, for the HUD and for tests' traces."""
        s = self.camera.state
        ses = self.session
        f = self.frame()
        views = ses.poses[self.pose].views
        j = f.key_view
        out = {"yaw": s.yaw, "pitch": s.pitch, "roll": s.roll, "pose": ses.poses[self.pose].name,
               "key_view": views[j].name if j is not None else None,
               "key_views": [v.name for v in views],
               "weights": {v.name: float(w) for v, w in zip(views, f.weights)},
               "selected": ses.parts[self.selected].name if self.selected is not None else None,
               "tool": self.tool, "onion": self.onion, "auto_calc": self.auto_calc, "exact": f.exact,
               "can_undo": ses.can_undo, "can_redo": ses.can_redo, "unsaved": ses.changes,
               "message": self.message, "error": self.error,
               "prompt": None if self.prompt is None else {"label": self.prompt.label, "text": self.prompt.text,
                                                           "selected": self.prompt.selected},
               "calc_ms": self.calc_ms}
        # Where each part's anchor is on screen and whether a click there picks it (tests click these).
        parts = {}
        for i, part in enumerate(ses.parts):
            c = f.shapes[i].mean(axis=0) if f.colors[i, 3] > 0 else None
            if c is None:
                continue
            px = self.screen.to_pixels(c[None])[0]
            parts[part.name] = {"pixel": [float(px[0]), float(px[1])], "picks": self.part_at(*px) == i}
        out["parts"] = parts
        if self.selected is not None:
            out["selected_vertices"] = self.screen.to_pixels(f.shapes[self.selected]).round(2).tolist()
            out["selected_handles"] = self.handles(self.selected).tolist()  # the vertex tool's dots
        return out


def _cross(u, v):
    return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]


def _free_name(session, pose):
    names = {v.name for v in session.poses[pose].views}
    k = len(names)
    while f"key{k}" in names:
        k += 1
    return f"key{k}"
