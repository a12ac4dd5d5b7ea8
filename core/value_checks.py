"""The source format's value types, checked: names, points, colors, rotations, and the reach from the origin."""
from typing import Optional

import numpy as np

from toon25d.file_format.named_views import NAMED_VIEWS

from .hex_color import parse_hex_color
from .json_checks import Invalid, JsonChecker, did_you_mean, join_path, kind_of
from .model_limits import MAX_COORDINATE, MAX_HEIGHTS
from .model_names import name_problem
from .rotation import euler_to_matrix, rotation_error
from .tol import tol


class ValueChecker(JsonChecker):
    """`JsonChecker` with the format's own value types."""

    def __init__(self):
        super().__init__()
        # The model's base-view height, once every part's mesh is valid: coordinates are then
        # checked against MAX_HEIGHTS of it.
        self.height = None

    def name(self, value: object, path: str, kind: str, top_level: bool = True) -> str:
        """A non-empty string that can name a `kind` (`name_problem`)."""
        name = self.string(value, path)
        problem = name_problem(name, kind, top_level)
        if problem is not None:
            self.fail(path, problem, "bad-name")
        return name

    def far(self, points: Optional[np.ndarray], path: str, index: Optional[bool] = None,
            verb: Optional[str] = None) -> bool:
        """Note where (n, 2) `points` go past `MAX_HEIGHTS` model heights from the origin (what a float32
        file cannot hold within the tolerance); True when they do. `index`: the path names the point
        (``path[k]``); `verb`: the path names what put it there (a transform)."""
        if self.height is None or points is None or not len(points):
            return False
        reach = np.abs(points).max(axis=1)
        k = int(np.argmax(reach))
        ratio = float(reach[k]) / self.height
        if not ratio > MAX_HEIGHTS:
            return False
        x, y = (float(c) for c in points[k])
        where = f"{path}[{k}]" if index else path
        what = f"{verb} vertex {k} to ({x:.6g}, {y:.6g})" if verb else f"({x:.6g}, {y:.6g}) is"
        self.note(where, f"{what} {ratio:.3g} model heights from the origin (the height is {self.height:.6g}): "
                         f"a .glb's float32 rounds it there by up to {100 * ratio * 2.0 ** -24:.3g}% of the height; "
                         f"a model stays within {MAX_HEIGHTS:g} heights of the origin, where that rounding is "
                         f"inside the 0.1% tolerance", "far-from-origin")
        return True

    def point(self, value: object, path: str) -> np.ndarray:
        if not isinstance(value, list) or len(value) != 2:
            self.fail(path, f"expected [x, y], got {kind_of(value)}", "wrong-type")
        xy = [self._try(self.number, value[k], f"{path}[{k}]") for k in (0, 1)]
        if None in xy:
            raise Invalid
        if max(abs(xy[0]), abs(xy[1])) > MAX_COORDINATE:
            self.fail(path, f"coordinate too large (over {MAX_COORDINATE:g} in magnitude): {value}", "out-of-range")
        return np.array(xy)

    def points(self, value: object, path: str, count: Optional[int] = None) -> np.ndarray:
        if not isinstance(value, list):
            self.fail(path, f"expected a list of [x, y] points, got {kind_of(value)}", "wrong-type")
        start = len(self.problems)
        if count is not None and len(value) != count:
            self.note(path, f"expected {count} points, got {len(value)}", "wrong-count")
        out = np.empty((len(value), 2))
        for k, p in enumerate(value):
            xy = self._try(self.point, p, f"{path}[{k}]")
            if xy is not None:
                out[k] = xy
        self.cap(start, path)
        if not self.clean_since(start):
            raise Invalid
        return out

    def color(self, value: object, path: str) -> np.ndarray:
        if isinstance(value, str):
            try:
                return parse_hex_color(value)
            except ValueError as e:
                message = str(e)
            self.fail(path, message, "bad-color")
        if isinstance(value, list) and len(value) == 4:
            rgba = [self._try(self.number, c, f"{path}[{k}]") for k, c in enumerate(value)]
            if None in rgba:
                raise Invalid
            rgba = np.array(rgba)
            if np.any(rgba < 0) or np.any(rgba > 1):
                self.fail(path, f"expected components in 0..1, got {value}", "out-of-range")
            return rgba
        self.fail(path, f"expected '#rrggbb', '#rrggbbaa' or [r, g, b, a] in 0..1, got {kind_of(value)}", "wrong-type")

    def rotation(self, value: object, path: str) -> np.ndarray:
        self.obj(value, path, {"preset", "yaw", "pitch", "roll", "matrix"})
        kinds = [k for k in ("preset", "matrix") if k in value]
        euler = [k for k in ("yaw", "pitch", "roll") if k in value]
        if len(kinds) + bool(euler) != 1:
            self.fail(path, "expected exactly one of {'preset': NAME}, {'yaw', 'pitch', 'roll'} or {'matrix': 3x3}",
                      "conflicting-keys")
        if "preset" in value:
            name = value["preset"]
            if not isinstance(name, str) or name not in NAMED_VIEWS:
                hint = did_you_mean(name, NAMED_VIEWS) if isinstance(name, str) else ""
                self.fail(join_path(path, "preset"), f"unknown preset {name!r}{hint} (expected one of: {', '.join(NAMED_VIEWS)})",
                          "unknown-name")
            return euler_to_matrix(*NAMED_VIEWS[name])
        if "matrix" in value:
            m = value["matrix"]
            mpath = join_path(path, "matrix")
            if not isinstance(m, list) or len(m) != 3 or any(not isinstance(r, list) or len(r) != 3 for r in m):
                self.fail(mpath, "expected a 3x3 list of rows", "wrong-type")
            R = [[self._try(self.number, x, f"{mpath}[{i}][{k}]") for k, x in enumerate(row)] for i, row in enumerate(m)]
            if any(x is None for row in R for x in row):
                raise Invalid
            R = np.array(R)
            err = float(rotation_error(R))
            if err > tol.rotation:
                self.fail(mpath, f"not a rotation matrix (||R^T R - I|| or |det R - 1| is {err:.3g}, "
                                 f"expected under {tol.rotation:g})", "not-a-rotation")
            return R
        angles = [self._try(self.number, value.get(k, 0.0), join_path(path, k)) for k in ("yaw", "pitch", "roll")]
        if None in angles:
            raise Invalid
        return euler_to_matrix(*angles)
