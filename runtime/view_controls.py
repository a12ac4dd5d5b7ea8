"""view_controls: what the viewer's mouse and keys do to the view (pure Python, no window).

The state is a view (yaw, pitch, roll in degrees), a time, a mode and a few
toggles. `ViewControls` changes it in response to named actions, drags and
clock ticks, so the window (`viewer_window`) only translates events into these
calls, and the behaviour is testable without a display.

Conventions: dragging right turns the character's front to the right (yaw
up: at yaw 90 its nose points to screen right); dragging up tilts its front up
(pitch down: the bottom comes into view); a roll-drag (shift or the right
button) to the right turns it clockwise (roll down). Pitch is clamped to
[-90, 90] as on the paper's view panel.
"""
import math
from dataclasses import dataclass, field
from typing import Sequence

from toon25d.file_format.angles import canonical_angles
from toon25d.file_format.key_view import KeyViewRecord
from toon25d.file_format.named_views import NAMED_VIEWS

from .character import Character

NAMED_ORDER = ("front", "right", "left", "back", "top", "bottom")  # the paper's buttons (a) to (f)
DRAG_DEGREES_PER_PIXEL = 0.5
TURNTABLE_DEGREES_PER_SECOND = 45.0

# Keys (pyglet symbol names, lower case) -> actions.
KEYMAP = {
    "_1": "view:front", "_2": "view:right", "_3": "view:left", "_4": "view:back", "_5": "view:top", "_6": "view:bottom",
    "num_1": "view:front", "num_2": "view:right", "num_3": "view:left", "num_4": "view:back", "num_5": "view:top",
    "num_6": "view:bottom",
    "k": "key:next", "shift+k": "key:previous", "tab": "key:next", "shift+tab": "key:previous",
    "left": "yaw:-", "right": "yaw:+", "up": "pitch:-", "down": "pitch:+", "q": "roll:+", "e": "roll:-",
    "l": "mode", "space": "play", "t": "turntable", "r": "reset", "home": "reset", "s": "screenshot",
    "shift+s": "screenshot_hud",
    "f12": "screenshot", "h": "hud", "escape": "quit",
}

HELP = ("drag: turn (yaw, pitch)   shift-drag or right-drag: roll   arrows: yaw/pitch by one step   Q/E: roll\n"
        "1-6: front right left back top bottom   K / shift-K (Tab): next / previous key view   click a dot: that key view\n"
        "L: limited / smooth   space: play / pause poses   T: turntable   R: reset   "
        "S / shift-S: screenshot (with HUD)   H: HUD   Esc: quit")


@dataclass
class ViewState:
    """Everything the viewer shows.

    Attributes
    ----------
    yaw, pitch, roll : float
        Degrees (canonical after every change).
    time : float
        Seconds.
    mode : str
        "smooth" or "limited".
    playing, turntable, hud : bool
    key_index : int or None
        The key view last jumped to.
    """

    yaw: float = 0.0
    pitch: float = 0.0
    roll: float = 0.0
    time: float = 0.0
    mode: str = "smooth"
    playing: bool = False
    turntable: bool = False
    hud: bool = True
    key_index: int = None
    events: list = field(default_factory=list)


class ViewControls:
    """The viewer's behaviour.

    Parameters
    ----------
    character : Character
    start : (float, float, float)
        Starting (yaw, pitch, roll), also where reset goes.
    mode : str
    time : float
    """

    def __init__(self, character: Character, start: Sequence[float] = (0.0, 0.0, 0.0), mode: str = "smooth",
                 time: float = 0.0) -> None:
        self.start = tuple(float(a) for a in start)
        self.start_mode, self.start_time = mode, float(time)
        self.state = ViewState(mode=mode, time=float(time))
        self._use(character)
        self.set_view(*self.start)

    def _use(self, character):
        self.character = character
        self.step = character.grid.yaw.step
        times = [p.time for p in character.poses]
        self.time_span = (times[0], character.duration if character.loop else times[-1] - times[0])

    def set_character(self, character: Character) -> None:
        """Show another character (a live reload) and keep the view, mode, time and toggles.

        The key view last jumped to stays selected if the new character has one of the
        same name in the same pose; otherwise none is.
        """
        s = self.state
        old = self.character.key_views[s.key_index] if s.key_index is not None else None
        self._use(character)
        s.key_index = None
        if old is not None:
            s.key_index = next((j for j, kv in enumerate(character.key_views)
                                if kv.name == old.name and kv.pose == old.pose), None)

    # ---- the view -----------------------------------------------------------
    def set_view(self, yaw: float, pitch: float, roll: float) -> None:
        s = self.state
        pitch = max(-90.0, min(90.0, pitch))
        s.yaw, s.pitch, s.roll = canonical_angles(yaw, pitch, roll)

    def drag(self, dx: float, dy: float, roll: bool = False) -> None:
        """A mouse drag of (dx, dy) pixels (y up, as pyglet reports it)."""
        s = self.state
        k = DRAG_DEGREES_PER_PIXEL
        if roll:
            self.set_view(s.yaw, s.pitch, s.roll - k * dx)
        else:
            # Keep yaw continuous through the poles: clamp pitch rather than flipping.
            self.set_view(s.yaw + k * dx, max(-90.0, min(90.0, s.pitch - k * dy)), s.roll)
        s.key_index = None

    def key_views(self) -> list[tuple[int, KeyViewRecord]]:
        """Key views of the pose now showing: list of (index into character.key_views, KeyViewRecord)."""
        pose = self.current_pose()
        return [(j, self.character.key_views[j]) for j in self.character.poses[pose].key_views]

    def current_pose(self) -> int:
        """Index of the pose nearest the current time."""
        t = self.state.time
        poses = self.character.poses
        return min(range(len(poses)), key=lambda p: abs(poses[p].time - t))

    def jump_to_key(self, j: int) -> None:
        """Jump to key view j (an index into character.key_views), at its pose's time."""
        kv = self.character.key_views[j]
        self.set_view(kv.yaw, kv.pitch, kv.roll)
        self.state.time = self.character.poses[kv.pose].time
        self.state.key_index = j

    # ---- actions ------------------------------------------------------------
    def act(self, action: str) -> bool:
        """Apply a named action (the values of `KEYMAP`, or ``key:<j>`` for key view j).

        Returns
        -------
        handled : bool
        """
        s = self.state
        name, _, arg = action.partition(":")
        if name == "view" and arg in NAMED_VIEWS:
            self.set_view(*NAMED_VIEWS[arg])
            s.key_index = None
        elif name == "key":
            keys = self.key_views()
            if not keys:
                return True
            if arg in ("next", "previous"):
                ids = [j for j, _ in keys]
                if s.key_index in ids:
                    pos = ids.index(s.key_index) + (1 if arg == "next" else -1)
                else:
                    pos = 0 if arg == "next" else len(ids) - 1
                self.jump_to_key(ids[pos % len(ids)])
            else:
                j = int(arg)
                if not 0 <= j < len(self.character.key_views):
                    return False
                self.jump_to_key(j)
        elif name in ("yaw", "pitch", "roll"):
            d = self.step if arg == "+" else -self.step
            y, p, r = s.yaw, s.pitch, s.roll
            self.set_view(y + d * (name == "yaw"), p + d * (name == "pitch"), r + d * (name == "roll"))
            s.key_index = None
        elif name == "mode":
            s.mode = "limited" if s.mode == "smooth" else "smooth"
        elif name == "play":
            s.playing = not s.playing
        elif name == "turntable":
            s.turntable = not s.turntable
        elif name == "hud":
            s.hud = not s.hud
        elif name == "reset":
            self.state = ViewState(mode=self.start_mode, time=self.start_time, hud=s.hud)
            self.set_view(*self.start)
        elif name in ("screenshot", "screenshot_hud", "quit"):
            s.events.append(name)
        else:
            return False
        return True

    def key(self, symbol_name: str, shift: bool = False) -> bool:
        """A key press by pyglet symbol name ("_1", "left", "k"); returns whether it did something."""
        name = symbol_name.lower()
        action = KEYMAP.get(f"shift+{name}") if shift else None
        action = action or KEYMAP.get(name)
        return self.act(action) if action else False

    def tick(self, dt: float) -> None:
        """Advance the clock by dt seconds (turntable and pose playback)."""
        s = self.state
        if s.turntable:
            self.set_view(s.yaw + TURNTABLE_DEGREES_PER_SECOND * dt, s.pitch, s.roll)
        if s.playing and len(self.character.poses) > 1:
            start, span = self.time_span
            s.time += dt
            if span > 0 and s.time > start + span:
                s.time = start + math.fmod(s.time - start, span)

    def pop_events(self) -> list[str]:
        """Requests for the window (``"screenshot"``, ``"screenshot_hud"``, ``"quit"``), oldest first."""
        ev, self.state.events = self.state.events, []
        return ev
