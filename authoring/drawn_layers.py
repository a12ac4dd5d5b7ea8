"""A drawing's layers checked and organised: poses, their views, the parts in each, in model units.

The layers as drawn become `DrawnLayers`: the base view, the parts' source
order, the origin and height, every part's loops moved to the origin, and one
list of every drawn part (pose, view, stacking order) that every later step
reads instead of walking poses, views and parts again.
"""
import json
import math
from dataclasses import dataclass, field

import numpy as np

from toon25d.core import euler_to_matrix
from toon25d.core.closest_name import closest_name

from .drawing_records import DrawnView
from .import_state import ImportState


@dataclass
class DrawnLayers:
    """The checked layers of a drawing (the import state's copy).

    Attributes
    ----------
    poses : list of drawing_records.DrawnPose
    base_index : int
        The base view's index in the first pose.
    part_names : list of str
        The parts' source order (`_part_order`).
    origin : (2,) array
        Page units, y up.
    height : float
        The base view's drawing's height (page units, 1 where it is flat).
    drawn : list of (int, int, DrawnPose, DrawnView, DrawnPart)
        Every drawn part as (pose index, view index, pose, view, part), mirrored views' included
        once they are added (`add_view`).
    """

    poses: list
    base_index: int
    part_names: list
    origin: np.ndarray
    height: float
    drawn: list
    _by_name: dict = field(default=None, repr=False)

    @property
    def base_view(self) -> DrawnView:
        """The base view (of the first pose)."""
        return self.poses[0].views[self.base_index]

    def add_view(self, p: int, view: DrawnView) -> None:
        """Add a view (made by mirroring) to pose `p`, after its drawn ones."""
        pose = self.poses[p]
        j = len(pose.views)
        pose.views.append(view)
        self.drawn.extend((p, j, pose, view, part) for part in view.parts)
        self._by_name = None

    def drawings_of(self, name: str) -> list:
        """Part `name` in every view but the base view, in pose then view order, as in `drawn`."""
        if self._by_name is None:
            self._by_name = {}
            for entry in sorted(self.drawn, key=lambda e: (e[0], e[1])):
                p, j = entry[0], entry[1]
                if not (p == 0 and j == self.base_index):
                    self._by_name.setdefault(entry[4].name, []).append(entry)
        return self._by_name.get(name, [])


def drawn_layers(state: ImportState) -> DrawnLayers:
    """Check the drawing's views and parts and organise them, or None with the problems recorded.

    Parameters
    ----------
    state : import_state.ImportState
        Its drawing's parts get their loops in model units (``model_loops``); its origin is set.

    Returns
    -------
    layers : DrawnLayers or None
    """
    drawing = state.drawing
    poses = drawing.poses
    base_name = drawing.root.get("base")
    views0 = poses[0].views
    names = [v.name for v in views0]
    if base_name is not None and base_name not in names:
        state.problem("", f"data-toon25d-base names no view: {base_name!r} (views: {', '.join(names)})")
        return None
    base_index = names.index(base_name) if base_name is not None else 0
    for p, pose in enumerate(poses):
        _check_views(state, pose, p)
    if state.problems:
        return None
    base_view = views0[base_index]
    if not base_view.parts:
        state.problem(state.where(poses[0], base_view, None), "the base view draws no parts (hint: every part "
                      "is drawn in the base view, the first view layer unless data-toon25d-base names another)",
                      base_view.line)
        return None
    part_names = _part_order(state, [part.name for part in base_view.parts])
    drawn = [(p, j, pose, view, part) for p, pose in enumerate(poses) for j, view in enumerate(pose.views)
             for part in view.parts]
    for _, _, pose, view, part in drawn:
        if part.name not in part_names:
            state.problem(state.where(pose, view, part),
                          f"part {part.name!r} is not in the base view {base_view.name!r}"
                          f"{_did_you_mean(part.name, part_names)} (hint: every part is drawn in the base view, "
                          "hidden there with display:none if it should not show)", part.line)
    if state.problems:
        return None
    origin = _origin(state, base_view)
    if origin is None:
        return None
    state.origin = origin
    height = _height(base_view, origin)
    for _, _, _, _, part in drawn:
        part.model_loops = [(_to_model(pts, origin), nodes) for pts, nodes in part.loops]
    return DrawnLayers(poses, base_index, part_names, origin, height, drawn)


def _part_order(state, drawn):
    """The parts' source order: the root's ``data-toon25d-parts`` (JSON list) first, then the base view's order."""
    text = state.drawing.root.get("parts")
    if text is None:
        return drawn
    try:
        listed = json.loads(text)
        if not isinstance(listed, list) or not all(isinstance(n, str) for n in listed):
            raise ValueError
    except (ValueError, RecursionError):  # RecursionError: nested deeper than Python's JSON decoder goes
        state.warnings.append("data-toon25d-parts is not a JSON list of names: the base view's order is used")
        return drawn
    # Sets: the list may be as long as the file; a name listed twice counts once.
    drawn_names = set(drawn)
    ordered = list(dict.fromkeys(n for n in listed if n in drawn_names))
    placed = set(ordered)
    return ordered + [n for n in drawn if n not in placed]


def _check_views(state, pose, p):
    seen = {}
    for view in pose.views:
        where = state.where(pose, view, None)
        if view.name in seen:
            state.problem(where, f"two views named {view.name!r} (lines {seen[view.name].line} and {view.line}); "
                                 "rename one", view.line)
            continue
        seen[view.name] = view
        names = {}
        for part in view.parts:
            if part.name in names:
                state.problem(state.where(pose, view, part),
                              f"two parts named {part.name!r} in this view (lines {names[part.name].line} and "
                              f"{part.line}) (hint: rename one, or join them into one path if they are one part)",
                              part.line)
            names[part.name] = part
    rotations = [(view, euler_to_matrix(*view.angles)) for view in pose.views]
    for a in range(len(rotations)):
        for b in range(a):
            if np.linalg.norm(rotations[a][1] - rotations[b][1]) < 1e-4:
                va, vb = rotations[a][0], rotations[b][0]
                state.problem(state.where(pose, va, None),
                              f"same rotation as view {vb.name!r} (yaw {va.angles[0]:g}, pitch {va.angles[1]:g}, "
                              f"roll {va.angles[2]:g}): key views must differ (hint: give one of them other angles "
                              "in its label, or delete it)", va.line)
    if not pose.views:
        state.problem(f"pose {pose.name!r}", "the pose has no views", pose.line)


def _origin(state, base_view):
    text = state.drawing.root.get("origin")
    if text is not None:
        try:
            x, y = (float(v) for v in text.replace(",", " ").split())
            if not (math.isfinite(x) and math.isfinite(y)):
                raise ValueError
            return np.array([x, -y])
        except ValueError:
            state.problem("<svg>", f"data-toon25d-origin={text!r}: expected two numbers 'X Y' in page units")
            return None
    pts = np.vstack([pts for part in base_view.parts for pts, _ in part.loops])
    return 0.5 * (pts.min(axis=0) + pts.max(axis=0))


def _height(base_view, origin):
    ys = np.concatenate([pts[:, 1] for part in base_view.parts for pts, _ in part.loops])
    return float(ys.max() - ys.min()) or 1.0


def _to_model(points, origin):
    return np.asarray(points, dtype=float) - origin


def _did_you_mean(word, options):
    close = closest_name(word, options)
    return f" (did you mean {close!r}?)" if close is not None else ""
