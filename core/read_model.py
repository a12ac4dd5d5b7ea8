"""Reading and validating the source model format, version 1 (DESIGN section 4).

Every problem is collected with its JSON path (``views[2].parts.ear_l.vertices``)
before anything is raised, so one run reports everything that is wrong.
"""
import json
import math

import numpy as np

from .errors import ModelError, Problem
from .mesh_geometry import area_centroid, triangle_signed_areas
from .model import KeyView, Model, Part, Pose
from .rotation import NAMED_VIEWS, euler_to_matrix, matrix_to_euler, rotation_error
from .tol import tol

FORMAT = "toon25d/model"
VERSION = 1

_TOP_FIELDS = {"format", "version", "name", "base_view", "alpha", "parts", "views", "poses", "loop", "duration"}
_PART_FIELDS = {"name", "color", "depth_bias", "mesh"}
_MESH_FIELDS = {"vertices", "triangles"}
_VIEW_FIELDS = {"name", "rotation", "parts"}
_ENTRY_FIELDS = {"vertices", "transform", "anchor", "color", "depth", "hidden"}
_TRANSFORM_FIELDS = {"translate", "rotate", "scale"}
_POSE_FIELDS = {"name", "time", "views"}
# Coordinates past this (model units) would overflow the areas and 2x2 maps of eq. (5).
MAX_COORDINATE = 1e9


def read_model(path):
    """Read and validate a ``*.toon.json`` file.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    model : Model

    Raises
    ------
    ModelError
        With every located problem; the file is never half-used.
    """
    path = str(path)
    try:
        with open(path, "rb") as f:
            raw = f.read()
    except OSError as e:
        raise ModelError([Problem("", f"cannot read file: {e.strerror or e}")], source=path) from None
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except UnicodeDecodeError as e:
        raise ModelError([Problem("", f"not UTF-8 text (byte {e.start})")], source=path) from None
    except json.JSONDecodeError as e:
        raise ModelError([Problem("", f"invalid JSON at line {e.lineno} column {e.colno}: {e.msg}")], source=path) from None
    except ValueError as e:
        raise ModelError([Problem("", str(e))], source=path) from None
    return parse_model(data, source=path)


def _reject_constant(name):
    raise ValueError(f"invalid JSON: {name} is not a number in JSON")


def parse_model(data, source=""):
    """Validate a decoded JSON document and build a `Model`.

    Parameters
    ----------
    data : object
        What ``json.load`` returned.
    source : str
        Where it came from, for messages.

    Returns
    -------
    model : Model

    Raises
    ------
    ModelError
    """
    checker = _Checker()
    model = checker.model(data, source)
    if checker.problems:
        raise ModelError(checker.problems, source=source or None)
    return model


def validate_model(data):
    """Every located problem of a decoded document; empty when it is valid.

    Returns
    -------
    problems : list of Problem
    """
    checker = _Checker()
    checker.model(data, "")
    return checker.problems


class _Invalid(Exception):
    """Stops checking one subtree; the problem is already recorded."""


class _Checker:
    def __init__(self):
        self.problems = []

    # -- primitives -------------------------------------------------------
    def fail(self, path, message):
        self.problems.append(Problem(path, message))
        raise _Invalid

    def note(self, path, message):
        self.problems.append(Problem(path, message))

    def obj(self, value, path, allowed, required=()):
        if not isinstance(value, dict):
            self.fail(path, f"expected an object, got {_kind(value)}")
        for key in sorted(set(value) - allowed):
            self.note(_join(path, key), f"unknown field (expected one of: {', '.join(sorted(allowed))})")
        for key in required:
            if key not in value:
                self.note(path, f"missing field '{key}'")
        if any(key not in value for key in required):
            raise _Invalid
        return value

    def number(self, value, path):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(path, f"expected a number, got {_kind(value)}")
        if not math.isfinite(value):
            self.fail(path, f"expected a finite number, got {value}")
        return float(value)

    def string(self, value, path):
        if not isinstance(value, str) or not value:
            self.fail(path, f"expected a non-empty string, got {_kind(value)}")
        return value

    def points(self, value, path, count=None):
        if not isinstance(value, list):
            self.fail(path, f"expected a list of [x, y] points, got {_kind(value)}")
        if count is not None and len(value) != count:
            self.fail(path, f"expected {count} points, got {len(value)}")
        out = np.empty((len(value), 2))
        for k, p in enumerate(value):
            if not isinstance(p, list) or len(p) != 2:
                self.fail(f"{path}[{k}]", f"expected [x, y], got {_kind(p)}")
            out[k] = [self.number(p[0], f"{path}[{k}][0]"), self.number(p[1], f"{path}[{k}][1]")]
            if np.abs(out[k]).max() > MAX_COORDINATE:
                self.fail(f"{path}[{k}]", f"coordinate too large (over {MAX_COORDINATE:g} in magnitude): {p}")
        return out

    def color(self, value, path):
        if isinstance(value, str):
            text = value[1:] if value.startswith("#") else None
            if text is None or len(text) not in (6, 8) or any(c not in "0123456789abcdefABCDEF" for c in text):
                self.fail(path, f"expected '#rrggbb' or '#rrggbbaa', got {value!r}")
            rgba = [int(text[i:i + 2], 16) / 255.0 for i in range(0, len(text), 2)]
            return np.array(rgba + [1.0] * (4 - len(rgba)))
        if isinstance(value, list) and len(value) == 4:
            rgba = np.array([self.number(c, f"{path}[{k}]") for k, c in enumerate(value)])
            if np.any(rgba < 0) or np.any(rgba > 1):
                self.fail(path, f"expected components in 0..1, got {value}")
            return rgba
        self.fail(path, f"expected '#rrggbb', '#rrggbbaa' or [r, g, b, a] in 0..1, got {_kind(value)}")

    def rotation(self, value, path):
        self.obj(value, path, {"preset", "yaw", "pitch", "roll", "matrix"})
        kinds = [k for k in ("preset", "matrix") if k in value]
        euler = [k for k in ("yaw", "pitch", "roll") if k in value]
        if len(kinds) + bool(euler) != 1:
            self.fail(path, "expected exactly one of {'preset': NAME}, {'yaw', 'pitch', 'roll'} or {'matrix': 3x3}")
        if "preset" in value:
            name = value["preset"]
            if not isinstance(name, str) or name not in NAMED_VIEWS:
                self.fail(_join(path, "preset"), f"unknown preset {name!r} (expected one of: {', '.join(NAMED_VIEWS)})")
            return euler_to_matrix(*NAMED_VIEWS[name])
        if "matrix" in value:
            m = value["matrix"]
            mpath = _join(path, "matrix")
            if not isinstance(m, list) or len(m) != 3 or any(not isinstance(r, list) or len(r) != 3 for r in m):
                self.fail(mpath, "expected a 3x3 list of rows")
            R = np.array([[self.number(x, f"{mpath}[{i}][{k}]") for k, x in enumerate(row)] for i, row in enumerate(m)])
            err = float(rotation_error(R))
            if err > tol.rotation:
                self.fail(mpath, f"not a rotation matrix (||R^T R - I|| or |det R - 1| is {err:.3g}, expected under {tol.rotation:g})")
            return R
        angles = [self.number(value.get(k, 0.0), _join(path, k)) for k in ("yaw", "pitch", "roll")]
        return euler_to_matrix(*angles)

    # -- the document -----------------------------------------------------
    def model(self, data, source):
        try:
            self.obj(data, "", _TOP_FIELDS, required=("format", "version", "name", "parts"))
        except _Invalid:
            return None
        if data["format"] != FORMAT:
            self.note("format", f"expected {FORMAT!r}, got {data['format']!r}")
        if data["version"] != VERSION or isinstance(data["version"], bool):
            self.note("version", f"expected {VERSION}, got {data['version']!r} (this toon25d reads version {VERSION})")
        name = self._try(self.string, data["name"], "name")
        alpha = -4.0
        if "alpha" in data:
            alpha = self._try(self.number, data["alpha"], "alpha")
            if alpha is not None and not alpha < 0:
                self.note("alpha", f"expected a negative number (eq. 3 weights near views more), got {alpha:g}")
        has_views, has_poses = "views" in data, "poses" in data
        if has_views == has_poses:
            self.note("", "expected exactly one of 'views' or 'poses'")
            return None

        parts = self.parts(data["parts"])
        if parts is None:
            return None

        if has_views:
            view_list = self._try(self.list, data["views"], "views")
            if view_list is None:
                return None
            base_view = data.get("base_view", view_list[0].get("name") if view_list and isinstance(view_list[0], dict) else None)
            views = self.views(view_list, "views", parts, base_view)
            if views is None:
                return None
            poses = [Pose(name="default", time=0.0, views=views)]
            loop, duration = False, 0.0
            for key in ("loop", "duration"):
                if key in data:
                    self.note(key, "only meaningful with 'poses'")
        else:
            pose_list = self._try(self.list, data["poses"], "poses")
            if pose_list is None:
                return None
            first = pose_list[0] if isinstance(pose_list[0], dict) else {}
            first_views = first.get("views") if isinstance(first.get("views"), list) else []
            base_view = data.get("base_view", first_views[0].get("name") if first_views and isinstance(first_views[0], dict) else None)
            poses = self.poses(pose_list, parts, base_view)
            if poses is None:
                return None
            loop = data.get("loop", False)
            if not isinstance(loop, bool):
                self.note("loop", f"expected true or false, got {_kind(loop)}")
                loop = False
            times = [p.time for p in poses]
            if "duration" in data:
                duration = self._try(self.number, data["duration"], "duration")
                if duration is not None and loop and not duration > times[-1] - times[0]:
                    self.note("duration", f"a looping animation needs a duration over {times[-1] - times[0]:g} (the last pose's time minus the first's), got {duration:g}")
                if duration is not None and not loop:
                    self.note("duration", "only meaningful with 'loop': true")
            elif loop:
                # Default period: the poses evenly spaced, the last one to the first taking one mean step.
                span = times[-1] - times[0]
                duration = span + (span / (len(times) - 1) if len(times) > 1 else 1.0)
            else:
                duration = times[-1] - times[0]
        if self.problems:
            return None
        return Model(name=name, alpha=alpha, parts=parts, poses=poses, base_view=base_view,
                     loop=loop, duration=float(duration), posed=has_poses, source=source)

    def _try(self, fn, *args):
        try:
            return fn(*args)
        except _Invalid:
            return None

    def list(self, value, path):
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list, got {_kind(value)}")
        return value

    def parts(self, value):
        parts_list = self._try(self.list, value, "parts")
        if parts_list is None:
            return None
        parts, seen = [], set()
        for i, p in enumerate(parts_list):
            path = f"parts[{i}]"
            try:
                self.obj(p, path, _PART_FIELDS, required=("name", "mesh"))
                name = self.string(p["name"], _join(path, "name"))
                if name in seen:
                    self.fail(_join(path, "name"), f"duplicate part name {name!r}")
                seen.add(name)
                # Color and bias problems are recorded but do not stop the views' checks.
                color = self._try(self.color, p.get("color", "#ffffffff"), _join(path, "color"))
                color = np.ones(4) if color is None else color
                bias = self._try(self.number, p.get("depth_bias", 0.0), _join(path, "depth_bias")) or 0.0
                mpath = _join(path, "mesh")
                self.obj(p["mesh"], mpath, _MESH_FIELDS, required=("vertices", "triangles"))
                vertices = self.points(p["mesh"]["vertices"], _join(mpath, "vertices"))
                if len(vertices) < 3:
                    self.fail(_join(mpath, "vertices"), f"expected at least 3 points, got {len(vertices)}")
                triangles = self.triangles(p["mesh"]["triangles"], _join(mpath, "triangles"), len(vertices))
                self.base_orientation(vertices, triangles, _join(mpath, "triangles"))
                parts.append(Part(name=name, color=color, depth_bias=bias, vertices=vertices, triangles=triangles))
            except _Invalid:
                parts.append(None)
        return None if any(p is None for p in parts) else parts

    def triangles(self, value, path, n):
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list of [i, j, k], got {_kind(value)}")
        out = np.empty((len(value), 3), dtype=np.int64)
        for k, t in enumerate(value):
            if not isinstance(t, list) or len(t) != 3 or any(isinstance(i, bool) or not isinstance(i, int) for i in t):
                self.fail(f"{path}[{k}]", f"expected three vertex indices, got {t!r}")
            if any(i < 0 or i >= n for i in t):
                self.fail(f"{path}[{k}]", f"vertex index out of range 0..{n - 1}: {t}")
            if len(set(t)) != 3:
                self.fail(f"{path}[{k}]", f"repeats a vertex: {t}")
            out[k] = t
        used = np.zeros(n, dtype=bool)
        used[out.ravel()] = True
        if not used.all():
            self.fail(path, f"vertex {int(np.argmin(used))} is in no triangle (every vertex must be)")
        return out

    def base_orientation(self, vertices, triangles, path):
        areas = triangle_signed_areas(vertices, triangles)
        extent = np.ptp(vertices, axis=0)
        floor = tol.degenerate_area * float(extent @ extent)
        for k in np.flatnonzero(np.abs(areas) <= floor)[:1]:
            self.fail(f"{path}[{k}]", f"degenerate triangle (area {areas[k]:.3g})")
        for k in np.flatnonzero(areas < 0)[:1]:
            self.fail(f"{path}[{k}]", "clockwise in the base view (triangles must be counter-clockwise)")

    def poses(self, pose_list, parts, base_view):
        poses, times = [], []
        for i, p in enumerate(pose_list):
            path = f"poses[{i}]"
            try:
                self.obj(p, path, _POSE_FIELDS, required=("name", "time", "views"))
                name = self.string(p["name"], _join(path, "name"))
                time = self.number(p["time"], _join(path, "time"))
                if times and not time > times[-1]:
                    self.fail(_join(path, "time"), f"pose times must increase: {time:g} after {times[-1]:g}")
                if name in [q.name for q in poses if q is not None]:
                    self.fail(_join(path, "name"), f"duplicate pose name {name!r}")
                times.append(time)
                view_list = self.list(p["views"], _join(path, "views"))
                views = self.views(view_list, _join(path, "views"), parts, base_view, first_pose=(i == 0))
                poses.append(None if views is None else Pose(name=name, time=time, views=views))
            except _Invalid:
                poses.append(None)
        return None if any(p is None for p in poses) else poses

    def views(self, view_list, vpath, parts, base_view, first_pose=True):
        names = [v.get("name") for v in view_list if isinstance(v, dict)]
        if base_view is not None and base_view not in names:
            where = "base_view" if vpath == "views" else vpath
            self.note(where, f"no view named {base_view!r} (views: {', '.join(map(str, names))})")
            return None
        raw, seen = [], set()
        for j, v in enumerate(view_list):
            path = f"{vpath}[{j}]"
            try:
                self.obj(v, path, _VIEW_FIELDS, required=("name", "rotation", "parts"))
                name = self.string(v["name"], _join(path, "name"))
                if name in seen:
                    self.fail(_join(path, "name"), f"duplicate view name {name!r}")
                seen.add(name)
                R = self.rotation(v["rotation"], _join(path, "rotation"))
                entries = self.obj(v["parts"], _join(path, "parts"), {p.name for p in parts},
                                   required=tuple(p.name for p in parts))
                raw.append((name, R, entries, path))
            except _Invalid:
                raw.append(None)
        if any(r is None for r in raw):
            return None
        for a in range(len(raw)):
            for b in range(a):
                if np.linalg.norm(raw[a][1] - raw[b][1]) < tol.same_rotation:
                    self.note(_join(raw[a][3], "rotation"), f"same rotation as view {raw[b][0]!r} (key views must differ)")

        base_index = names.index(base_view) if isinstance(base_view, str) else 0
        # The base anchors: transforms in every view are applied about them.
        base_anchor = []
        for i, part in enumerate(parts):
            entry = raw[base_index][2][part.name]
            anchor = None
            if isinstance(entry, dict) and "anchor" in entry:
                anchor = self._try(self.points, [entry["anchor"]], _join(raw[base_index][3], f"parts.{part.name}.anchor"))
            base_anchor.append(area_centroid(part.vertices, part.triangles) if anchor is None else anchor[0])

        views = []
        depth_given = {}
        for j, (name, R, entries, path) in enumerate(raw):
            shapes, anchors, colors, depths, hidden = [], [], [], [], []
            ok = True
            for i, part in enumerate(parts):
                epath = _join(path, f"parts.{part.name}")
                try:
                    got = self.entry(entries[part.name], epath, part, base_anchor[i],
                                     is_base=first_pose and j == base_index)
                except _Invalid:
                    ok = False
                    continue
                shape, anchor, color, depth, hide = got
                shapes.append(shape)
                anchors.append(anchor)
                colors.append(color)
                depths.append(depth)
                hidden.append(hide)
                depth_given.setdefault(part.name, []).append((depth is not None, epath))
            if not ok:
                views.append(None)
                continue
            yaw, pitch, roll = matrix_to_euler(R)
            views.append(KeyView(
                name=name, rotation=R, yaw=yaw, pitch=pitch, roll=roll, shapes=shapes,
                anchors=np.array(anchors), colors=np.array(colors),
                depths=np.array([np.nan if d is None else d for d in depths]),
                hidden=np.array(hidden, dtype=bool)))
        if any(v is None for v in views):
            return None
        for part_name, flags in depth_given.items():
            given = [f for f, _ in flags]
            if any(given) and not all(given):
                missing = next(p for f, p in flags if not f)
                self.note(_join(missing, "depth"), f"part {part_name!r} gives 'depth' in some views, so every view must give it")
        return views

    def entry(self, entry, path, part, base_anchor, is_base):
        self.obj(entry, path, _ENTRY_FIELDS)
        n = len(part.vertices)
        if "vertices" in entry and "transform" in entry:
            self.fail(path, "give either 'vertices' or 'transform', not both")
        if "vertices" in entry:
            shape = self.points(entry["vertices"], _join(path, "vertices"), count=n)
        elif "transform" in entry:
            shape = self.transform(entry["transform"], _join(path, "transform"), part.vertices, base_anchor)
        else:
            shape = part.vertices.copy()
        if is_base and not np.array_equal(shape, part.vertices):
            where = _join(path, "vertices" if "vertices" in entry else "transform")
            self.fail(where, "the base view's shape is the part's mesh (parts[].mesh); leave this out")
        if not is_base:
            areas = triangle_signed_areas(shape, part.triangles)
            for k in np.flatnonzero(areas <= 0)[:1]:
                where = _join(path, "vertices" if "vertices" in entry else "transform")
                self.fail(where, f"triangle {k} {part.triangles[k].tolist()} is flipped in this view (det <= 0)")
        if "anchor" in entry:
            anchor = self.points([entry["anchor"]], _join(path, "anchor"))[0]
        else:
            anchor = area_centroid(shape, part.triangles)
        color = self.color(entry["color"], _join(path, "color")) if "color" in entry else part.color.copy()
        depth = self.number(entry["depth"], _join(path, "depth")) if "depth" in entry else None
        hide = entry.get("hidden", False)
        if not isinstance(hide, bool):
            self.fail(_join(path, "hidden"), f"expected true or false, got {_kind(hide)}")
        if hide:
            color = color.copy()
            color[3] = 0.0
        return shape, anchor, color, depth, hide

    def transform(self, value, path, vertices, anchor):
        self.obj(value, path, _TRANSFORM_FIELDS)
        t = self.points([value.get("translate", [0.0, 0.0])], _join(path, "translate"))[0]
        angle = math.radians(self.number(value.get("rotate", 0.0), _join(path, "rotate")))
        s = value.get("scale", 1.0)
        if isinstance(s, list):
            if len(s) != 2:
                self.fail(_join(path, "scale"), f"expected a number or [sx, sy], got a list of {len(s)}")
            scale = np.array([self.number(s[0], _join(path, "scale[0]")), self.number(s[1], _join(path, "scale[1]"))])
        else:
            scale = np.full(2, self.number(s, _join(path, "scale")))
        if np.any(scale == 0):
            self.fail(_join(path, "scale"), "a zero scale collapses the part")
        c, s_ = math.cos(angle), math.sin(angle)
        rot = np.array([[c, -s_], [s_, c]])
        # Scale, then rotate, then translate, about the base anchor.
        return anchor + t + ((vertices - anchor) * scale) @ rot.T


def _join(path, key):
    return f"{path}.{key}" if path else key


def _kind(value):
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return f"the number {value}"
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) < 40 else "a string"
    if isinstance(value, list):
        return f"a list of {len(value)}"
    if isinstance(value, dict):
        return "an object"
    return type(value).__name__
