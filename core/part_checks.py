"""The rules of the source format's ``parts``: names, meshes, vertex colors, line records, and the base orientation."""
from typing import Optional

import numpy as np

from .json_checks import Invalid, join_path, kind_of, some_indices
from .model import Part
from .model_limits import MAX_COORDINATE, MIRRORED_SHARE
from .model_names import path_labels
from .mesh_geometry import triangle_signed_areas
from .tol import tol
from .value_checks import ValueChecker

_PART_FIELDS = {"name", "color", "depth_bias", "mesh", "line"}
_LINE_FIELDS = {"of", "width", "join", "cap", "miter_limit", "closed", "samples"}
_LINE_JOINS = ("miter", "round", "bevel")
_LINE_CAPS = ("butt", "round", "square")
_MESH_FIELDS = {"vertices", "triangles", "colors"}


class CheckedParts:
    """What the views' checks need to know of the top-level parts, even when some are invalid.

    Attributes
    ----------
    names : list of str
        Every valid part name, once, in order.
    complete : bool
        Whether every part has a valid name, so a name in a view that is not among them is
        really unknown rather than a part whose own name was wrong.
    meshes : dict
        Part name to its `Part`, or to None where its mesh is invalid.
    """

    def __init__(self):
        self.names, self.complete, self.meshes = [], True, {}


class PartChecks(ValueChecker):
    """The checks of the top-level ``parts`` list."""

    def __init__(self):
        super().__init__()
        # The whole-mesh-clockwise problems, summed up when every part has one.
        self.mirrored_meshes = []

    def parts(self, value: object) -> Optional[CheckedParts]:
        """Check the top-level parts; the result is None only where the list itself is unusable."""
        parts_list = self._try(self.list, value, "parts")
        if parts_list is None:
            return None
        out = CheckedParts()
        labels = path_labels(parts_list, "part")
        meshes = []
        for i, p in enumerate(parts_list):
            path = f"parts[{labels[i]}]"
            if self._try(self.obj, p, path, _PART_FIELDS, ("name", "mesh")) is None:
                out.complete = False
                continue
            name = self._try(self.name, p["name"], join_path(path, "name"), "part") if "name" in p else None
            if name is None:
                out.complete = False
            elif name in out.meshes:
                self.note(join_path(path, "name"), f"duplicate part name {name!r}", "duplicate-name")
                name = None
            color = self._try(self.color, p.get("color", "#ffffffff"), join_path(path, "color"))
            bias = self._try(self.number, p.get("depth_bias", 0.0), join_path(path, "depth_bias"), MAX_COORDINATE,
                             "in magnitude (model units)")
            mesh = self._try(self.mesh, p["mesh"], join_path(path, "mesh")) if "mesh" in p else None
            line = self._try(self.line, p["line"], join_path(path, "line")) if "line" in p else None
            meshes.append((join_path(path, "mesh.vertices"), None if mesh is None else mesh[0]))
            if name is not None:
                out.names.append(name)
                out.meshes[name] = None if mesh is None else Part(
                    name=name, color=np.ones(4) if color is None else color, depth_bias=bias or 0.0,
                    vertices=mesh[0], triangles=mesh[1], vertex_colors=mesh[2], line=line)
        # The height is known only when every mesh is: a part left out could be the tallest.
        if meshes and len(meshes) == len(parts_list) and all(v is not None for _, v in meshes):
            ys = np.concatenate([v[:, 1] for _, v in meshes])
            height = float(ys.max() - ys.min())
            self.height = height if height > 0 else None
            for vpath, v in meshes:
                self.far(v, vpath, index=True)
        # A model drawn in screen coordinates has every mesh clockwise: say so once.
        if len(parts_list) >= 2 and len(self.mirrored_meshes) == len(parts_list):
            summed = {id(p) for p in self.mirrored_meshes}
            self.problems = [p for p in self.problems if id(p) not in summed]
            self.note("parts", "every part's mesh is clockwise: was the model drawn with y down "
                               "(SVG/screen coordinates) or flipped? Source models use y up", "mirrored-model")
        return out

    def line(self, value: object, path: str) -> dict:
        """A part's ``line`` record (line art: what export-svg writes back as a stroke), as a dict."""
        self.obj(value, path, _LINE_FIELDS, required=("width",))
        out = {"width": self.number(value["width"], join_path(path, "width"), MAX_COORDINATE, "(model units)")}
        if not out["width"] > 0:
            self.fail(join_path(path, "width"), f"expected a positive width, got {out['width']}", "out-of-range")
        if "of" in value:
            out["of"] = self.string(value["of"], join_path(path, "of"))
        for key, allowed, default in (("join", _LINE_JOINS, "miter"), ("cap", _LINE_CAPS, "butt")):
            got = value.get(key, default)
            if got not in allowed:
                self.fail(join_path(path, key), f"expected one of {', '.join(allowed)}, got {got!r}", "bad-value")
            out[key] = got
        out["miter_limit"] = self.number(value.get("miter_limit", 4.0), join_path(path, "miter_limit"), 1e6, "")
        for key, kind in (("closed", bool), ("samples", int)):
            if key in value:
                items = value[key]
                if not isinstance(items, list) or not all(isinstance(v, kind) and not (kind is int and
                                                                                  isinstance(v, bool))
                                                          for v in items):
                    self.fail(join_path(path, key), f"expected a list of {kind.__name__}s, got {kind_of(items)}", "wrong-type")
                out[key] = list(items)
        return out

    def mesh(self, value: object, path: str) -> tuple[np.ndarray, np.ndarray, Optional[np.ndarray]]:
        start = len(self.problems)
        self.obj(value, path, _MESH_FIELDS, required=("vertices", "triangles"))
        vpath, tpath = join_path(path, "vertices"), join_path(path, "triangles")
        vertices = self._try(self.points, value["vertices"], vpath) if "vertices" in value else None
        if vertices is not None and len(vertices) < 3:
            self.note(vpath, f"expected at least 3 points, got {len(vertices)}", "wrong-count")
            vertices = None
        # Without the vertices the triangles' indices cannot be checked, only their form.
        n = None if vertices is None else len(vertices)
        triangles = self._try(self.triangles, value["triangles"], tpath, n) if "triangles" in value else None
        if vertices is not None and triangles is not None:
            self.base_orientation(vertices, triangles, tpath)
        colors = self._try(self.vertex_colors, value["colors"], join_path(path, "colors"), n) if "colors" in value \
            else None
        if not self.clean_since(start):
            raise Invalid
        return vertices, triangles, colors

    def vertex_colors(self, value: object, path: str, n: Optional[int]) -> np.ndarray:
        """A mesh's ``colors``: one color a vertex (as a part's color is written), as (n, 4) sRGB straight alpha."""
        if not isinstance(value, list):
            self.fail(path, f"expected a list of colors, one a vertex, got {kind_of(value)}", "wrong-type")
        if n is not None and len(value) != n:
            self.fail(path, f"expected {n} colors (one a vertex of mesh.vertices), got {len(value)}", "wrong-count")
        start = len(self.problems)
        out = np.ones((len(value), 4))
        for k, c in enumerate(value):
            rgba = self._try(self.color, c, f"{path}[{k}]")
            if rgba is not None:
                out[k] = rgba
        self.cap(start, path)
        if not self.clean_since(start):
            raise Invalid
        return out

    def triangles(self, value: object, path: str, n: Optional[int]) -> np.ndarray:
        if not isinstance(value, list) or not value:
            self.fail(path, f"expected a non-empty list of [i, j, k], got {kind_of(value)}", "wrong-type")
        start = len(self.problems)
        out = np.zeros((len(value), 3), dtype=np.int64)
        for k, t in enumerate(value):
            if not isinstance(t, list) or len(t) != 3 or any(isinstance(i, bool) or not isinstance(i, int) for i in t):
                self.note(f"{path}[{k}]", f"expected three vertex indices, got {t!r}", "wrong-type")
            elif n is not None and any(i < 0 or i >= n for i in t):
                self.note(f"{path}[{k}]", f"vertex index out of range 0..{n - 1}: {t}", "out-of-range")
            elif len(set(t)) != 3:
                self.note(f"{path}[{k}]", f"repeats a vertex: {t}", "repeated-vertex")
            else:
                out[k] = t
        if self.clean_since(start):
            self.repeated_triangles(out, path)
        self.cap(start, path)
        if not self.clean_since(start):
            raise Invalid
        if n is not None:
            used = np.zeros(n, dtype=bool)
            used[out.ravel()] = True
            unused = np.flatnonzero(~used)
            if len(unused) == 1:
                self.fail(path, f"vertex {int(unused[0])} is in no triangle (every vertex must be)", "unused-vertex")
            if len(unused):
                self.fail(path, f"vertices {some_indices(unused)} are in no triangle (every vertex must be)", "unused-vertex")
        return out

    def repeated_triangles(self, triangles: np.ndarray, path: str) -> None:
        """Note every triangle on the same three vertices as an earlier one (in any order: a copy,
        rotated or turned over); the mesh would hold the same area twice."""
        corners = np.sort(triangles, axis=1)
        _, first, group = np.unique(corners, axis=0, return_index=True, return_inverse=True)
        original = first[group.ravel()]
        for k in np.flatnonzero(original != np.arange(len(triangles))):
            self.note(f"{path}[{k}]", f"the same triangle as triangles[{original[k]}] "
                                      f"({triangles[k].tolist()} and {triangles[original[k]].tolist()}): "
                                      f"give each triangle once", "duplicate-triangle")

    def base_orientation(self, vertices: np.ndarray, triangles: np.ndarray, path: str) -> None:
        areas = triangle_signed_areas(vertices, triangles)
        extent = np.ptp(vertices, axis=0)
        floor = tol.degenerate_area * float(extent @ extent)
        degenerate = np.abs(areas) <= floor
        clockwise = (areas < 0) & ~degenerate
        start = len(self.problems)
        for k in np.flatnonzero(degenerate):
            self.note(f"{path}[{k}]", f"degenerate triangle (area {areas[k]:.3g})", "degenerate-triangle")
        if clockwise.sum() >= MIRRORED_SHARE * len(areas):
            self.note(path, f"{share_clockwise(clockwise)}: drawn with y pointing down (SVG/screen coordinates) "
                            "or flipped left-right? Source models use y up, triangles counter-clockwise", "clockwise-mesh")
            self.mirrored_meshes.append(self.problems[-1])
        else:
            for k in np.flatnonzero(clockwise):
                self.note(f"{path}[{k}]", "clockwise in the base view (triangles must be counter-clockwise)",
                          "clockwise-triangle")
        self.cap(start, path)


def share_clockwise(clockwise: np.ndarray) -> str:
    n, k = len(clockwise), int(clockwise.sum())
    return "every triangle is clockwise" if k == n else f"{k} of {n} triangles are clockwise"
