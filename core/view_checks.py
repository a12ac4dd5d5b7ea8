"""The rules of the source format's key views and poses: each view's entries for the parts, their shapes and orientation."""
import math
from typing import Optional

import numpy as np

from .json_checks import Invalid, did_you_mean, join_path, kind_of, some_indices
from .mesh_geometry import area_centroid, triangle_signed_areas
from .model import KeyView, Part
from .model_limits import MAX_COORDINATE, MAX_TIME, MIRRORED_SHARE, TIME_SPACING, times_apart
from .model_names import name_of, name_problem, path_labels
from .part_checks import CheckedParts, share_clockwise
from .rotation import matrix_to_euler
from .tol import tol
from .value_checks import ValueChecker

_VIEW_FIELDS = {"name", "rotation", "parts"}
_ENTRY_FIELDS = {"vertices", "transform", "anchor", "color", "depth", "hidden", "line_width", "depth_offset", "mirrored"}
_TRANSFORM_FIELDS = {"translate", "rotate", "scale"}
_POSE_FIELDS = {"name", "time", "views"}
# `base_view` was given but is not a name: no view is treated as the base.
UNKNOWN_BASE = object()


class _Entry:
    """A view's entry for one part, as far as it could be checked; None marks what was invalid."""

    def __init__(self, shape, where, anchor, color, depth, hidden, mirrored=False):
        self.shape, self.where, self.anchor = shape, where, anchor
        self.color, self.depth, self.hidden = color, depth, hidden
        self.mirrored = mirrored  # drawn turned over: every triangle clockwise, on purpose


class ViewChecks(ValueChecker):
    """The checks of ``views`` and of ``poses`` (each a list of views)."""

    def poses(self, pose_list: list, parts: Optional[CheckedParts], base_view: str | object | None
              ) -> list[tuple[Optional[str], Optional[float], Optional[list[KeyView]]]]:
        """Check every pose; returns (name, time, views) for each pose that is an object."""
        out, last, seen = [], None, set()
        labels = path_labels(pose_list, "pose")
        for i, p in enumerate(pose_list):
            path = f"poses[{labels[i]}]"
            if self._try(self.obj, p, path, _POSE_FIELDS, ("name", "time", "views")) is None:
                continue
            name = self._try(self.name, p["name"], join_path(path, "name"), "pose") if "name" in p else None
            if name is not None and name in seen:
                self.note(join_path(path, "name"), f"duplicate pose name {name!r}", "duplicate-name")
            seen.add(name)
            time = self._try(self.number, p["time"], join_path(path, "time"), MAX_TIME, "seconds in magnitude") \
                if "time" in p else None
            if time is not None:
                if last is not None and not time > last:
                    self.note(join_path(path, "time"), f"pose times must increase: {time:g} after {last:g}", "time-order")
                elif last is not None and not times_apart(last, time):
                    self.note(join_path(path, "time"), f"{time:.10g} is only {time - last:.3g} after the pose before: "
                                                   f"a .glb writes times with 9 significant digits, so poses must be "
                                                   f"at least {TIME_SPACING:g} of their time apart", "times-too-close")
                last = time if last is None else max(last, time)
            views = None
            vpath = join_path(path, "views")
            view_list = self._try(self.list, p["views"], vpath) if "views" in p else None
            if view_list is not None:
                views = self.views(view_list, vpath, parts, base_view, first_pose=(i == 0), in_pose=True)
            out.append((name, time, views))
        return out

    def views(self, view_list: list, vpath: str, parts: Optional[CheckedParts], base_view: str | object | None,
              first_pose: bool = True, base_path: Optional[str] = None, in_pose: bool = False) -> Optional[list[KeyView]]:
        """Check one list of key views; returns the views, or None when anything so far is wrong.

        `base_view` is the base view's name (None: the first view; `UNKNOWN_BASE`: no view is the
        base); a name that is missing is reported at `base_path` (default `vpath`). `in_pose`:
        the views are a pose's (where a view may be named 'pose').
        """
        names = [name_of(v) for v in view_list]
        base_index = None
        if base_view is None:
            base_index = 0
        elif base_view is not UNKNOWN_BASE:
            if base_view in names:
                base_index = names.index(base_view)
            else:
                known = [n for n in names if n is not None and name_problem(n, "view", not in_pose) is None]
                self.note(base_path or vpath, f"no view named {base_view!r}{did_you_mean(base_view, known)} "
                                              f"(views: {', '.join(known)})", "unknown-name")
        labels = path_labels(view_list, "view", not in_pose)
        raw, seen = [], set()
        for j, v in enumerate(view_list):
            path = f"{vpath}[{labels[j]}]"
            if self._try(self.obj, v, path, _VIEW_FIELDS, ("name", "rotation", "parts")) is None:
                raw.append(None)
                continue
            name = self._try(self.name, v["name"], join_path(path, "name"), "view", not in_pose) \
                if "name" in v else None
            if name is not None and name in seen:
                self.note(join_path(path, "name"), f"duplicate view name {name!r}", "duplicate-name")
            seen.add(name)
            # A bad rotation leaves out only the same-rotation check: the parts are still checked.
            R = self._try(self.rotation, v["rotation"], join_path(path, "rotation")) if "rotation" in v else None
            entries = self._try(self.part_map, v["parts"], join_path(path, "parts"), parts) if "parts" in v else None
            raw.append((name, R, entries, path))
        for a in range(len(raw)):
            for b in range(a):
                if raw[a] and raw[b] and raw[a][1] is not None and raw[b][1] is not None \
                        and np.linalg.norm(raw[a][1] - raw[b][1]) < tol.same_rotation:
                    other = repr(raw[b][0]) if raw[b][0] is not None else raw[b][3]
                    self.note(join_path(raw[a][3], "rotation"), f"same rotation as view {other} (key views must differ)",
                              "same-rotation")
        if parts is None:
            return None

        # The base anchors: transforms in every view are applied about them.
        base_entries = raw[base_index][2] if base_index is not None and raw[base_index] else None
        base_anchor = {}
        for pname in parts.names:
            part = parts.meshes[pname]
            if part is None:
                continue
            entry = (base_entries or {}).get(pname)
            anchor = None
            if isinstance(entry, dict) and "anchor" in entry:
                # Reported where the base view's entry is checked.
                anchor = self.quiet(self.point, entry["anchor"], "")
            base_anchor[pname] = area_centroid(part.vertices, part.triangles) if anchor is None else anchor

        checked = []
        depth_given = {}
        for j, r in enumerate(raw):
            got = {}
            checked.append(got)
            if r is None or r[2] is None:
                continue
            name, R, entries, path = r
            is_base = first_pose and j == base_index
            for pname in parts.names:
                if pname in entries:
                    epath = join_path(path, f"parts.{pname}")
                    e = self._try(self.entry, entries[pname], epath, parts.meshes[pname], base_anchor.get(pname), is_base)
                    if e is not None:
                        got[pname] = e
                        depth_given.setdefault(pname, []).append(("depth" in entries[pname], epath))
            if not is_base:
                self.orientation(path, parts, got)
        for part_name, flags in depth_given.items():
            given = [f for f, _ in flags]
            if any(given) and not all(given):
                missing = next(p for f, p in flags if not f)
                self.note(join_path(missing, "depth"),
                          f"part {part_name!r} gives 'depth' in some views, so every view must give it", "inconsistent-depth")
        if self.problems:
            return None

        views = []
        for (name, R, _, _), got in zip(raw, checked):
            meshes = [parts.meshes[n] for n in parts.names]
            entries = [got[n] for n in parts.names]
            colors = np.array([p.color if e.color is None else e.color for p, e in zip(meshes, entries)])
            hidden = np.array([e.hidden for e in entries], dtype=bool)
            colors[hidden, 3] = 0.0
            yaw, pitch, roll = matrix_to_euler(R)
            views.append(KeyView(
                name=name, rotation=R, yaw=yaw, pitch=pitch, roll=roll, shapes=[e.shape for e in entries],
                anchors=np.array([area_centroid(e.shape, p.triangles) if e.anchor is None else e.anchor
                                  for p, e in zip(meshes, entries)]),
                colors=colors, depths=np.array([np.nan if e.depth is None else e.depth for e in entries]),
                line_widths=np.array([np.nan if getattr(e, "line_width", None) is None else e.line_width
                                      for e in entries]),
                depth_offsets=np.array([getattr(e, "depth_offset", None) or 0.0 for e in entries]),
                hidden=hidden))
        return views

    def part_map(self, value: object, path: str, parts: Optional[CheckedParts]) -> dict:
        """A view's ``parts``: an entry for every part, and only for parts."""
        if not isinstance(value, dict):
            self.fail(path, f"expected an object, got {kind_of(value)}", "wrong-type")
        if parts is None:
            return value
        # Names that match no part are only reported when every part's own name is valid.
        allowed = parts.names if parts.complete else set(value) | set(parts.names)
        self.obj(value, path, allowed, what="part name")
        for pname in parts.names:
            if pname not in value:
                self.note(path, f"missing part '{pname}' (every view needs an entry for every part: "
                                "{} keeps the base shape)", "missing-part")
        return value

    def entry(self, entry: object, path: str, part: Optional[Part], base_anchor: Optional[np.ndarray],
              is_base: bool) -> _Entry:
        """Check one part's entry in one view; `part` is None where the part's mesh is invalid."""
        self.obj(entry, path, _ENTRY_FIELDS)
        n = None if part is None else len(part.vertices)
        has_v, has_t = "vertices" in entry, "transform" in entry
        if has_v and has_t:
            self.note(path, "give either 'vertices' or 'transform', not both", "conflicting-keys")
        where = join_path(path, "vertices" if has_v else "transform")
        shape = None
        if has_v:
            shape = self._try(self.points, entry["vertices"], join_path(path, "vertices"), n)
            self.far(shape, join_path(path, "vertices"), index=True)
        if has_t:
            shape = self._try(self.transform, entry["transform"], join_path(path, "transform"), part, base_anchor)
        if has_v and has_t or part is None:
            shape = None
        elif not has_v and not has_t:
            shape = part.vertices.copy()
        if is_base and shape is not None and not np.array_equal(shape, part.vertices):
            self.note(where, "the base view's shape is the part's mesh (parts[].mesh); leave this out", "base-view-shape")
        anchor = self._try(self.point, entry["anchor"], join_path(path, "anchor")) if "anchor" in entry else None
        if anchor is not None:
            self.far(anchor[None], join_path(path, "anchor"))
        color = self._try(self.color, entry["color"], join_path(path, "color")) if "color" in entry else None
        depth = self._try(self.number, entry["depth"], join_path(path, "depth"), MAX_COORDINATE,
                          "in magnitude (model units)") if "depth" in entry else None
        offset = self._try(self.number, entry["depth_offset"], join_path(path, "depth_offset"), MAX_COORDINATE,
                           "in magnitude (model units)") if "depth_offset" in entry else None
        width = self._try(self.number, entry["line_width"], join_path(path, "line_width"), MAX_COORDINATE,
                          "(model units)") if "line_width" in entry else None
        hide = entry.get("hidden", False)
        if not isinstance(hide, bool):
            self.note(join_path(path, "hidden"), f"expected true or false, got {kind_of(hide)}", "wrong-type")
            hide = False
        mirrored = entry.get("mirrored", False)
        if not isinstance(mirrored, bool):
            self.note(join_path(path, "mirrored"), f"expected true or false, got {kind_of(mirrored)}", "wrong-type")
            mirrored = False
        if mirrored and is_base:
            self.note(join_path(path, "mirrored"), "the base view's shape is the part's mesh, never mirrored; leave this out",
                      "base-view-shape")
            mirrored = False
        e = _Entry(shape, where, anchor, color, depth, hide, mirrored)
        e.line_width, e.depth_offset = width, offset
        return e

    def orientation(self, path: str, parts: CheckedParts, got: dict[str, _Entry]) -> None:
        """Report flipped triangles of one non-base view: per triangle, per part, or for the whole view."""
        flips = {}
        for pname, e in got.items():
            part = parts.meshes[pname]
            if e.shape is None or part is None:
                continue
            areas = triangle_signed_areas(e.shape, part.triangles)
            if e.mirrored:
                # Turned over on purpose: every triangle must be clockwise, none left as drawn.
                unturned = np.flatnonzero(areas >= 0)
                if len(unturned):
                    k = unturned[0]
                    more = f", and {len(unturned) - 1} more: {some_indices(unturned[1:])}" if len(unturned) > 1 else ""
                    self.note(e.where, f"the shape is marked mirrored but triangle {k} "
                                       f"{part.triangles[k].tolist()} is not (a mirrored shape has every triangle "
                                       f"clockwise){more}", "unmirrored-triangle")
                continue
            clockwise = areas < 0
            flips[pname] = (np.flatnonzero(areas <= 0), clockwise.sum() >= MIRRORED_SHARE * len(areas), clockwise)
        # A view drawn in screen coordinates mirrors every part: say so once, not once per part.
        if len(parts.names) >= 2 and len(flips) == len(parts.names) and all(m for _, m, _ in flips.values()):
            self.note(path, "every part is mirrored in this view: was it drawn with y down "
                            "(SVG/screen coordinates) or flipped? Source models use y up", "mirrored-view")
            return
        for pname, (flipped, mirrored, clockwise) in flips.items():
            where = got[pname].where
            if mirrored:
                self.note(where, f"the whole shape is mirrored ({share_clockwise(clockwise)}): "
                                 "drawn flipped left-right or with y pointing down?", "mirrored-drawing")
            elif len(flipped):
                k = flipped[0]
                more = f", and {len(flipped) - 1} more: {some_indices(flipped[1:])}" if len(flipped) > 1 else ""
                tri = parts.meshes[pname].triangles[k].tolist()
                self.note(where, f"triangle {k} {tri} is flipped in this view (det <= 0){more}", "flipped-triangle")

    def transform(self, value: object, path: str, part: Optional[Part], anchor: Optional[np.ndarray]) -> np.ndarray:
        """The shape `value` makes of `part`; with `part` None only the fields are checked."""
        self.obj(value, path, _TRANSFORM_FIELDS)
        start = len(self.problems)
        t = self._try(self.point, value.get("translate", [0.0, 0.0]), join_path(path, "translate"))
        angle = self._try(self.number, value.get("rotate", 0.0), join_path(path, "rotate"))
        s = value.get("scale", 1.0)
        scale = None
        if isinstance(s, list):
            if len(s) != 2:
                self.note(join_path(path, "scale"), f"expected a number or [sx, sy], got a list of {len(s)}", "wrong-count")
            else:
                scale = [self._try(self.number, s[k], join_path(path, f"scale[{k}]")) for k in (0, 1)]
                scale = None if None in scale else np.array(scale)
        else:
            scale = self._try(self.number, s, join_path(path, "scale"))
            scale = None if scale is None else np.full(2, scale)
        if scale is not None and np.any(scale == 0):
            self.note(join_path(path, "scale"), "a zero scale collapses the part", "zero-scale")
        if not self.clean_since(start) or part is None or anchor is None:
            raise Invalid
        c, s_ = math.cos(math.radians(angle)), math.sin(math.radians(angle))
        rot = np.array([[c, -s_], [s_, c]])
        # Scale, then rotate, then translate, about the base anchor.
        with np.errstate(over="ignore", invalid="ignore"):
            shape = anchor + t + ((part.vertices - anchor) * scale) @ rot.T
        # Each number may be in range while the shape they make is not (eq. 5 would overflow).
        if not np.all(np.abs(shape) <= MAX_COORDINATE):
            self.fail(path, f"moves the shape too far (coordinates over {MAX_COORDINATE:g} in magnitude)", "out-of-range")
        self.far(shape, path, verb="moves")
        return shape
